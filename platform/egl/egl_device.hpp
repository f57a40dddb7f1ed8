// EGL displays and contexts for the renderer: surfaceless (headless default, Mesa's
// EGL_PLATFORM_SURFACELESS_MESA) and pbuffer. Every EGL failure names the call and decodes
// the error ("eglCreateContext: EGL_BAD_MATCH"). Window surfaces (Wayland, GBM/KMS) are
// separate adapters.
#pragma once

#include <memory>
#include <string>

#include "core/result.hpp"
#include "render/gpu_device.hpp"

namespace berann {

enum class EglSurfaceKind { surfaceless, pbuffer };

struct EglOptions {
  EglSurfaceKind kind = EglSurfaceKind::surfaceless;
  int width = 0;  // pbuffer size
  int height = 0;
  // Test hook: make the named EGL call fail as if the driver returned its error.
  std::string fail_call_for_test;
};

Result<std::unique_ptr<GpuDevice>> create_egl_device(const EglOptions& options);

// "EGL_BAD_MATCH" etc. for an EGL error code.
std::string egl_error_name(int code);

}  // namespace berann
