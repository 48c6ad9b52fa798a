#include "polarity.hpp"
#include "component_box.hpp"

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>

namespace crushlab::imaging {

double border_share_above(const cv::Mat& grey8, double level) {
  CV_Assert(grey8.type() == CV_8U);
  const int band_px = border_band_px(grey8);
  long above = 0, total = 0;
  for (int y = 0; y < grey8.rows; ++y) {
    const uchar* row = grey8.ptr<uchar>(y);
    const bool edge_row = y < band_px || y >= grey8.rows - band_px;
    for (int x = 0; x < grey8.cols; ++x) {
      if (!edge_row && x >= band_px && x < grey8.cols - band_px) {
        x = grey8.cols - band_px - 1;  // skip the interior
        continue;
      }
      above += row[x] > level;
      ++total;
    }
  }
  return total ? static_cast<double>(above) / static_cast<double>(total) : 0.0;
}

int border_band_px(const cv::Mat& image) { return std::max(2, std::min(image.rows, image.cols) / 100); }

bool objects_dark(const cv::Mat& grey8, std::string& how, bool* border_filled) {
  CV_Assert(grey8.type() == CV_8U);
  cv::Mat unused;
  const double level = cv::threshold(grey8, unused, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  const int band_px = border_band_px(grey8);
  const double share = border_share_above(grey8, level);
  // A bright ground (a light table, white paper) shows nearly all along the border: objects cut by the
  // border cover a minority of it. Over half but under three quarters bright, the objects fill the
  // border, as a pile of stones does, and lit from above they are brighter than the shadowed gaps
  // between them: bright objects, where the majority would say dark — a guess, flagged.
  const bool dark = share > 0.75;
  const bool guess = share > 0.5 && !dark;
  if (border_filled) *border_filled = guess;
  how = fmt::format("{} objects: {:.0f} % of the border band ({} px) lies above Otsu's level {:.0f}, so {}", dark ? "dark" : "bright",
                    100.0 * share, band_px, level,
                    dark ? "the background is bright" : guess ? "objects fill the border, bright on shadowed gaps (polarity: dark in a sizing file if not)" : "the background is dark");
  return dark;
}

std::string background_warning(const cv::Mat& blobs, const cv::Mat& stats, int count, const std::string& remedy) {
  int largest = 0;
  for (int id = 1; id <= count; ++id)
    if (largest == 0 || stats.at<int>(id, cv::CC_STAT_AREA) > stats.at<int>(largest, cv::CC_STAT_AREA)) largest = id;
  if (largest == 0) return "";
  const cv::Rect box = component_box(stats, largest);
  const bool touches = box.x == 0 || box.y == 0 || box.br().x == blobs.cols || box.br().y == blobs.rows;
  if (!touches) return "";
  // Its convex hull, not its area: a background taken for an object keeps the real objects as holes.
  std::vector<std::vector<cv::Point>> outline;
  cv::findContours(cv::Mat(blobs(box) == largest), outline, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE, box.tl());
  std::vector<cv::Point> all, hull;
  for (const auto& c : outline) all.insert(all.end(), c.begin(), c.end());
  cv::convexHull(all, hull);
  const double share = cv::contourArea(hull) / static_cast<double>(blobs.total());
  if (share <= 0.5) return "";
  return fmt::format("an object touches the border and its convex hull spans {:.0f} % of the image: the background may have been "
                     "taken for an object ({})",
                     std::min(100.0, 100.0 * share), remedy);
}

}  // namespace crushlab::imaging
