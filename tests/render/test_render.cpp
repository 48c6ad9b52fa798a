// The renderer against the pinhole model: a sphere's mask against its exact projected ellipse,
// ids and depth, determinism, the camera file.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/core.hpp>

#include "crushlab/render.hpp"

using namespace crushlab::render;

namespace {

// The image of a sphere (centre c in camera coordinates, radius R) under a pinhole camera is the
// ellipse d^T M d = 0, d = (x, y, 1) in normalised coordinates, M = c c^T - (|c|^2 - R^2) I.
struct Ellipse {
  Eigen::Vector2d centre_px;
  double area_px2;
};
Ellipse projected_sphere(const Camera& cam, const Eigen::Vector3d& world_centre, double r) {
  const Eigen::Vector3d c = cam.to_camera(world_centre);
  const Eigen::Matrix3d m = c * c.transpose() - (c.squaredNorm() - r * r) * Eigen::Matrix3d::Identity();
  const Eigen::Matrix2d m2 = m.topLeftCorner<2, 2>();
  const Eigen::Vector2d centre = -m2.inverse() * m.topRightCorner<2, 1>();
  const double area = M_PI * std::abs(m.determinant()) / std::pow(m2.determinant(), 1.5);
  return {{cam.fx_px * centre.x() + cam.cx_px, cam.fy_px * centre.y() + cam.cy_px}, area * cam.fx_px * cam.fy_px};
}

struct Mask {
  Eigen::Vector2d centroid;
  double area;
};
Mask mask_of(const cv::Mat& id, std::uint16_t which) {
  double sx = 0, sy = 0, n = 0;
  for (int v = 0; v < id.rows; ++v)
    for (int u = 0; u < id.cols; ++u)
      if (id.at<std::uint16_t>(v, u) == which) {
        sx += u;
        sy += v;
        ++n;
      }
  return {{sx / n, sy / n}, n};
}

Camera test_camera() {
  // 100 mm lens, 20 um pixels, 0.3 m away: a 15 mm ball is about 250 px across.
  return Camera::look_at(640, 480, 0.1, 20e-6, Eigen::Vector3d(0, -0.3, 0.02), Eigen::Vector3d(0, 0, 0.02),
                         Eigen::Vector3d::UnitZ());
}

SphereInstances one_sphere(const Eigen::Vector3d& c, double r, std::uint16_t id = 1) {
  SphereInstances s;
  s.centre_m.push_back(c.cast<float>());
  s.radius_m.push_back(static_cast<float>(r));
  s.albedo.emplace_back(0.8f, 0.7f, 0.6f);
  s.id.push_back(id);
  return s;
}

}  // namespace

TEST(Render_SphereProjection, MaskMatchesThePinholeEllipse) {
  auto ctx = make_osmesa_context(2);
  std::printf("[render] %s\n", ctx->description().c_str());
  SceneRenderer renderer(*ctx);
  const Camera cam = test_camera();
  const double r = 0.0075;
  for (const Eigen::Vector3d& c : {Eigen::Vector3d(0, 0, 0.02), Eigen::Vector3d(0.01, 0.0, 0.025), Eigen::Vector3d(-0.012, 0.02, 0.018)}) {
    const Frame f = renderer.render(cam, one_sphere(c, r), Lighting{});
    const Mask m = mask_of(f.id, 1);
    const Ellipse e = projected_sphere(cam, c, r);
    std::printf("[render] sphere at (%.3f, %.3f, %.3f): centroid error %.4f px, area %.1f px^2 vs %.1f (%+.2e)\n", c.x(), c.y(),
                c.z(), (m.centroid - e.centre_px).norm(), m.area, e.area_px2, m.area / e.area_px2 - 1);
    EXPECT_LT((m.centroid - e.centre_px).norm(), 0.25);
    EXPECT_NEAR(m.area, e.area_px2, 0.01 * e.area_px2);
    // The pinhole centre of the sphere itself projects near (not exactly on) the ellipse centre.
    EXPECT_LT((cam.project(c) - e.centre_px).norm(), 5.0);
  }
}

TEST(Render_SphereProjection, IdsDepthAndOcclusion) {
  auto ctx = make_osmesa_context(2);
  SceneRenderer renderer(*ctx);
  const Camera cam = test_camera();
  SphereInstances s = one_sphere(Eigen::Vector3d(0, 0, 0.02), 0.005, 7);
  // A second, larger sphere behind the first, partly hidden by it.
  s.centre_m.emplace_back(0.004f, 0.05f, 0.02f);
  s.radius_m.push_back(0.01f);
  s.albedo.emplace_back(0.2f, 0.4f, 0.9f);
  s.id.push_back(9);
  const Frame f = renderer.render(cam, s, Lighting{});
  const Eigen::Vector2d p = cam.project(Eigen::Vector3d(0, 0, 0.02));
  const int u = static_cast<int>(std::lround(p.x())), v = static_cast<int>(std::lround(p.y()));
  EXPECT_EQ(f.id.at<std::uint16_t>(v, u), 7) << "the front sphere hides the back one";
  EXPECT_NEAR(f.depth.at<float>(v, u), 0.3 - 0.005, 1e-5) << "depth = camera z of the front surface";
  EXPECT_GT(mask_of(f.id, 9).area, 100.0) << "the back sphere shows around the front one";
  EXPECT_EQ(f.id.at<std::uint16_t>(0, 0), 0) << "background";
  EXPECT_EQ(f.depth.at<float>(0, 0), 0.0f);
}

