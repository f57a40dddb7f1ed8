#include "render/composite_pass.hpp"

#include <glm/gtc/type_ptr.hpp>

#include "render/gbuffer.hpp"

namespace berann {

CompositePass::~CompositePass() {
  glDeleteVertexArrays(1, &empty_vao_);
}

Status CompositePass::create(const Palette& palette) {
  auto program = build_program("composite.vert", "composite.frag");
  if (!program) return program.error();
  program_ = std::move(program).value();
  glUseProgram(program_.id());
  glUniform1i(program_.uniform("u_color"), 0);
  glUniform1i(program_.uniform("u_feature_id"), 1);
  set_palette(palette);
  glGenVertexArrays(1, &empty_vao_);
  return ok_status();
}

void CompositePass::set_palette(const Palette& palette) {
  glUseProgram(program_.id());
  glUniform3fv(program_.uniform("u_sky_top"), 1, glm::value_ptr(palette.sky_top));
  glUniform3fv(program_.uniform("u_sky_horizon"), 1, glm::value_ptr(palette.sky_horizon));
  glUniform1f(program_.uniform("u_edge_strength"), palette.edge_strength);
  glUniform1f(program_.uniform("u_crease_strength"), palette.crease_strength);
  glUniform3fv(program_.uniform("u_shore_color"), 1, glm::value_ptr(palette.shore));
  glUniform1i(program_.uniform("u_shore_px"), palette.shore_px);
}

void CompositePass::draw(const GBuffer& source) const {
  glBindFramebuffer(GL_FRAMEBUFFER, source.output_fbo());
  glViewport(0, 0, source.size().x, source.size().y);
  glUseProgram(program_.id());
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, source.color_texture());
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_2D, source.id_texture());
  glBindVertexArray(empty_vao_);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindVertexArray(0);
  glActiveTexture(GL_TEXTURE0);
}

}  // namespace berann
