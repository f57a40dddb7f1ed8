#include "render/gbuffer.hpp"

#include "render/gl_program.hpp"

#include <string>

namespace berann {
namespace {

GLuint make_texture(GLenum internal, GLenum format, GLenum type, glm::ivec2 size) {
  const GLuint t = gen_nearest_texture();
  glTexImage2D(GL_TEXTURE_2D, 0, internal, size.x, size.y, 0, format, type, nullptr);
  return t;
}

Status complete(const char* what) {
  const GLenum st = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  if (st == GL_FRAMEBUFFER_COMPLETE) return ok_status();
  return Error{std::string("glCheckFramebufferStatus(") + what + "): 0x" + std::to_string(st)};
}

}  // namespace

GBuffer::~GBuffer() {
  glDeleteFramebuffers(1, &gbuffer_fbo_);
  glDeleteFramebuffers(1, &output_fbo_);
  const GLuint textures[] = {color_tex_, id_tex_, depth_tex_, output_tex_};
  glDeleteTextures(4, textures);
}

Status GBuffer::create(glm::ivec2 size) {
  size_ = size;
  color_tex_ = make_texture(GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE, size);
  id_tex_ = make_texture(GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, size);
  depth_tex_ = make_texture(GL_DEPTH_COMPONENT32F, GL_DEPTH_COMPONENT, GL_FLOAT, size);
  output_tex_ = make_texture(GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE, size);

  glGenFramebuffers(1, &gbuffer_fbo_);
  glBindFramebuffer(GL_FRAMEBUFFER, gbuffer_fbo_);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, color_tex_, 0);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_TEXTURE_2D, id_tex_, 0);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, depth_tex_, 0);
  const GLenum buffers[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
  glDrawBuffers(2, buffers);
  if (Status s = complete("G-buffer"); !s.ok()) return s;

  glGenFramebuffers(1, &output_fbo_);
  glBindFramebuffer(GL_FRAMEBUFFER, output_fbo_);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, output_tex_, 0);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, depth_tex_, 0);
  return complete("output");
}

}  // namespace berann
