// EGL displays and contexts for the renderer: surfaceless (headless default, Mesa's
// EGL_PLATFORM_SURFACELESS_MESA) and pbuffer. Every EGL failure names the call and decodes
// the error ("eglCreateContext: EGL_BAD_MATCH"). Window surfaces (Wayland, GBM/KMS) are
// separate adapters.
#pragma once

#include <memory>
#include <string>

#include <berann/core/result.hpp>
#include <berann/render/gpu_device.hpp>

namespace berann {

enum class EglSurfaceKind { surfaceless, pbuffer };

struct EglOptions {
  EglSurfaceKind kind = EglSurfaceKind::surfaceless;
  int width = 0;  // pbuffer size
  int height = 0;
};

Result<std::unique_ptr<GpuDevice>> create_egl_device(const EglOptions& options);

// "EGL_BAD_MATCH" etc. for an EGL error code.
std::string egl_error_name(int code);

}  // namespace berann
