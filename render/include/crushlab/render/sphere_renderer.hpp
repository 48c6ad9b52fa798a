#pragma once
// Spheres drawn as impostors: one instanced quad each, ray-cast in the fragment shader, so
// silhouettes and depth are exact (no tessellation). Three outputs per frame: colour (lit by one
// directional lamp, Lambert), a 16-bit id mask (0 = background) and the depth along the camera's z (m).
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Dense>
#include <opencv2/core.hpp>

#include "crushlab/render/camera.hpp"
#include "crushlab/render/gl_context.hpp"

namespace crushlab::render {

struct SphereInstances {
  std::vector<Eigen::Vector3f> centre_m;
  std::vector<float> radius_m;
  std::vector<Eigen::Vector3f> albedo;  // linear RGB in [0, 1]
  std::vector<std::uint16_t> id;        // written to the mask; 0 = background
};

struct Frame {
  cv::Mat color;  // BGR (OpenCV's order), rows top-down: CV_32FC3 in [0, 1] with float_light, else CV_8UC3
  cv::Mat id;     // CV_16UC1
  cv::Mat depth;  // CV_32FC1, camera z (m); 0 where nothing was hit
};

struct Lighting {
  Eigen::Vector3f direction_to_lamp = Eigen::Vector3f(0.3f, -0.5f, -0.8f).normalized();  // world frame
  float intensity = 1.0f;
  float ambient = 0.15f;
  Eigen::Vector3f background = Eigen::Vector3f(0.02f, 0.02f, 0.02f);
};

class SphereRenderer {
 public:
  // float_light: keep light in float (RGBA32F) up to the sensor, for 10/12-bit output; else 8 bits
  // per channel (half the read-back: the default for 8-bit frames).
  explicit SphereRenderer(GlContext& ctx, bool float_light = false);
  ~SphereRenderer();
  SphereRenderer(const SphereRenderer&) = delete;
  SphereRenderer& operator=(const SphereRenderer&) = delete;

  // A static triangle mesh drawn with every frame (plate, chamber): lit flat, id 0 in the mask.
  void add_mesh(const std::vector<Eigen::Vector3f>& triangle_vertices_m, const Eigen::Vector3f& albedo);

  Frame render(const Camera& camera, const SphereInstances& spheres, const Lighting& light);

 private:
  struct Gl;
  GlContext& ctx_;
  std::unique_ptr<Gl> gl_;
};

}  // namespace crushlab::render
