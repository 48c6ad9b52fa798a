#include "crushlab/render/scene_renderer.hpp"

#include <GL/gl.h>
#include <GL/glext.h>

#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

#include "shaders.hpp"
#include "shadow_map.hpp"

namespace crushlab::render {

namespace {


// Fills buffer `buf` and points vertex attribute `slot` at it (integer attributes stay integers).
void vertex_attribute(int slot, GLuint buf, const void* data, size_t bytes, int comps, GLenum type, bool integer, GLenum usage) {
  glBindBuffer(GL_ARRAY_BUFFER, buf);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(bytes), data, usage);
  glEnableVertexAttribArray(slot);
  if (integer)
    glVertexAttribIPointer(slot, comps, type, 0, nullptr);
  else
    glVertexAttribPointer(slot, comps, type, GL_FALSE, 0, nullptr);
}

GLuint compile(GLenum type, const char* src) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[4096];
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("shader compile failed: ") + log);
  }
  return s;
}

}  // namespace

GLuint link(const char* vs_src, const char* fs_src) {
  const GLuint vs = compile(GL_VERTEX_SHADER, vs_src), fs = compile(GL_FRAGMENT_SHADER, fs_src);
  const GLuint p = glCreateProgram();
  glAttachShader(p, vs);
  glAttachShader(p, fs);
  glLinkProgram(p);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) throw std::runtime_error("render: shader link failed");
  glDeleteShader(vs);
  glDeleteShader(fs);
  return p;
}

struct MeshGl {
  GLuint vao = 0, vbo = 0;
  GLsizei vertices = 0;
  Eigen::Vector3f albedo;
};

struct RockGl {
  GLuint vao = 0, vbo[3] = {0, 0, 0}, ebo = 0, xform_buf = 0, xform_tex = 0, id_buf = 0, id_tex = 0;
  size_t cells = 0;
  std::vector<RockCells::Face> faces;
  std::vector<std::uint32_t> indices;
  std::vector<std::uint32_t> visible;  // this frame's indices
  std::vector<Eigen::Vector3f> position_m;  // body-frame vertices and their cells: the shadow map's extent
  std::vector<std::uint32_t> vertex_cell;
  bool ready = false;
};

struct SceneRenderer::Gl {
  bool float_light = false;
  GLuint program = 0, mesh_program = 0, rock_program = 0, vao = 0, quad = 0, inst[5] = {0, 0, 0, 0, 0};
  GLuint shadow_sphere_program = 0, shadow_rock_program = 0;
  std::unique_ptr<ShadowMap> shadow;  // made at the first frame with shadows, of that frame's size
  LampView lamp;                      // this frame's view from the lamp (empty: no shadows)
  RockGl rock;
  std::vector<MeshGl> meshes;
  GLuint fbo = 0, tex_color = 0, tex_id = 0, tex_depth = 0, rb_depth = 0;
  int w = 0, h = 0;

  void resize(int width, int height) {
    if (width == w && height == h) return;
    w = width;
    h = height;
    if (fbo) {
      glDeleteFramebuffers(1, &fbo);
      GLuint t[3] = {tex_color, tex_id, tex_depth};
      glDeleteTextures(3, t);
      glDeleteRenderbuffers(1, &rb_depth);
    }
    glGenFramebuffers(1, &fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    auto tex = [&](GLuint& t, GLenum internal, GLenum format, GLenum type, GLenum attach) {
      glGenTextures(1, &t);
      glBindTexture(GL_TEXTURE_2D, t);
      glTexImage2D(GL_TEXTURE_2D, 0, static_cast<GLint>(internal), w, h, 0, format, type, nullptr);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
      glFramebufferTexture2D(GL_FRAMEBUFFER, attach, GL_TEXTURE_2D, t, 0);
    };
    if (float_light)
      tex(tex_color, GL_RGBA32F, GL_RGBA, GL_FLOAT, GL_COLOR_ATTACHMENT0);  // no 8-bit rounding before the sensor
    else
      tex(tex_color, GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE, GL_COLOR_ATTACHMENT0);
    tex(tex_id, GL_R16UI, GL_RED_INTEGER, GL_UNSIGNED_SHORT, GL_COLOR_ATTACHMENT1);
    tex(tex_depth, GL_R32F, GL_RED, GL_FLOAT, GL_COLOR_ATTACHMENT2);
    glGenRenderbuffers(1, &rb_depth);
    glBindRenderbuffer(GL_RENDERBUFFER, rb_depth);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, w, h);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rb_depth);
    const GLenum bufs[3] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2};
    glDrawBuffers(3, bufs);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw std::runtime_error("render: incomplete framebuffer");
  }
};

