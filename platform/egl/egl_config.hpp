// The one EGL config request of the platform's devices: GLES 3, RGB 8 bits, with the alpha and
// depth bits and the surface type a device needs (pbuffer, window, none for surfaceless).
#pragma once

#include <EGL/egl.h>

#include <array>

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

}  // namespace berann
