/// @file
/// GpuDevice: what the renderer needs from a platform — a GLES 3.0 context it can make current
/// and a surface it can present to. The renderer always draws into its own framebuffer and
/// reads back from it; presenting copies that to the surface where there is one (pbuffer,
/// window). Implemented in platform/egl; the runtime never sees EGL.
#pragma once

#include <memory>
#include <string>

#include <glm/vec2.hpp>

#include <berann/core/result.hpp>

namespace berann {

class GpuDevice {
 public:
  virtual ~GpuDevice() = default;
  virtual Status make_current() = 0;
  /// Size of the presentable surface in pixels; (0, 0) when there is none (surfaceless).
  virtual glm::ivec2 surface_size() const = 0;
  /// Shows the default framebuffer (eglSwapBuffers); a no-op without a surface.
  virtual Status present() = 0;
  /// "EGL 1.5, GL_RENDERER ..." for logs and benchmark CSVs.
  virtual std::string description() const = 0;
};

}  // namespace berann
