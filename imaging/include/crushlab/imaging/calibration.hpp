#pragma once
// Chessboard calibration (Zhang 2000, as cv::calibrateCamera implements it): inner corners found and
// refined to sub-pixel, intrinsics and OpenCV's (k1, k2, p1, p2, k3) distortion fitted, the RMS
// reprojection error reported.
#include <filesystem>
#include <string>
#include <vector>

#include "crushlab/imaging/camera_model.hpp"

namespace crushlab::imaging {

struct CalibrationResult {
  CameraModel camera;
  double rms_px = 0.0;
  std::vector<std::string> used, rejected;  // images with and without a board found
  std::vector<double> per_view_rms_px;
};

// inner_corners: e.g. 9 x 6; square_m: the board's square side (m). Throws when fewer than 3 boards are found.
CalibrationResult calibrate_chessboard(const std::vector<std::filesystem::path>& images, cv::Size inner_corners, double square_m);

}  // namespace crushlab::imaging