SceneRenderer::SceneRenderer(GlContext& ctx, bool float_light) : ctx_(ctx), gl_(std::make_unique<Gl>()) {
  ctx_.make_current();
  Gl& g = *gl_;
  g.float_light = float_light;
  g.program = link(shaders::kVertex, shaders::kFragment);
  g.mesh_program = link(shaders::kMeshVertex, shaders::kMeshFragment);
  g.rock_program = link(shaders::kRockVertex, shaders::kRockFragment);
  g.shadow_sphere_program = link(shaders::kShadowSphereVertex, shaders::kShadowSphereFragment);
  g.shadow_rock_program = link(shaders::kRockVertex, shaders::kDepthOnlyFragment);
  glGenVertexArrays(1, &g.vao);
  glBindVertexArray(g.vao);
  const float corners[8] = {-1, -1, 1, -1, -1, 1, 1, 1};
  glGenBuffers(1, &g.quad);
  glBindBuffer(GL_ARRAY_BUFFER, g.quad);
  glBufferData(GL_ARRAY_BUFFER, sizeof corners, corners, GL_STATIC_DRAW);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
  glGenBuffers(5, g.inst);
}

void SceneRenderer::add_mesh(const std::vector<Eigen::Vector3f>& tv, const Eigen::Vector3f& albedo) {
  ctx_.make_current();
  MeshGl m;
  m.albedo = albedo;
  m.vertices = static_cast<GLsizei>(tv.size());
  glGenVertexArrays(1, &m.vao);
  glBindVertexArray(m.vao);
  glGenBuffers(1, &m.vbo);
  glBindBuffer(GL_ARRAY_BUFFER, m.vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(tv.size() * sizeof(Eigen::Vector3f)), tv.data(), GL_STATIC_DRAW);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  gl_->meshes.push_back(m);
}

SceneRenderer::~SceneRenderer() {
  try {
    ctx_.make_current();
  } catch (...) {
    (void)gl_->shadow.release();  // the context is gone: its objects went with it
    return;
  }
  Gl& g = *gl_;
  g.shadow.reset();
  glDeleteProgram(g.shadow_sphere_program);
  glDeleteProgram(g.shadow_rock_program);
  for (auto& m : g.meshes) {
    glDeleteBuffers(1, &m.vbo);
    glDeleteVertexArrays(1, &m.vao);
  }
  glDeleteProgram(g.mesh_program);
  glDeleteProgram(g.rock_program);
  if (g.rock.ready) {
    glDeleteBuffers(3, g.rock.vbo);
    GLuint b[3] = {g.rock.ebo, g.rock.xform_buf, g.rock.id_buf}, t[2] = {g.rock.xform_tex, g.rock.id_tex};
    glDeleteBuffers(3, b);
    glDeleteTextures(2, t);
    glDeleteVertexArrays(1, &g.rock.vao);
  }
  glDeleteBuffers(5, g.inst);
  glDeleteBuffers(1, &g.quad);
  glDeleteVertexArrays(1, &g.vao);
  glDeleteProgram(g.program);
  if (g.fbo) {
    glDeleteFramebuffers(1, &g.fbo);
    GLuint t[3] = {g.tex_color, g.tex_id, g.tex_depth};
    glDeleteTextures(3, t);
    glDeleteRenderbuffers(1, &g.rb_depth);
  }
}

void SceneRenderer::begin_frame(const Camera& camera, const Lighting& light) {
  ctx_.make_current();
  Gl& g = *gl_;
  g.resize(camera.width_px, camera.height_px);
  glBindFramebuffer(GL_FRAMEBUFFER, g.fbo);
  glViewport(0, 0, g.w, g.h);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDisable(GL_DITHER);  // exact, portable colours
  const float bg[4] = {light.background.x(), light.background.y(), light.background.z(), 1.0f};
  const GLuint zero_id[4] = {0, 0, 0, 0};
  const float zero[4] = {0, 0, 0, 0};
  glClearBufferfv(GL_COLOR, 0, bg);
  glClearBufferuiv(GL_COLOR, 1, zero_id);
  glClearBufferfv(GL_COLOR, 2, zero);
  glClearDepth(1.0);
  glClear(GL_DEPTH_BUFFER_BIT);
}

