#pragma once
// The bounding box of component `id` from the stats of cv::connectedComponentsWithStats (internal).
#include <opencv2/imgproc.hpp>

namespace crushlab::imaging {

inline cv::Rect component_box(const cv::Mat& stats, int id) {
  return {stats.at<int>(id, cv::CC_STAT_LEFT), stats.at<int>(id, cv::CC_STAT_TOP), stats.at<int>(id, cv::CC_STAT_WIDTH),
          stats.at<int>(id, cv::CC_STAT_HEIGHT)};
}

}  // namespace crushlab::imaging
