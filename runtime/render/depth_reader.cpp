#include "render/depth_reader.hpp"

#include <cstring>

#include "render/gbuffer.hpp"

namespace berann {

DepthReader::~DepthReader() {
  glDeleteFramebuffers(1, &fbo_);
  glDeleteTextures(1, &target_);
  glDeleteVertexArrays(1, &empty_vao_);
}

Status DepthReader::create() {
  auto program = build_program("composite.vert", "depth_read.frag");
  if (!program) return program.error();
  program_ = std::move(program).value();
  glUseProgram(program_.id());
  glUniform1i(program_.uniform("u_depth"), 0);
  u_pixel_ = program_.uniform("u_pixel");
  target_ = gen_nearest_texture();
  glTexImage2D(GL_TEXTURE_2D, 0, GL_R32UI, 1, 1, 0, GL_RED_INTEGER, GL_UNSIGNED_INT, nullptr);
  glGenFramebuffers(1, &fbo_);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, target_, 0);
  if (GLenum st = glCheckFramebufferStatus(GL_FRAMEBUFFER); st != GL_FRAMEBUFFER_COMPLETE)
    return Error{"glCheckFramebufferStatus(depth read): 0x" + std::to_string(st)};
  glGenVertexArrays(1, &empty_vao_);
  return ok_status();
}

std::optional<float> DepthReader::depth_at(const GBuffer& source, int x, int y) const {
  if (x < 0 || y < 0 || x >= source.size().x || y >= source.size().y) return std::nullopt;
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glViewport(0, 0, 1, 1);
  glUseProgram(program_.id());
  glUniform2i(u_pixel_, x, y);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, source.depth_texture());
  glBindVertexArray(empty_vao_);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindVertexArray(0);
  GLuint px[4] = {0, 0, 0, 0};
  glReadPixels(0, 0, 1, 1, GL_RGBA_INTEGER, GL_UNSIGNED_INT, px);
  float depth = 0.0f;
  std::memcpy(&depth, &px[0], sizeof depth);
  return depth;
}

}  // namespace berann
