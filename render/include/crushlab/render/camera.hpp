#pragma once
// Pinhole camera with OpenCV's conventions: camera frame x right, y down, z forward; pixel (0, 0)
// centred at u = v = 0; lens distortion in OpenCV's (k1, k2, p1, p2, k3) model. Intrinsics follow
// from the physical lens: fx = focal length / pixel pitch. Stored as OpenCV FileStorage YAML, so
// imaging/ (and any OpenCV program) reads the same file.
#include <Eigen/Dense>
#include <array>
#include <filesystem>
#include <string>

namespace crushlab::render {

struct Camera {
  int width_px = 1024, height_px = 1024;
  double fx_px = 0.0, fy_px = 0.0, cx_px = 0.0, cy_px = 0.0;
  std::array<double, 5> distortion{0, 0, 0, 0, 0};  // k1, k2, p1, p2, k3
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // world -> camera
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();   // world -> camera (m)
  double near_m = 1e-3, far_m = 10.0;

  // Camera at `eye` looking at `target`, with `up` towards the top of the image.
  static Camera look_at(int width_px, int height_px, double focal_length_m, double pixel_pitch_m,
                        const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up);

  Eigen::Vector3d to_camera(const Eigen::Vector3d& world) const { return rotation * world + translation; }
  // Pinhole projection without distortion (pixels).
  Eigen::Vector2d project(const Eigen::Vector3d& world) const;
  // OpenGL view and projection matrices reproducing project() on the read-back image (rows top-down).
  Eigen::Matrix4f gl_view() const;
  Eigen::Matrix4f gl_projection() const;

  void save_yaml(const std::filesystem::path& file) const;  // OpenCV FileStorage
  static Camera load_yaml(const std::filesystem::path& file);
};

}  // namespace crushlab::render
