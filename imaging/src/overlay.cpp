// Overlays people can read: filled labels, outlines, ids at a readable size; a preview of large
// photos; the label image for Fiji (sizing.hpp).
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "crushlab/imaging/sizing.hpp"

namespace crushlab::imaging {

namespace {

// Distinct colours: hues the golden angle apart (Ankerst's trick), full saturation, bright.
cv::Scalar colour_of(int id) {
  const double hue = std::fmod(id * 137.50776405, 360.0);
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(hue / 2.0, 200, 255)), bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  const cv::Vec3b c = bgr.at<cv::Vec3b>(0, 0);
  return {static_cast<double>(c[0]), static_cast<double>(c[1]), static_cast<double>(c[2])};
}

}  // namespace

cv::Mat draw_overlay(const cv::Mat& image, const SizingResult& r) {
  cv::Mat out;
  cv::Mat src = image;
  if (src.depth() == CV_16U) src.convertTo(src, CV_8U, 255.0 / 65535.0);
  if (src.channels() == 1) cv::cvtColor(src, out, cv::COLOR_GRAY2BGR);
  else if (src.channels() == 4) cv::cvtColor(src, out, cv::COLOR_BGRA2BGR);
  else out = src.clone();
  cv::Mat fill = out.clone();
  for (const auto& q : r.particles) fill(q.bbox).setTo(colour_of(q.id), r.labels(q.bbox) == q.id);
  cv::addWeighted(out, 0.55, fill, 0.45, 0.0, out);
  const int side_px = std::max(out.cols, out.rows);
  const int line_px = std::max(1, side_px / 1200);
  for (const auto& q : r.particles) cv::polylines(out, std::vector<std::vector<cv::Point>>{q.contour}, true, colour_of(q.id), line_px, cv::LINE_8);
  // Text about 1.4 % of the long side (at least 10 px high), white with a dark edge.
  const double font = std::max(0.35, side_px / 2200.0);
  const int thick = std::max(1, static_cast<int>(std::lround(font * 1.5)));
  // An id is written where it fits its particle (wider than 1.5 x the particle's box or taller than it:
  // left out) and clears the ids already written, largest particles first; the label image holds every id.
  std::vector<size_t> order(r.particles.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return r.particles[a].area_px > r.particles[b].area_px; });
  cv::Mat taken = cv::Mat::zeros(out.size(), CV_8U);
  for (const size_t k : order) {
    const Particle& q = r.particles[k];
    int base = 0;
    std::string label = std::to_string(q.id) + cv::format(" %.1f mm", q.sieve_mm);  // the sieve size where it fits inside
    cv::Size t = cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, font, thick, &base);
    if (t.width > 0.9 * q.bbox.width) {
      label = std::to_string(q.id);
      t = cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, font, thick, &base);
    }
    if (t.width > 1.5 * q.bbox.width || t.height > q.bbox.height) continue;
    const cv::Point at(static_cast<int>(q.centroid_px.x) - t.width / 2, static_cast<int>(q.centroid_px.y) + t.height / 2);
    const cv::Rect box = cv::Rect(at.x - 1, at.y - t.height - 1, t.width + 2, t.height + base + 2) & cv::Rect(0, 0, out.cols, out.rows);
    if (box.empty() || cv::countNonZero(taken(box)) > 0) continue;
    taken(box).setTo(255);
    cv::putText(out, label, at, cv::FONT_HERSHEY_SIMPLEX, font, cv::Scalar(0, 0, 0), thick + 2, cv::LINE_AA);
    cv::putText(out, label, at, cv::FONT_HERSHEY_SIMPLEX, font, cv::Scalar(255, 255, 255), thick, cv::LINE_AA);
  }
  return out;
}

cv::Mat overlay_preview(const cv::Mat& overlay, int long_side_px) {
  const int side_px = std::max(overlay.cols, overlay.rows);
  if (side_px <= long_side_px) return overlay;
  const double s = static_cast<double>(long_side_px) / side_px;
  cv::Mat small;
  cv::resize(overlay, small, cv::Size(), s, s, cv::INTER_AREA);
  return small;
}

cv::Mat label_image(const SizingResult& r) {
  if (r.particles.size() > (1u << 24)) throw std::runtime_error("label_image: more than 2^24 particles");
  cv::Mat out;
  r.labels.convertTo(out, r.particles.size() <= 65535 ? CV_16U : CV_32F);
  return out;
}

}  // namespace crushlab::imaging
