#pragma once
// The scene: static meshes (plate, chamber, tray) and either the sub-spheres (dem look) or the rock
// cells (photo look). Spheres are impostors: one instanced quad each, ray-cast in the fragment shader,
// so silhouettes and depth are exact (no tessellation). Rock cells are triangles moved per cell on
// the GPU (a texture buffer of per-cell transforms), shaded as limestone: procedural albedo variation
// (value-noise fBm fixed to the rock) and the Oren–Nayar rough-diffuse model (Oren & Nayar 1994,
// the qualitative form, sigma = 0.5). Three outputs per frame: colour (one directional lamp plus
// ambient), a 16-bit id mask (0 = background) and the depth along the camera's z (m).
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Dense>
#include <opencv2/core.hpp>

#include "crushlab/render/camera.hpp"
#include "crushlab/render/gl_context.hpp"
#include "crushlab/render/rock_cells.hpp"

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
  Eigen::Vector3f rock_albedo = Eigen::Vector3f(0.62f, 0.60f, 0.56f);  // limestone, linear RGB
  float rock_variation = 0.25f;                                       // relative albedo variation
  bool shadows = true;    // the lamp's cast shadows (shadow mapping, shadow_map.hpp): fragments on the tray, plate and each other
  int shadow_map_px = 2048;  // the shadow map's side (texels over the casters' extent as the lamp sees it)
};

class SceneRenderer {
 public:
  // float_light: keep light in float (RGBA32F) up to the sensor, for 10/12-bit output; else 8 bits
  // per channel (half the read-back: the default for 8-bit frames).
  explicit SceneRenderer(GlContext& ctx, bool float_light = false);
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  // A static triangle mesh drawn with every frame (plate, chamber): lit flat, id 0 in the mask.
  void add_mesh(const std::vector<Eigen::Vector3f>& triangle_vertices_m, const Eigen::Vector3f& albedo);

  Frame render(const Camera& camera, const SphereInstances& spheres, const Lighting& light);

  // The photo look: the rock's cells, uploaded once, then drawn in any pose.
  void set_rock(const RockCells& cells);
  Frame render_rock(const Camera& camera, const RockPose& pose, const Lighting& light);

 private:
  struct Gl;
  void begin_frame(const Camera& camera, const Lighting& light);
  bool begin_shadow(const Lighting& light, const std::vector<Eigen::Vector3f>& centre_m, const std::vector<float>& radius_m);
  void draw_meshes(const Camera& camera, const Lighting& light);
  Frame read_frame();
  GlContext& ctx_;
  std::unique_ptr<Gl> gl_;
};

}  // namespace crushlab::render
