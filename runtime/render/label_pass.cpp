#include "render/label_pass.hpp"

#include <glm/gtc/type_ptr.hpp>

#include "render/gbuffer.hpp"
#include "render/gl_layout.hpp"

namespace berann {
namespace {

constexpr int kFloatsPerVertex = 6;  // x, y (px), u, v, depth, alpha
constexpr int kVerticesPerQuad = 6;  // two triangles

}  // namespace

QuadBuffer::~QuadBuffer() {
  glDeleteVertexArrays(1, &vao_);
  glDeleteBuffers(1, &vbo_);
}

void QuadBuffer::create() {
  glGenVertexArrays(1, &vao_);
  glGenBuffers(1, &vbo_);
  glBindVertexArray(vao_);
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
  const GLsizei stride = kFloatsPerVertex * sizeof(float);
  const auto attribute = [stride](int location, int floats, int offset) {
    glEnableVertexAttribArray(GLuint(location));
    glVertexAttribPointer(GLuint(location), floats, GL_FLOAT, GL_FALSE, stride,
                          reinterpret_cast<const void*>(std::size_t(offset) * sizeof(float)));
  };
  attribute(gl_layout::kTextAttrPosition, 2, 0);
  attribute(gl_layout::kTextAttrUv, 2, 2);
  attribute(gl_layout::kTextAttrDepthAlpha, 2, 4);
  glBindVertexArray(0);
}

std::size_t QuadBuffer::upload(std::span<const TextQuad> quads) {
  if (quads.empty()) return 0;
  scratch_.resize(quads.size() * kVerticesPerQuad * kFloatsPerVertex);
  float* v = scratch_.data();
  for (const TextQuad& q : quads) {
    const glm::vec2 uv[4] = {{q.uv_min.x, q.uv_max.y},
                             {q.uv_max.x, q.uv_max.y},
                             {q.uv_max.x, q.uv_min.y},
                             {q.uv_min.x, q.uv_min.y}};
    for (const int corner : {0, 1, 2, 0, 2, 3}) {
      *v++ = q.corner_px[corner].x;
      *v++ = q.corner_px[corner].y;
      *v++ = uv[corner].x;
      *v++ = uv[corner].y;
      *v++ = q.depth;
      *v++ = q.alpha;
    }
  }
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
  const auto bytes = static_cast<GLsizeiptr>(scratch_.size() * sizeof(float));
  if (quads.size() > capacity_) {
    capacity_ = quads.size();
    glBufferData(GL_ARRAY_BUFFER, bytes, scratch_.data(), GL_DYNAMIC_DRAW);
  } else {
    glBufferSubData(GL_ARRAY_BUFFER, 0, bytes, scratch_.data());
  }
  return quads.size();
}

void QuadBuffer::draw(std::size_t first, std::size_t count) const {
  if (count == 0) return;
  glBindVertexArray(vao_);
  glDrawArrays(GL_TRIANGLES, static_cast<GLint>(first * kVerticesPerQuad),
               static_cast<GLsizei>(count * kVerticesPerQuad));
  glBindVertexArray(0);
}

LabelPass::~LabelPass() {
  glDeleteTextures(1, &atlas_);
}

Status LabelPass::create() {
  auto program = build_program("label.vert", "label.frag");
  if (!program) return program.error();
  program_ = std::move(program).value();
  u_viewport_ = program_.uniform("u_viewport");
  u_text_rgb_ = program_.uniform("u_text_rgb");
  u_halo_rgb_ = program_.uniform("u_halo_rgb");
  u_halo_ = program_.uniform("u_halo");
  glUseProgram(program_.id());
  glUniform1i(program_.uniform("u_atlas"), 0);
  buffer_.create();
  glGenTextures(1, &atlas_);
  return ok_status();
}

void LabelPass::set_atlas(const SdfAtlasImage& atlas) {
  const bool usable = atlas.width > 0 && atlas.height > 0 &&
                      atlas.pixels.size() == std::size_t(atlas.width) * atlas.height;
  atlas_size_ = usable ? glm::ivec2(atlas.width, atlas.height) : glm::ivec2(0);
  if (!usable) return;
  glBindTexture(GL_TEXTURE_2D, atlas_);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_R8, atlas.width, atlas.height, 0, GL_RED, GL_UNSIGNED_BYTE,
               atlas.pixels.data());
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
}

void LabelPass::set_quads(std::span<const TextQuad> quads, const TextStyle& style) {
  style_ = style;
  quads_ = has_atlas() ? buffer_.upload(quads) : 0;
}

void LabelPass::draw(const GBuffer& target) const {
  if (quads_ == 0) return;
  glBindFramebuffer(GL_FRAMEBUFFER, target.output_fbo());
  glViewport(0, 0, target.size().x, target.size().y);
  glUseProgram(program_.id());
  glUniform2f(u_viewport_, float(target.size().x), float(target.size().y));
  glUniform3fv(u_text_rgb_, 1, glm::value_ptr(style_.text_rgb));
  glUniform3fv(u_halo_rgb_, 1, glm::value_ptr(style_.halo_rgb));
  glUniform1f(u_halo_, style_.halo);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, atlas_);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  glDepthMask(GL_FALSE);
  glEnable(GL_BLEND);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  buffer_.draw(0, quads_);
  glDisable(GL_BLEND);
  glDepthMask(GL_TRUE);
  glDepthFunc(GL_LESS);
  glDisable(GL_DEPTH_TEST);
}

}  // namespace berann
