#pragma once
// Impact velocity as the paper's lab measures it: the particle's positions A and B in two high-speed
// frames before contact and the time between them, v = |AB| / dt; and a least-squares fit of
// position against time over every free-flight frame. The particle is found by background
// subtraction (threshold at noise_sigmas x the difference image's robust noise), its position is
// the centroid of its blob (sub-pixel through the area), mapped to metres on the flight plane. Free flight ends at the first frame whose blob changes area by more than
// area_tolerance or leaves the constant-velocity track by more than track_tolerance_px.
#include <vector>

#include <opencv2/core.hpp>

#include "crushlab/imaging/camera_model.hpp"

namespace crushlab::imaging {

struct VelocityParams {
  double noise_sigmas = 6.0;        // threshold on the difference image
  int min_area_px = 20;
  double area_tolerance = 0.2;
  double track_tolerance_px = 0.5;  // contact bends the track: 1.3 px at the first contact frame of the default footage
  double centroid_floor_px = 0.05;  // centroid noise assumed when too few frames to estimate it
  double timing_jitter_s = 1e-8;    // frame timing uncertainty (camera's trigger jitter)
  int frame_a = -1, frame_b = -1;   // two-point method: these frames (default: first and last in free flight)
  double gate_a_px = -1.0, gate_b_px = -1.0;  // >= 0: light gates, image rows the centroid crosses (times interpolated)
  // > 0: the body is a sphere seen by a camera of this focal length (px). Its silhouette's centroid
  // sits at d^2 / (d^2 - R^2) times its centre's projection, so it moves faster by that factor; the
  // measured speed is scaled back with sin(theta) = R / d from the blob's radius r: r / sqrt(f^2 + r^2).
  double sphere_focal_px = 0.0;
};

struct TrackPoint {
  int frame = 0;
  double t_s = 0.0;
  cv::Point2d centroid_px;
  cv::Point2d position_m;
  double area_px = 0.0;
};

struct VelocityResult {
  bool measured = false;
  std::string reason;                 // why not, when not measured
  double velocity_mps = 0.0, uncertainty_mps = 0.0;        // least squares over the free flight
  double two_point_mps = 0.0, two_point_uncertainty_mps = 0.0;
  int frame_a = -1, frame_b = -1;
  bool gates_measured = false;        // both gate rows crossed within the free flight
  double gate_mps = 0.0, gate_t_a_s = 0.0, gate_t_b_s = 0.0;
  double centroid_noise_px = 0.0;
  double perspective_factor = 1.0;    // applied to both speeds (sphere silhouette correction)
  cv::Point2d direction;              // unit, in the plane
  std::vector<TrackPoint> track;      // free-flight frames used
};

VelocityResult measure_velocity(const std::vector<cv::Mat>& frames, const std::vector<double>& times_s, const cv::Mat& background,
                                const PlaneScale& scale, const VelocityParams& p);

}  // namespace crushlab::imaging
