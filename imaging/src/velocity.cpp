#include "crushlab/imaging/velocity.hpp"
#include "component_box.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace crushlab::imaging {

namespace {

struct Blob {
  bool found = false;
  cv::Point2d centroid;
  double area = 0.0;
  bool edge = false;
};

// The largest moving blob: pixels differing from the background by more than noise_sigmas times the
// difference's robust noise (median absolute value / 0.6745, Hampel 1974), at least 8 DN.
Blob find_blob(const cv::Mat& frame, const cv::Mat& bg, const VelocityParams& p) {
  cv::Mat d;
  cv::absdiff(grey_dn(frame), bg, d);
  cv::Mat d8;
  d.convertTo(d8, CV_8U);
  int hist[256] = {0};
  for (int y = 0; y < d8.rows; ++y) {
    const unsigned char* r = d8.ptr<unsigned char>(y);
    for (int x = 0; x < d8.cols; ++x) ++hist[r[x]];
  }
  long half = static_cast<long>(d8.total()) / 2, acc = 0;
  int median = 0;
  while (median < 255 && (acc += hist[median]) < half) ++median;
  const double sigma = median / 0.6745;
  const double thr = std::max(8.0, p.noise_sigmas * sigma);
  cv::Mat mask = d > thr;
  cv::morphologyEx(mask, mask, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
  cv::Mat labels, stats, cents;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, cents, 8, CV_32S);
  int best = 0;
  for (int l = 1; l < n; ++l)
    if (stats.at<int>(l, cv::CC_STAT_AREA) >= p.min_area_px && (best == 0 || stats.at<int>(l, cv::CC_STAT_AREA) > stats.at<int>(best, cv::CC_STAT_AREA)))
      best = l;
  Blob b;
  if (best == 0) return b;
  const cv::Rect box = component_box(stats, best);
  // The blob's area centroid: lighting and vignetting shift an intensity-weighted one as the body
  // crosses the image (measured: +0.56 % on the default footage); motion blur is symmetric either way.
  double w = 0.0, sx = 0.0, sy = 0.0;
  for (int y = box.y; y < box.y + box.height; ++y)
    for (int x = box.x; x < box.x + box.width; ++x)
      if (labels.at<int>(y, x) == best) {
        w += 1.0;
        sx += x;
        sy += y;
      }
  b.found = w > 0.0;
  b.centroid = {sx / w, sy / w};
  b.area = stats.at<int>(best, cv::CC_STAT_AREA);
  b.edge = box.x == 0 || box.y == 0 || box.x + box.width == frame.cols || box.y + box.height == frame.rows;
  return b;
}

struct Fit {
  cv::Point2d v, x0;
  double rms_m = 0.0, sxx = 0.0;
};

Fit fit_line(const std::vector<TrackPoint>& tr) {
  Fit f;
  double tm = 0.0;
  cv::Point2d xm(0, 0);
  for (const auto& p : tr) {
    tm += p.t_s;
    xm += p.position_m;
  }
  tm /= tr.size();
  xm /= static_cast<double>(tr.size());
  cv::Point2d sxy(0, 0);
  for (const auto& p : tr) {
    f.sxx += (p.t_s - tm) * (p.t_s - tm);
    sxy += (p.t_s - tm) * (p.position_m - xm);
  }
  f.v = f.sxx > 0.0 ? sxy / f.sxx : cv::Point2d(0, 0);
  f.x0 = xm - f.v * tm;
  double ss = 0.0;
  for (const auto& p : tr) {
    const cv::Point2d r = p.position_m - (f.x0 + f.v * p.t_s);
    ss += r.dot(r);
  }
  f.rms_m = tr.size() > 2 ? std::sqrt(ss / (2.0 * (static_cast<double>(tr.size()) - 2.0))) : 0.0;  // per axis
  return f;
}

}  // namespace

