#include "render/composite_pass.hpp"

#include <cstdio>

#include <glm/gtc/type_ptr.hpp>

#include "render/gbuffer.hpp"

namespace berann {

CompositePass::~CompositePass() {
  glDeleteVertexArrays(1, &empty_vao_);
}

unsigned CompositePass::features_of(const Palette& palette) {
  return (palette.crease_strength > 0.0f ? kCreases : 0u) | (palette.shore_px > 0 ? kShores : 0u);
}

Status CompositePass::build_variant(unsigned features) {
  static_assert(std::size_t{1} << std::size(kDefineNames) == kVariants, "a key per feature set");
  auto program =
      build_program("composite.vert", "composite.frag", shader_defines(features, kDefineNames));
  if (!program) return program.error();
  GlProgram& p = variants_[features] = std::move(program).value();
  glUseProgram(p.id());
  glUniform1i(p.uniform("u_color"), 0);
  glUniform1i(p.uniform("u_feature_id"), 1);
  return ok_status();
}

Status CompositePass::create(const Palette& palette) {
  current_ = features_of(palette);
  if (Status s = build_variant(current_); !s.ok()) return s;
  set_palette(palette);
  glGenVertexArrays(1, &empty_vao_);
  return ok_status();
}

void CompositePass::set_palette(const Palette& palette) {
  const unsigned features = features_of(palette);
  if (variants_[features].id() == 0 && !failed_[features]) {
    if (Status s = build_variant(features); !s.ok()) {
      failed_.set(features);  // reported once, not tried again
      std::fprintf(stderr, "berann: composite pass: %s; its edge styles stay as they were\n",
                   s.error().message.c_str());
    }
  }
  if (variants_[features].id() != 0) current_ = features;
  const GlProgram& p = program();
  glUseProgram(p.id());
  glUniform3fv(p.uniform("u_sky_top"), 1, glm::value_ptr(palette.sky_top));
  glUniform3fv(p.uniform("u_sky_horizon"), 1, glm::value_ptr(palette.sky_horizon));
  glUniform1f(p.uniform("u_edge_strength"), palette.edge_strength);
  glUniform1f(p.uniform("u_crease_strength"), palette.crease_strength);
  glUniform3fv(p.uniform("u_shore_color"), 1, glm::value_ptr(palette.shore));
  glUniform1i(p.uniform("u_shore_px"), palette.shore_px);
}

void CompositePass::draw(const GBuffer& source) const {
  glBindFramebuffer(GL_FRAMEBUFFER, source.output_fbo());
  glViewport(0, 0, source.size().x, source.size().y);
  glUseProgram(program().id());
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