TEST(Render_SphereProjection, SameInputSameBytes) {
  auto ctx = make_osmesa_context(2);
  SceneRenderer renderer(*ctx);
  const Camera cam = test_camera();
  const auto s = one_sphere(Eigen::Vector3d(0.01, 0, 0.02), 0.006);
  const Frame a = renderer.render(cam, s, Lighting{}), b = renderer.render(cam, s, Lighting{});
  EXPECT_EQ(cv::norm(a.color, b.color, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.id, b.id, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a.color, cv::NORM_INF), 50.0) << "the frame must not be black";
  SceneRenderer precise(*ctx, true);
  const Frame p = precise.render(cam, s, Lighting{});
  EXPECT_EQ(p.color.type(), CV_32FC3);
  cv::Mat p8;
  p.color.convertTo(p8, CV_8UC3, 255.0);
  EXPECT_LE(cv::norm(p8, a.color, cv::NORM_INF), 1.0) << "float and 8-bit light agree to rounding";
}

TEST(Render_Camera, FileStorageRoundTrip) {
  Camera c = test_camera();
  c.distortion = {-0.1, 0.02, 0.001, -0.002, 0.003};
  const auto file = std::filesystem::temp_directory_path() / "crushlab_camera.yaml";
  c.save_yaml(file);
  const Camera d = Camera::load_yaml(file);
  EXPECT_EQ(d.width_px, c.width_px);
  EXPECT_DOUBLE_EQ(d.fx_px, c.fx_px);
  EXPECT_DOUBLE_EQ(d.cy_px, c.cy_px);
  EXPECT_EQ(d.distortion, c.distortion);
  EXPECT_TRUE(d.rotation.isApprox(c.rotation, 1e-15));
  cv::FileStorage fs(file.string(), cv::FileStorage::READ);  // plain OpenCV reads it
  cv::Mat k;
  fs["camera_matrix"] >> k;
  EXPECT_DOUBLE_EQ(k.at<double>(0, 0), c.fx_px);
}

// Cast shadows against the closed form: a sphere of radius R at height h over the plane z = 0, lit by
// a lamp in direction L (to the lamp), throws the cylinder of radius R along L onto the plane: an
// ellipse centred at the sphere's foot less h L_xy / L_z, of area pi R^2 / L_z. Seen from straight
// above by a pinhole camera at height H, the plane maps at H / f metres per pixel. The mask and depth
// (the truth) do not depend on shadows.
TEST(Render_Shadow, SphereOverPlaneCastsItsEllipse) {
  auto ctx = make_osmesa_context(2);
  SceneRenderer renderer(*ctx);
  const double H = 0.3, R = 0.01, h = 0.06;
  const Camera cam = Camera::look_at(640, 480, 0.035, 20e-6, Eigen::Vector3d(0, 0, H), Eigen::Vector3d(0, 0, 0), Eigen::Vector3d::UnitY());
  const float big = 0.2f;
  renderer.add_mesh({{-big, -big, 0}, {big, -big, 0}, {big, big, 0}, {-big, -big, 0}, {big, big, 0}, {-big, big, 0}}, Eigen::Vector3f(0.5f, 0.5f, 0.5f));
  Lighting light;
  light.direction_to_lamp = Eigen::Vector3f(0.5f, 0.0f, 1.0f).normalized();
  const Frame lit = renderer.render(cam, one_sphere(Eigen::Vector3d(0, 0, h), R), light);
  Lighting off = light;
  off.shadows = false;
  const Frame unshadowed = renderer.render(cam, one_sphere(Eigen::Vector3d(0, 0, h), R), off);
  const double lz = light.direction_to_lamp.z(), m_per_px = H / cam.fx_px;
  // Plane pixels (id 0, depth H) darker than halfway between lit (albedo (ambient + L_z)) and ambient only.
  const double level = 0.5 * 0.5 * (2.0 * light.ambient + lz) * 255.0;
  const auto shadow = [&](const Frame& f) {
    double n = 0, sx = 0, sy = 0;
    for (int v = 0; v < f.id.rows; ++v)
      for (int u = 0; u < f.id.cols; ++u)
        if (f.id.at<std::uint16_t>(v, u) == 0 && std::abs(f.depth.at<float>(v, u) - H) < 1e-4 && f.color.at<cv::Vec3b>(v, u)[1] < level) {
          ++n;
          sx += u;
          sy += v;
        }
    return Eigen::Vector3d(n, n > 0 ? sx / n : 0.0, n > 0 ? sy / n : 0.0);
  };
  const Eigen::Vector3d s = shadow(lit);
  const double area = s.x() * m_per_px * m_per_px, exact = M_PI * R * R / lz;
  const Eigen::Vector2d centre = cam.project(Eigen::Vector3d(-h * light.direction_to_lamp.x() / lz, 0, 0));
  std::printf("[render] shadow: area %.4e m^2 vs pi R^2 / L_z %.4e (%+.2e); centre (%.2f, %.2f) px vs (%.2f, %.2f)\n", area, exact, area / exact - 1,
              s.y(), s.z(), centre.x(), centre.y());
  EXPECT_NEAR(area, exact, 0.02 * exact);
  EXPECT_LT((Eigen::Vector2d(s.y(), s.z()) - centre).norm(), 0.5);
  EXPECT_EQ(shadow(unshadowed).x(), 0.0) << "shadows off: the plane is lit everywhere";
  EXPECT_EQ(cv::norm(lit.id, unshadowed.id, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(lit.depth, unshadowed.depth, cv::NORM_INF), 0.0);
}
