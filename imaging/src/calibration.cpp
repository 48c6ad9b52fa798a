#include "crushlab/imaging/calibration.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <stdexcept>

#include "crushlab/core/error.hpp"
#include "crushlab/imaging/image_file.hpp"

namespace crushlab::imaging {

CalibrationResult calibrate_chessboard(const std::vector<std::filesystem::path>& images, cv::Size inner, double square_m) {
  if (inner.width < 2 || inner.height < 2) throw InputError("--board", 0, "", "expected inner corners like 9x6");
  if (!(square_m > 0.0)) throw InputError("--square", 0, "", "expected the square size > 0");
  CalibrationResult res;
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> image;
  std::vector<cv::Point3f> board;
  for (int y = 0; y < inner.height; ++y)
    for (int x = 0; x < inner.width; ++x) board.emplace_back(static_cast<float>(x * square_m), static_cast<float>(y * square_m), 0.0f);
  cv::Size size;
  for (const auto& f : images) {
    const cv::Mat img = read_image_file(f, cv::IMREAD_GRAYSCALE);
    if (size.area() == 0) size = img.size();
    if (img.size() != size) throw InputError(f.string(), 0, "", "expected all calibration images of one size");
    std::vector<cv::Point2f> corners;
    if (!cv::findChessboardCorners(img, inner, corners, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
      res.rejected.push_back(f.string());
      continue;
    }
    cv::cornerSubPix(img, corners, cv::Size(11, 11), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 1e-3));
    object.push_back(board);
    image.push_back(corners);
    res.used.push_back(f.string());
  }
  if (image.size() < 3)
    throw std::runtime_error("calibrate: a " + std::to_string(inner.width) + "x" + std::to_string(inner.height) + " board was found in " +
                             std::to_string(image.size()) + " image(s); at least 3 are needed");
  cv::Mat k, d, errs;
  std::vector<cv::Mat> rv, tv;
  res.rms_px = cv::calibrateCamera(object, image, size, k, d, rv, tv, cv::noArray(), cv::noArray(), errs);
  for (int i = 0; i < errs.rows; ++i) res.per_view_rms_px.push_back(errs.at<double>(i));
  res.camera.size = size;
  res.camera.K = cv::Matx33d(k);
  res.camera.distortion = d.reshape(1, 1).clone();
  return res;
}

}  // namespace crushlab::imaging
