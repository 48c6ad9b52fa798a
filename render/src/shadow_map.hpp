#pragma once
// The lamp's shadow map (private to render/src): the casters' depth seen from the lamp, an
// orthographic view along its direction (the lab's lamp is far beside the scene's size: a directional
// light), fitted to the casters so that its texels are as small as they can be. Casters are the rock's
// fragments (or sub-spheres); every surface receives (the shaders' lamp_visible, shaders.cpp). A
// receiver outside the casters' footprint along the lamp cannot be shadowed and reads as lit.
#include <GL/gl.h>

#include <Eigen/Dense>
#include <vector>

namespace crushlab::render {

struct LampView {
  Eigen::Matrix4f view = Eigen::Matrix4f::Identity(), proj = Eigen::Matrix4f::Identity();  // world -> lamp clip
  float texel_m = 0.0f;  // the map's texel on the casters
  float depth_m = 0.0f;  // the depth range the map spans
  bool empty = true;     // no caster: nothing is shadowed
};

// The view from the lamp (to_lamp: the direction towards it, world frame) holding every caster:
// spheres (centre, radius) or points (radius 0).
LampView fit_lamp_view(const Eigen::Vector3f& to_lamp, const std::vector<Eigen::Vector3f>& centre_m, const std::vector<float>& radius_m,
                       int map_px);

// The depth texture and its framebuffer (needs a current GL context).
class ShadowMap {
 public:
  explicit ShadowMap(int px);
  ~ShadowMap();
  ShadowMap(const ShadowMap&) = delete;
  ShadowMap& operator=(const ShadowMap&) = delete;
  void begin() const;  // binds and clears it, sets the viewport; the caller draws the casters
  GLuint texture() const { return tex_; }
  int px() const { return px_; }

 private:
  int px_;
  GLuint fbo_ = 0, tex_ = 0;
};

}  // namespace crushlab::render
