// The frame's render targets: the G-buffer (colour RGBA8, feature id R32UI, depth 32F as a
// texture so passes and picking can read it) and the output colour, which shares the depth
// so the overlay pass can test against the scene. Owns the GL names; requires a context.
#pragma once

#include <GLES3/gl3.h>

#include <glm/vec2.hpp>

#include <berann/core/result.hpp>

namespace berann {

class GBuffer {
 public:
  GBuffer() = default;
  ~GBuffer();
  GBuffer(const GBuffer&) = delete;
  GBuffer& operator=(const GBuffer&) = delete;

  Status create(glm::ivec2 size);
  glm::ivec2 size() const { return size_; }

  GLuint gbuffer_fbo() const { return gbuffer_fbo_; }  // colour + id + depth
  GLuint output_fbo() const { return output_fbo_; }    // output colour + the same depth
  GLuint color_texture() const { return color_tex_; }
  GLuint id_texture() const { return id_tex_; }
  GLuint depth_texture() const { return depth_tex_; }

 private:
  glm::ivec2 size_{0, 0};
  GLuint gbuffer_fbo_ = 0, output_fbo_ = 0;
  GLuint color_tex_ = 0, id_tex_ = 0, depth_tex_ = 0, output_tex_ = 0;
};

}  // namespace berann
