#include "crushlab/render/sensor.hpp"

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "crushlab/core/random.hpp"

namespace crushlab::render {

std::vector<double> exposure_times(double t, double exposure_s, int samples) {
  if (samples <= 1 || exposure_s <= 0.0) return {t};
  std::vector<double> out;
  for (int s = 0; s < samples; ++s) out.push_back(t + exposure_s * (static_cast<double>(s) / (samples - 1) - 0.5));
  return out;
}

cv::Mat average_frames(const std::vector<cv::Mat>& frames) {
  cv::Mat acc = cv::Mat::zeros(frames.at(0).size(), CV_32FC3);
  for (const auto& f : frames) {
    cv::Mat g;
    f.convertTo(g, CV_32FC3, f.depth() == CV_8U ? 1.0 / 255.0 : 1.0);
    acc += g;
  }
  return acc / static_cast<double>(frames.size());
}

DistortionMaps distortion_maps(const Camera& cam) {
  DistortionMaps m;
  bool any = false;
  for (double d : cam.distortion) any = any || d != 0.0;
  if (!any) return m;
  const cv::Mat k = (cv::Mat_<double>(3, 3) << cam.fx_px, 0, cam.cx_px, 0, cam.fy_px, cam.cy_px, 0, 0, 1);
  const cv::Mat d(1, 5, CV_64F, const_cast<double*>(cam.distortion.data()));
  std::vector<cv::Point2f> distorted;
  distorted.reserve(static_cast<size_t>(cam.width_px) * cam.height_px);
  for (int v = 0; v < cam.height_px; ++v)
    for (int u = 0; u < cam.width_px; ++u) distorted.emplace_back(static_cast<float>(u), static_cast<float>(v));
  std::vector<cv::Point2f> ideal;
  // Distorted pixel -> ideal pixel (P = K keeps pixel units).
  cv::undistortPoints(distorted, ideal, k, d, cv::noArray(), k);
  m.x.create(cam.height_px, cam.width_px, CV_32FC1);
  m.y.create(cam.height_px, cam.width_px, CV_32FC1);
  for (int v = 0; v < cam.height_px; ++v)
    for (int u = 0; u < cam.width_px; ++u) {
      const cv::Point2f& p = ideal[static_cast<size_t>(v) * cam.width_px + u];
      m.x.at<float>(v, u) = p.x;
      m.y.at<float>(v, u) = p.y;
    }
  return m;
}

cv::Mat apply_distortion(const DistortionMaps& maps, const cv::Mat& image, int interpolation) {
  if (maps.empty()) return image.clone();
  cv::Mat out;
  cv::remap(image, out, maps.x, maps.y, interpolation, cv::BORDER_CONSTANT, cv::Scalar::all(0));
  return out;
}

cv::Mat expose(const cv::Mat& light, const SensorModel& sensor, std::uint64_t frame_index) {
  cv::Mat signal;
  if (sensor.monochrome)
    cv::cvtColor(light, signal, cv::COLOR_BGR2GRAY);
  else
    signal = light.clone();
  const int channels = signal.channels();
  // Electrons: light x vignetting x full well (vignetting quadratic in the distance from the centre).
  cv::Mat fall(signal.size(), CV_32FC1);
  const double cx = 0.5 * (signal.cols - 1), cy = 0.5 * (signal.rows - 1), r2max = cx * cx + cy * cy;
  for (int v = 0; v < fall.rows; ++v) {
    float* f = fall.ptr<float>(v);
    for (int u = 0; u < fall.cols; ++u)
      f[u] = static_cast<float>(1.0 - sensor.vignetting * ((u - cx) * (u - cx) + (v - cy) * (v - cy)) / r2max);
  }
  if (channels == 3) cv::cvtColor(fall, fall, cv::COLOR_GRAY2BGR);
  cv::Mat e;
  cv::multiply(cv::max(cv::min(signal, 1.0), 0.0), fall, e, sensor.full_well_e);
  if (sensor.noise) {
    // Shot noise (Poisson, as a Gaussian of variance e) and read noise, from a generator seeded per frame.
    cv::RNG rng(core::Rng(sensor.seed, core::RngPurpose::Noise, frame_index).next());
    cv::Mat shot(e.size(), e.type()), read(e.size(), e.type()), root;
    rng.fill(shot, cv::RNG::NORMAL, 0.0, 1.0);
    rng.fill(read, cv::RNG::NORMAL, 0.0, sensor.read_noise_e);
    cv::sqrt(e, root);
    e += root.mul(shot) + read;
  }
  const double max_dn = std::pow(2.0, sensor.bits) - 1.0;
  cv::Mat out;  // quantisation: rounding and saturation in convertTo
  e.convertTo(out, sensor.bits > 8 ? CV_16U : CV_8U, max_dn / sensor.full_well_e);
  if (sensor.bits > 8 && sensor.bits < 16) out = cv::min(out, max_dn);
  return out;
}

}  // namespace crushlab::render