VelocityResult measure_velocity(const std::vector<cv::Mat>& frames, const std::vector<double>& times, const cv::Mat& background,
                                const PlaneScale& scale, const VelocityParams& p) {
  VelocityResult res;
  if (frames.size() != times.size()) throw std::invalid_argument("measure_velocity: one time per frame");
  if (background.empty()) {
    res.reason = "no background frame (the empty scene) to subtract";
    return res;
  }
  const cv::Mat bg = grey_dn(background);
  for (size_t i = 0; i < frames.size(); ++i) {
    const Blob b = find_blob(frames[i], bg, p);
    if (!b.found || b.edge) {
      if (res.track.empty()) continue;  // not in view yet
      break;
    }
    TrackPoint tp{static_cast<int>(i), times[i], b.centroid, scale.to_plane_m(b.centroid), b.area};
    if (!res.track.empty()) {
      const double a0 = res.track.front().area_px;
      if (std::abs(b.area - a0) > p.area_tolerance * a0) break;  // deforming or breaking: contact
      if (res.track.size() >= 2) {  // the constant-velocity track so far predicts this frame
        const TrackPoint& q1 = res.track[res.track.size() - 1];
        const TrackPoint& q0 = res.track[res.track.size() - 2];
        const cv::Point2d pred = q1.centroid_px + (q1.centroid_px - q0.centroid_px) * ((tp.t_s - q1.t_s) / (q1.t_s - q0.t_s));
        if (cv::norm(pred - tp.centroid_px) > p.track_tolerance_px) break;
      }
    }
    res.track.push_back(tp);
  }
  if (res.track.size() < 2) {
    res.reason = "fewer than two free-flight frames with the particle in view";
    return res;
  }
  const Fit f = fit_line(res.track);
  res.measured = true;
  if (p.sphere_focal_px > 0.0) {
    double area = 0.0;
    for (const auto& tp : res.track) area += tp.area_px;
    const double r = std::sqrt(area / static_cast<double>(res.track.size()) / 3.14159265358979);
    const double sin_t = r / std::sqrt(p.sphere_focal_px * p.sphere_focal_px + r * r);
    res.perspective_factor = 1.0 - sin_t * sin_t;
  }
  res.velocity_mps = cv::norm(f.v) * res.perspective_factor;
  res.direction = res.velocity_mps > 0.0 ? f.v / res.velocity_mps : cv::Point2d(0, 0);
  const double mm_px = scale.mm_per_px(res.track.front().centroid_px);
  const double floor_m = p.centroid_floor_px * mm_px * 1e-3;
  const double pos_sigma = std::max(f.rms_m, floor_m);
  res.centroid_noise_px = pos_sigma / (mm_px * 1e-3);
  const double vt = res.velocity_mps * p.timing_jitter_s;  // timing jitter as a position error
  res.uncertainty_mps = std::sqrt(pos_sigma * pos_sigma + vt * vt) / std::sqrt(f.sxx);
  const int ia = p.frame_a >= 0 ? p.frame_a : res.track.front().frame, ib = p.frame_b >= 0 ? p.frame_b : res.track.back().frame;
  const TrackPoint *a = nullptr, *b = nullptr;
  for (const auto& tp : res.track) {
    if (tp.frame == ia) a = &tp;
    if (tp.frame == ib) b = &tp;
  }
  if (a && b && a != b) {
    const double dt = b->t_s - a->t_s;
    res.frame_a = a->frame;
    res.frame_b = b->frame;
    res.two_point_mps = cv::norm(b->position_m - a->position_m) / std::abs(dt) * res.perspective_factor;
    res.two_point_uncertainty_mps = std::sqrt(2.0 * (pos_sigma * pos_sigma + vt * vt)) / std::abs(dt);
  }
  // Light gates: when the centroid crosses each row, linear between the frames either side.
  if (p.gate_a_px >= 0.0 && p.gate_b_px >= 0.0) {
    auto cross = [&](double row, double& t, cv::Point2d& pos) {
      for (size_t k = 0; k + 1 < res.track.size(); ++k) {
        const double y0 = res.track[k].centroid_px.y - row, y1 = res.track[k + 1].centroid_px.y - row;
        if ((y0 <= 0.0) == (y1 <= 0.0) || y0 == y1) continue;
        const double w = y0 / (y0 - y1);
        t = res.track[k].t_s + w * (res.track[k + 1].t_s - res.track[k].t_s);
        pos = res.track[k].position_m + w * (res.track[k + 1].position_m - res.track[k].position_m);
        return true;
      }
      return false;
    };
    cv::Point2d pa, pb;
    if (cross(p.gate_a_px, res.gate_t_a_s, pa) && cross(p.gate_b_px, res.gate_t_b_s, pb) && res.gate_t_b_s != res.gate_t_a_s) {
      res.gates_measured = true;
      res.gate_mps = cv::norm(pb - pa) / std::abs(res.gate_t_b_s - res.gate_t_a_s) * res.perspective_factor;
    }
  }
  return res;
}

}  // namespace crushlab::imaging
