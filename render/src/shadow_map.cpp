#include "shadow_map.hpp"

#include <GL/glext.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace crushlab::render {

LampView fit_lamp_view(const Eigen::Vector3f& to_lamp, const std::vector<Eigen::Vector3f>& centre_m, const std::vector<float>& radius_m,
                       int map_px) {
  LampView lv;
  if (centre_m.empty()) return lv;
  const Eigen::Vector3f w = to_lamp.normalized();
  const Eigen::Vector3f helper = std::abs(w.z()) < 0.9f ? Eigen::Vector3f(0, 0, 1) : Eigen::Vector3f(1, 0, 0);
  const Eigen::Vector3f u = helper.cross(w).normalized(), v = w.cross(u);  // u x v = w: a rotation
  constexpr float inf = std::numeric_limits<float>::infinity();
  Eigen::Vector3f lo(inf, inf, inf), hi(-inf, -inf, -inf);
  for (size_t i = 0; i < centre_m.size(); ++i) {
    const float r = radius_m.empty() ? 0.0f : radius_m[i];
    const Eigen::Vector3f p(u.dot(centre_m[i]), v.dot(centre_m[i]), w.dot(centre_m[i]));
    lo = lo.cwiseMin(p - Eigen::Vector3f::Constant(r));
    hi = hi.cwiseMax(p + Eigen::Vector3f::Constant(r));
  }
  const float extent = std::max({hi.x() - lo.x(), hi.y() - lo.y(), 1e-6f});
  const float margin = 2.0f * extent / static_cast<float>(map_px);  // two texels round the casters
  lo -= Eigen::Vector3f::Constant(margin), hi += Eigen::Vector3f::Constant(margin);
  lv.texel_m = (extent + 2.0f * margin) / static_cast<float>(map_px);
  // View: x along u, y along v, looking down -w from just above the highest caster.
  lv.view.setIdentity();
  lv.view.row(0).head<3>() = u.transpose();
  lv.view.row(1).head<3>() = v.transpose();
  lv.view.row(2).head<3>() = w.transpose();
  lv.view(2, 3) = -hi.z();
  // glOrtho(l, r, b, t, near 0, far): the casters' depth; what lies farther (receivers) clamps to 1.
  const float l = lo.x(), r = hi.x(), b = lo.y(), t = hi.y(), n = 0.0f, f = hi.z() - lo.z();
  lv.depth_m = f - n;
  lv.proj.setZero();
  lv.proj(0, 0) = 2.0f / (r - l), lv.proj(0, 3) = -(r + l) / (r - l);
  lv.proj(1, 1) = 2.0f / (t - b), lv.proj(1, 3) = -(t + b) / (t - b);
  lv.proj(2, 2) = -2.0f / (f - n), lv.proj(2, 3) = -(f + n) / (f - n);
  lv.proj(3, 3) = 1.0f;
  lv.empty = false;
  return lv;
}

ShadowMap::ShadowMap(int px) : px_(px) {
  glGenTextures(1, &tex_);
  glBindTexture(GL_TEXTURE_2D, tex_);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT32F, px_, px_, 0, GL_DEPTH_COMPONENT, GL_FLOAT, nullptr);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glGenFramebuffers(1, &fbo_);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, tex_, 0);
  glDrawBuffer(GL_NONE);
  glReadBuffer(GL_NONE);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    glDeleteFramebuffers(1, &fbo_);
    glDeleteTextures(1, &tex_);
    throw std::runtime_error("render: incomplete shadow-map framebuffer");
  }
}

ShadowMap::~ShadowMap() {
  glDeleteFramebuffers(1, &fbo_);
  glDeleteTextures(1, &tex_);
}

void ShadowMap::begin() const {
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glViewport(0, 0, px_, px_);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glClearDepth(1.0);
  glClear(GL_DEPTH_BUFFER_BIT);
}

}  // namespace crushlab::render