namespace {
// The lamp's shadow map on texture unit 2 (the rock's texture buffers hold 0 and 1).
void set_shadow_uniforms(GLuint program, const Eigen::Matrix4f& view, const LampView& lamp, const ShadowMap* map) {
  const bool on = map != nullptr && !lamp.empty;
  glUniform1i(glGetUniformLocation(program, "shadows"), on ? 1 : 0);
  glUniform1i(glGetUniformLocation(program, "shadow_map"), 2);
  if (!on) return;
  const Eigen::Matrix4f lamp_from_view = lamp.proj * lamp.view * view.inverse();
  glUniformMatrix4fv(glGetUniformLocation(program, "lamp_from_view"), 1, GL_FALSE, lamp_from_view.data());
  // Three texels of depth: the 3 x 3 filter's neighbours on a surface sloping up to ~55 degrees to the map.
  glUniform1f(glGetUniformLocation(program, "shadow_bias"), 3.0f * lamp.texel_m / std::max(lamp.depth_m, 1e-9f));
  glActiveTexture(GL_TEXTURE2);
  glBindTexture(GL_TEXTURE_2D, map->texture());
  glActiveTexture(GL_TEXTURE0);
}

void set_common_uniforms(GLuint program, const Camera& camera, const Lighting& light, const LampView& lamp_view, const ShadowMap* map) {
  glUseProgram(program);
  const Eigen::Matrix4f view = camera.gl_view(), proj = camera.gl_projection();
  set_shadow_uniforms(program, view, lamp_view, map);
  glUniformMatrix4fv(glGetUniformLocation(program, "view"), 1, GL_FALSE, view.data());
  glUniformMatrix4fv(glGetUniformLocation(program, "proj"), 1, GL_FALSE, proj.data());
  const Eigen::Vector3f lamp = (view.topLeftCorner<3, 3>() * light.direction_to_lamp).normalized();
  glUniform3f(glGetUniformLocation(program, "lamp_view"), lamp.x(), lamp.y(), lamp.z());
  glUniform1f(glGetUniformLocation(program, "intensity"), light.intensity);
  glUniform1f(glGetUniformLocation(program, "ambient"), light.ambient);
}
}  // namespace

void SceneRenderer::draw_meshes(const Camera& camera, const Lighting& light) {
  Gl& g = *gl_;
  if (g.meshes.empty()) return;
  set_common_uniforms(g.mesh_program, camera, light, g.lamp, g.shadow.get());
  for (const auto& m : g.meshes) {
    glUniform3f(glGetUniformLocation(g.mesh_program, "albedo"), m.albedo.x(), m.albedo.y(), m.albedo.z());
    glBindVertexArray(m.vao);
    glDrawArrays(GL_TRIANGLES, 0, m.vertices);
  }
}

Frame SceneRenderer::read_frame() {
  Gl& g = *gl_;
  glFinish();
  Frame f;
  cv::Mat rgba(g.h, g.w, g.float_light ? CV_32FC4 : CV_8UC4), id(g.h, g.w, CV_16UC1), depth(g.h, g.w, CV_32FC1);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_COLOR_ATTACHMENT0);
  glReadPixels(0, 0, g.w, g.h, GL_RGBA, g.float_light ? GL_FLOAT : GL_UNSIGNED_BYTE, rgba.data);
  glReadBuffer(GL_COLOR_ATTACHMENT1);
  glReadPixels(0, 0, g.w, g.h, GL_RED_INTEGER, GL_UNSIGNED_SHORT, id.data);
  glReadBuffer(GL_COLOR_ATTACHMENT2);
  glReadPixels(0, 0, g.w, g.h, GL_RED, GL_FLOAT, depth.data);
  if (glGetError() != GL_NO_ERROR) throw std::runtime_error("render: OpenGL error while reading the frame back");
  // OpenGL rows run bottom-up.
  cv::flip(rgba, rgba, 0);
  cv::flip(id, f.id, 0);
  cv::flip(depth, f.depth, 0);
  cv::cvtColor(rgba, f.color, cv::COLOR_RGBA2BGR);
  return f;
}

