// The one EGL config request of the platform's devices: GLES 3, RGB 8 bits, with the alpha and
// depth bits and the surface type a device needs (pbuffer, window, none for surfaceless); and
// the steps every window device shares: the platform display, initialised with the GLES API
// bound, and the GLES 3.0 context.
#pragma once

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <array>
#include <string>

#include <berann/core/result.hpp>
#include "egl/egl_device.hpp"

namespace berann {

inline std::array<EGLint, 15> gles3_config_attribs(EGLint surface_type, EGLint alpha_bits,
                                                   EGLint depth_bits) {
  return {EGL_SURFACE_TYPE,
          surface_type,
          EGL_RENDERABLE_TYPE,
          EGL_OPENGL_ES3_BIT,
          EGL_RED_SIZE,
          8,
          EGL_GREEN_SIZE,
          8,
          EGL_BLUE_SIZE,
          8,
          EGL_ALPHA_SIZE,
          alpha_bits,
          EGL_DEPTH_SIZE,
          depth_bits,
          EGL_NONE};
}

// "eglInitialize: EGL_NOT_INITIALIZED": the call and the error it left.
inline std::string egl_fail(const char* call) {
  return std::string(call) + ": " + egl_error_name(eglGetError());
}

// The display of `platform` (EGL_PLATFORM_WAYLAND_KHR, EGL_PLATFORM_GBM_KHR) on `native`,
// initialised, with the GLES API bound. `what` names it in errors ("wayland", "gbm").
inline Result<EGLDisplay> egl_platform_display(EGLenum platform, void* native, const char* what) {
  auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!get_platform_display) return Error{"eglGetProcAddress(eglGetPlatformDisplayEXT): null"};
  EGLDisplay display = get_platform_display(platform, native, nullptr);
  if (display == EGL_NO_DISPLAY)
    return Error{egl_fail(("eglGetPlatformDisplayEXT(" + std::string(what) + ")").c_str())};
  if (!eglInitialize(display, nullptr, nullptr)) return Error{egl_fail("eglInitialize")};
  if (!eglBindAPI(EGL_OPENGL_ES_API)) return Error{egl_fail("eglBindAPI")};
  return display;
}

// A GLES 3.0 context: what the renderer needs, nothing newer (the phone profile's contract).
inline Result<EGLContext> egl_gles30_context(EGLDisplay display, EGLConfig config) {
  const EGLint attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 0, EGL_NONE};
  EGLContext context = eglCreateContext(display, config, EGL_NO_CONTEXT, attribs);
  if (context == EGL_NO_CONTEXT) return Error{egl_fail("eglCreateContext")};
  return context;
}

}  // namespace berann
