#pragma once
// An offscreen OpenGL context. OSMesa (Mesa's llvmpipe) is the one backend today; the interface is
// kept small so an EGL-surfaceless backend can replace it (OSMesa is gone from Mesa 25.1).
#include <memory>
#include <string>

namespace crushlab::render {

class GlContext {
 public:
  virtual ~GlContext() = default;
  virtual void make_current() = 0;
  virtual std::string description() const = 0;  // GL_VERSION / GL_RENDERER
};

// An OpenGL 4.5 core context on OSMesa; `threads` llvmpipe threads (0 = Mesa's default).
// Throws std::runtime_error when no context can be made.
std::unique_ptr<GlContext> make_osmesa_context(int threads);

}  // namespace crushlab::render
