// Exposure, lens distortion and sensor noise against their closed forms.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/core/eigen.hpp>

#include "crushlab/render.hpp"

using namespace crushlab::render;

namespace {
Camera side_camera() {
  return Camera::look_at(800, 600, 0.1, 20e-6, Eigen::Vector3d(0, -0.3, 0.0), Eigen::Vector3d(0, 0, 0.0), Eigen::Vector3d::UnitZ());
}
SphereInstances sphere_at(const Eigen::Vector3d& c, double r) {
  SphereInstances s;
  s.centre_m.push_back(c.cast<float>());
  s.radius_m.push_back(static_cast<float>(r));
  s.albedo.emplace_back(0.9f, 0.9f, 0.9f);
  s.id.push_back(1);
  return s;
}
// Columns on row v where the image is brighter than the background.
int lit_extent(const cv::Mat& light, int v, float background) {
  int lo = light.cols, hi = -1;
  for (int u = 0; u < light.cols; ++u)
    if (light.at<cv::Vec3f>(v, u)[1] > background + 0.002f) {
      lo = std::min(lo, u);
      hi = std::max(hi, u);
    }
  return hi >= lo ? hi - lo + 1 : 0;
}
}  // namespace

TEST(Render_Exposure, BlurLengthIsSpeedTimesExposure) {
  auto ctx = make_osmesa_context(2);
  SceneRenderer renderer(*ctx);
  const Camera cam = side_camera();
  Lighting light;
  const double r = 0.002, speed = 40.0, exposure = 100e-6;  // 4 mm of travel during the exposure
  auto frame_at = [&](double t) { return renderer.render(cam, sphere_at(Eigen::Vector3d(speed * t, 0, 0), r), light).color; };
  std::vector<cv::Mat> frames;
  for (double t : exposure_times(0.0, exposure, 33)) frames.push_back(frame_at(t));
  const cv::Mat blurred = average_frames(frames), still = average_frames({frame_at(0.0)});
  const int v = static_cast<int>(std::lround(cam.cy_px));
  const double blur_px = lit_extent(blurred, v, light.background.y()) - lit_extent(still, v, light.background.y());
  const double theory_px = speed * exposure * cam.fx_px / 0.3;
  std::printf("[blur] streak %.1f px, v x exposure = %.1f px (%+.2e)\n", blur_px, theory_px, blur_px / theory_px - 1);
  EXPECT_NEAR(blur_px, theory_px, 0.05 * theory_px);
}

TEST(Render_Distortion, MatchesProjectPoints) {
  auto ctx = make_osmesa_context(2);
  SceneRenderer renderer(*ctx);
  // A wide lens (8 mm, 20 um pixels) 0.1 m away, so the distortion moves points by pixels.
  Camera cam = Camera::look_at(800, 600, 0.008, 20e-6, Eigen::Vector3d(0, -0.1, 0.0), Eigen::Vector3d(0, 0, 0.0), Eigen::Vector3d::UnitZ());
  cam.distortion = {-0.25, 0.08, 0.001, -0.0015, 0.0};
  const DistortionMaps maps = distortion_maps(cam);
  ASSERT_FALSE(maps.empty());
  cv::Mat k = (cv::Mat_<double>(3, 3) << cam.fx_px, 0, cam.cx_px, 0, cam.fy_px, cam.cy_px, 0, 0, 1), rot, rvec, tvec;
  cv::eigen2cv(cam.rotation, rot);
  cv::Rodrigues(rot, rvec);
  cv::eigen2cv(cam.translation, tvec);
  const cv::Mat d(1, 5, CV_64F, cam.distortion.data());
  for (const Eigen::Vector3d& c : {Eigen::Vector3d(0.05, 0, 0.03), Eigen::Vector3d(-0.06, 0.01, -0.04), Eigen::Vector3d(0.0, 0, 0.0)}) {
    const Frame f = renderer.render(cam, sphere_at(c, 0.0015), Lighting{});
    const cv::Mat mask = apply_distortion(maps, f.id, cv::INTER_NEAREST);
    double su = 0, sv = 0, n = 0;
    for (int v = 0; v < mask.rows; ++v)
      for (int u = 0; u < mask.cols; ++u)
        if (mask.at<std::uint16_t>(v, u) == 1) { su += u; sv += v; ++n; }
    ASSERT_GT(n, 20);
    std::vector<cv::Point2d> img;
    cv::projectPoints(std::vector<cv::Point3d>{{c.x(), c.y(), c.z()}}, rvec, tvec, k, d, img);
    const double err = std::hypot(su / n - img[0].x, sv / n - img[0].y);
    const Eigen::Vector2d ideal = cam.project(c);
    std::printf("[distortion] centroid vs cv::projectPoints %.3f px (distortion moved the point %.1f px)\n", err,
                std::hypot(ideal.x() - img[0].x, ideal.y() - img[0].y));
    EXPECT_LT(err, 0.5);
  }
}

TEST(Render_Sensor, ShotAndReadNoiseAndSeed) {
  SensorModel s;
  s.vignetting = 0.0;
  s.bits = 8;
  const cv::Mat light(200, 200, CV_32FC3, cv::Scalar(0.5, 0.5, 0.5));
  const cv::Mat a = expose(light, s, 3), b = expose(light, s, 3), c = expose(light, s, 4);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << "same seed and frame: same noise";
  EXPECT_GT(cv::norm(a, c, cv::NORM_INF), 0.0);
  cv::Scalar mean, sd;
  cv::meanStdDev(a, mean, sd);
  const double e = 0.5 * s.full_well_e, dn_per_e = 255.0 / s.full_well_e;
  const double theory_sd = std::sqrt(e + s.read_noise_e * s.read_noise_e) * dn_per_e;
  const double with_quantisation = std::sqrt(theory_sd * theory_sd + 1.0 / 12.0);
  std::printf("[sensor] mean %.3f DN (expected %.3f), sd %.3f DN (shot+read+quantisation %.3f)\n", mean[0], 0.5 * 255.0, sd[0],
              with_quantisation);
  EXPECT_NEAR(mean[0], 127.5, 0.5);
  EXPECT_NEAR(sd[0], with_quantisation, 0.15 * with_quantisation);
  s.bits = 12;
  EXPECT_EQ(expose(light, s, 0).depth(), CV_16U);
}
