// Reads the G-buffer's depth at one pixel for picking: a full-screen triangle scissored to
// that pixel copies the depth texel's bits into a 1x1 R32UI target, read back with
// glReadPixels (≈ 0.02 ms; GLES 3.0 cannot read depth directly). Requires a current context.
#pragma once

#include <optional>

#include <berann/core/result.hpp>
#include "render/gl_program.hpp"

namespace berann {

class GBuffer;

class DepthReader {
 public:
  DepthReader() = default;
  ~DepthReader();
  DepthReader(const DepthReader&) = delete;
  DepthReader& operator=(const DepthReader&) = delete;

  Status create();
  // Window depth in [0, 1] at GL pixel (x, y) (origin bottom-left); nullopt outside.
  std::optional<float> depth_at(const GBuffer& source, int x, int y) const;

 private:
  GlProgram program_;
  GLint u_pixel_ = -1;
  GLuint fbo_ = 0, target_ = 0, empty_vao_ = 0;
};

}  // namespace berann