// The lamp's view of this frame's casters and, with shadows on, the map made ready for them.
bool SceneRenderer::begin_shadow(const Lighting& light, const std::vector<Eigen::Vector3f>& centre_m, const std::vector<float>& radius_m) {
  Gl& g = *gl_;
  g.lamp = LampView{};
  if (!light.shadows || centre_m.empty()) return false;
  if (!g.shadow || g.shadow->px() != light.shadow_map_px) g.shadow = std::make_unique<ShadowMap>(light.shadow_map_px);
  g.lamp = fit_lamp_view(light.direction_to_lamp, centre_m, radius_m, light.shadow_map_px);
  g.shadow->begin();
  return true;
}

namespace {
void set_lamp_matrices(GLuint program, const LampView& lamp) {
  glUseProgram(program);
  glUniformMatrix4fv(glGetUniformLocation(program, "view"), 1, GL_FALSE, lamp.view.data());
  glUniformMatrix4fv(glGetUniformLocation(program, "proj"), 1, GL_FALSE, lamp.proj.data());
}
}  // namespace

Frame SceneRenderer::render(const Camera& camera, const SphereInstances& s, const Lighting& light) {
  ctx_.make_current();
  Gl& g = *gl_;
  const GLsizei n = static_cast<GLsizei>(s.centre_m.size());
  glBindVertexArray(g.vao);
  auto upload = [&](int slot, GLuint buf, const void* data, size_t bytes, int comps, GLenum type, bool integer) {
    vertex_attribute(slot, buf, data, bytes, comps, type, integer, GL_STREAM_DRAW);
    glVertexAttribDivisor(slot, 1);  // one value per instance
  };
  upload(1, g.inst[0], s.centre_m.data(), n * sizeof(Eigen::Vector3f), 3, GL_FLOAT, false);
  upload(2, g.inst[1], s.radius_m.data(), n * sizeof(float), 1, GL_FLOAT, false);
  upload(3, g.inst[2], s.albedo.data(), n * sizeof(Eigen::Vector3f), 3, GL_FLOAT, false);
  upload(4, g.inst[3], s.id.data(), n * sizeof(std::uint16_t), 1, GL_UNSIGNED_SHORT, true);
  if (begin_shadow(light, s.centre_m, s.radius_m)) {
    set_lamp_matrices(g.shadow_sphere_program, g.lamp);
    glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, n);
  }
  begin_frame(camera, light);
  set_common_uniforms(g.program, camera, light, g.lamp, g.shadow.get());
  glBindVertexArray(g.vao);
  if (n > 0) glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, n);
  draw_meshes(camera, light);
  return read_frame();
}

void SceneRenderer::set_rock(const RockCells& cells) {
  ctx_.make_current();
  RockGl& r = gl_->rock;
  if (!r.ready) {
    glGenVertexArrays(1, &r.vao);
    glGenBuffers(3, r.vbo);
    glGenBuffers(1, &r.ebo);
    glGenBuffers(1, &r.xform_buf);
    glGenBuffers(1, &r.id_buf);
    glGenTextures(1, &r.xform_tex);
    glGenTextures(1, &r.id_tex);
    r.ready = true;
  }
  glBindVertexArray(r.vao);
  auto attrib = [&](int slot, const void* data, size_t bytes, int comps, bool integer) {
    vertex_attribute(slot, r.vbo[slot], data, bytes, comps, integer ? GL_UNSIGNED_INT : GL_FLOAT, integer, GL_STATIC_DRAW);
  };
  attrib(0, cells.position_m.data(), cells.position_m.size() * sizeof(Eigen::Vector3f), 3, false);
  attrib(1, cells.normal.data(), cells.normal.size() * sizeof(Eigen::Vector3f), 3, false);
  attrib(2, cells.vertex_cell.data(), cells.vertex_cell.size() * sizeof(std::uint32_t), 1, true);
  r.position_m = cells.position_m;
  r.vertex_cell = cells.vertex_cell;
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, r.ebo);
  r.cells = cells.site_m.size();
  r.faces = cells.faces;
  r.indices = cells.indices;
}

