#include "render/bend_resources.hpp"

#include <algorithm>

#include "render/gl_layout.hpp"
#include "render/gl_program.hpp"

namespace berann {

BendResources::~BendResources() {
  glDeleteBuffers(1, &ubo_);
  glDeleteTextures(1, &lut_tex_);
}

void BendResources::create(int lut_texels) {
  glGenBuffers(1, &ubo_);
  glBindBuffer(GL_UNIFORM_BUFFER, ubo_);
  glBufferData(GL_UNIFORM_BUFFER, sizeof(gl_layout::BendUniforms), nullptr, GL_DYNAMIC_DRAW);
  lut_tex_ = gen_nearest_texture();
  set_lut_resolution(lut_texels);
}

void BendResources::set_lut_resolution(int texels) {
  lut_texels_ = std::clamp(texels, 2, 4096);
  glBindTexture(GL_TEXTURE_2D, lut_tex_);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, lut_texels_, 1, 0, GL_RGBA, GL_FLOAT, nullptr);
}

void BendResources::update(const panorama::Deformation& deformation, BendMode mode) {
  const panorama::BendFrame& frame = deformation.frame();
  const bool bend = deformation.enabled() && mode != BendMode::off;
  gl_layout::BendUniforms u{};
  const glm::dvec2 fwd = frame.forward, right = frame.right();
  const double length = deformation.curve().length();
  u.zone = glm::vec4(glm::dvec4(deformation.start_m(), deformation.end_m(), length,
                                bend ? static_cast<int>(mode) : 0));
  u.axes = glm::vec4(glm::dvec4(fwd.x, fwd.y, right.x, right.y));
  u.ground =
      glm::vec4(float(frame.ground_z_m - frame.camera_enu.z), float(lut_texels_), 0.0f, 0.0f);
  if (bend) {
    const glm::dvec2 end_p = deformation.curve().point(length),
                     end_n = deformation.curve().normal(length);
    u.end = glm::vec4(glm::dvec4(end_p.x, end_p.y, end_n.x, end_n.y));
    if (mode == BendMode::arcs) {
      const auto arcs = panorama::build_arc_pieces(deformation.curve());
      std::copy(arcs.begin(), arcs.end(), u.arcs);
    } else {
      panorama::build_curve_lut(deformation.curve(), lut_texels_, lut_scratch_);
      glBindTexture(GL_TEXTURE_2D, lut_tex_);
      glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, lut_texels_, 1, GL_RGBA, GL_FLOAT,
                      lut_scratch_.data());
    }
  }
  glBindBuffer(GL_UNIFORM_BUFFER, ubo_);
  glBufferSubData(GL_UNIFORM_BUFFER, 0, sizeof u, &u);
}

void BendResources::bind() const {
  glBindBufferBase(GL_UNIFORM_BUFFER, 0, ubo_);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, lut_tex_);
}

}  // namespace berann
