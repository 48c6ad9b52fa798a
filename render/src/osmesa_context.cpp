// OSMesa offscreen context (Mesa 22.3 llvmpipe). libOSMesa exports every GL entry point, so only it
// is linked (never libGL/libOpenGL beside it: calls would reach do-nothing stubs).
#include <GL/osmesa.h>

#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "crushlab/render/gl_context.hpp"

namespace crushlab::render {

namespace {
class OsmesaContext final : public GlContext {
 public:
  explicit OsmesaContext(int threads) {
    // llvmpipe reads its thread count from the environment when the context is created.
    if (threads > 0) ::setenv("LP_NUM_THREADS", std::to_string(threads).c_str(), 1);
    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION, 4, OSMESA_CONTEXT_MINOR_VERSION, 5, 0};
    ctx_ = OSMesaCreateContextAttribs(attribs, nullptr);
    if (ctx_ == nullptr) throw std::runtime_error("OSMesa: cannot create an OpenGL 4.5 core context");
    make_current();
  }
  ~OsmesaContext() override {
    if (ctx_ != nullptr) OSMesaDestroyContext(ctx_);
  }
  void make_current() override {
    // The default framebuffer is a 1x1 buffer: all rendering goes to framebuffer objects.
    if (!OSMesaMakeCurrent(ctx_, buffer_.data(), GL_UNSIGNED_BYTE, 1, 1))
      throw std::runtime_error("OSMesa: cannot make the context current");
  }
  std::string description() const override {
    const auto* v = reinterpret_cast<const char*>(glGetString(GL_VERSION));
    const auto* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    return std::string(v ? v : "?") + " / " + (r ? r : "?");
  }

 private:
  OSMesaContext ctx_ = nullptr;
  std::vector<unsigned char> buffer_ = std::vector<unsigned char>(4, 0);
};
}  // namespace

std::unique_ptr<GlContext> make_osmesa_context(int threads) { return std::make_unique<OsmesaContext>(threads); }

}  // namespace crushlab::render