namespace {
// The shown cells' vertices in the world: the casters' extent for the lamp's view.
std::vector<Eigen::Vector3f> cell_vertices_world(const RockGl& r, const RockPose& pose) {
  std::vector<Eigen::Vector3f> out;
  out.reserve(r.position_m.size());
  for (size_t i = 0; i < r.position_m.size(); ++i) {
    const std::uint32_t c = r.vertex_cell[i];
    if (pose.group[c] < 0) continue;
    out.push_back(pose.rotation[c] * r.position_m[i] + pose.translation_m[c]);
  }
  return out;
}
}  // namespace

Frame SceneRenderer::render_rock(const Camera& camera, const RockPose& pose, const Lighting& light) {
  Gl& g = *gl_;
  RockGl& r = g.rock;
  if (!r.ready) throw std::logic_error("render_rock: set_rock first");
  if (pose.rotation.size() != r.cells || pose.translation_m.size() != r.cells || pose.group.size() != r.cells ||
      pose.mask_id.size() != r.cells)
    throw std::invalid_argument("render_rock: the pose does not match the rock's cells");
  ctx_.make_current();
  // Faces between two cells of one fragment are inside it.
  r.visible.clear();
  for (const auto& f : r.faces) {
    if (pose.group[f.cell] < 0) continue;  // hidden
    if (f.neighbour >= 0 && pose.group[f.neighbour] == pose.group[f.cell]) continue;
    r.visible.insert(r.visible.end(), r.indices.begin() + f.first_index, r.indices.begin() + f.first_index + f.index_count);
  }
  std::vector<float> xf(12 * r.cells);
  for (size_t c = 0; c < r.cells; ++c)
    for (int row = 0; row < 3; ++row) {
      for (int col = 0; col < 3; ++col) xf[12 * c + 4 * row + col] = pose.rotation[c](row, col);
      xf[12 * c + 4 * row + 3] = pose.translation_m[c][row];
    }
  glUseProgram(g.rock_program);
  glActiveTexture(GL_TEXTURE0);
  glBindBuffer(GL_TEXTURE_BUFFER, r.xform_buf);
  glBufferData(GL_TEXTURE_BUFFER, static_cast<GLsizeiptr>(xf.size() * sizeof(float)), xf.data(), GL_STREAM_DRAW);
  glBindTexture(GL_TEXTURE_BUFFER, r.xform_tex);
  glTexBuffer(GL_TEXTURE_BUFFER, GL_RGBA32F, r.xform_buf);
  glActiveTexture(GL_TEXTURE1);
  glBindBuffer(GL_TEXTURE_BUFFER, r.id_buf);
  glBufferData(GL_TEXTURE_BUFFER, static_cast<GLsizeiptr>(pose.mask_id.size() * sizeof(std::uint16_t)), pose.mask_id.data(),
               GL_STREAM_DRAW);
  glBindTexture(GL_TEXTURE_BUFFER, r.id_tex);
  glTexBuffer(GL_TEXTURE_BUFFER, GL_R16UI, r.id_buf);
  glBindVertexArray(r.vao);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, r.ebo);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(r.visible.size() * sizeof(std::uint32_t)), r.visible.data(),
               GL_STREAM_DRAW);
  const auto draw_cells = [&](GLuint program) {
    glUniform1i(glGetUniformLocation(program, "xform"), 0);
    glUniform1i(glGetUniformLocation(program, "cell_id"), 1);
    glBindVertexArray(r.vao);
    if (!r.visible.empty()) glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(r.visible.size()), GL_UNSIGNED_INT, nullptr);
  };
  if (begin_shadow(light, cell_vertices_world(r, pose), {})) {
    set_lamp_matrices(g.shadow_rock_program, g.lamp);
    draw_cells(g.shadow_rock_program);
  }
  begin_frame(camera, light);
  set_common_uniforms(g.rock_program, camera, light, g.lamp, g.shadow.get());
  glUniform3f(glGetUniformLocation(g.rock_program, "rock_albedo"), light.rock_albedo.x(), light.rock_albedo.y(), light.rock_albedo.z());
  glUniform1f(glGetUniformLocation(g.rock_program, "variation"), light.rock_variation);
  draw_cells(g.rock_program);
  glActiveTexture(GL_TEXTURE0);
  draw_meshes(camera, light);
  return read_frame();
}

}  // namespace crushlab::render
