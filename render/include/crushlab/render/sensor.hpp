#pragma once
// The camera's optics and sensor after the renderer: exposure (motion blur by sampling the motion
// within the exposure), lens distortion in OpenCV's model, vignetting, and sensor noise (shot noise
// from the full-well capacity, read noise, quantisation), seeded.
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "crushlab/render/camera.hpp"

namespace crushlab::render {

struct SensorModel {
  bool monochrome = true;         // the lab's CMOS high-speed camera
  double full_well_e = 20000.0;   // electrons at saturation
  double read_noise_e = 10.0;     // electrons rms
  int bits = 8;                   // 8, 10 or 12
  double vignetting = 0.2;        // relative fall-off at the image corner (cos^4-like, quadratic in radius)
  bool noise = true;
  std::uint64_t seed = 1;
};

// Sample times for an exposure centred on t, endpoints included so the streak spans v x exposure.
std::vector<double> exposure_times(double t, double exposure_s, int samples);

// Mean of colour frames (CV_32FC3 in [0, 1], or CV_8UC3) as linear floats in [0, 1] (CV_32FC3).
cv::Mat average_frames(const std::vector<cv::Mat>& frames);

// Maps for cv::remap that turn an ideal pinhole image into the distorted one (OpenCV's k1, k2, p1, p2,
// k3): for each distorted pixel, where its ray lands in the ideal image. Empty when there is no distortion.
struct DistortionMaps {
  cv::Mat x, y;
  bool empty() const { return x.empty(); }
};
DistortionMaps distortion_maps(const Camera& cam);
cv::Mat apply_distortion(const DistortionMaps& maps, const cv::Mat& image, int interpolation);

// Light (CV_32FC3 in [0, 1]) to the sensor's digital image: CV_8UC1/CV_16UC1 (monochrome) or C3 (colour).
cv::Mat expose(const cv::Mat& light, const SensorModel& sensor, std::uint64_t frame_index);

}  // namespace crushlab::render
