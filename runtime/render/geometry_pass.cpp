#include "render/geometry_pass.hpp"

#include <string>

#include <glm/geometric.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "render/feature_styles.hpp"
#include "render/gbuffer.hpp"
#include "render/gl_layout.hpp"

namespace berann {

Status GeometryPass::create(const Palette& palette) {
  auto program = build_program("geometry.vert", "geometry.frag");
  if (!program) return program.error();
  program_ = std::move(program).value();
  const GLuint g = program_.id();
  u_view_projection_ = program_.uniform("u_view_projection");
  u_mesh_offset_ = program_.uniform("u_mesh_offset");
  u_light_dir_ = program_.uniform("u_light_dir");
  u_class_colors_ = program_.uniform("u_class_colors");
  u_feature_count_ = program_.uniform("u_feature_count");
  u_camera_z_ = program_.uniform("u_camera_z");
  u_fade_color_ = program_.uniform("u_fade_color");
  const GLuint block = glGetUniformBlockIndex(g, "BendBlock");
  if (block == GL_INVALID_INDEX) return Error{"geometry program has no BendBlock"};
  GLint block_size = 0;
  glGetActiveUniformBlockiv(g, block, GL_UNIFORM_BLOCK_DATA_SIZE, &block_size);
  if (block_size != static_cast<GLint>(sizeof(gl_layout::BendUniforms)))
    return Error{"BendBlock is " + std::to_string(block_size) + " bytes on the GPU, " +
                 std::to_string(sizeof(gl_layout::BendUniforms)) + " on the CPU"};
  glUniformBlockBinding(g, block, 0);
  glUseProgram(g);
  glUniform1i(program_.uniform("u_bend_lut"), 0);
  glUniform1i(program_.uniform("u_feature_style"), 2);
  glUniform1i(program_.uniform("u_feature_base"), 3);
  glUniform1i(program_.uniform("u_landmark_scale"), gl_layout::kLandmarkScaleUnit);
  const glm::vec3 light = glm::normalize(glm::vec3(0.45f, -0.35f, 0.82f));
  glUniform3fv(u_light_dir_, 1, glm::value_ptr(light));
  set_palette(palette);
  return ok_status();
}

void GeometryPass::set_palette(const Palette& palette) {
  static_assert(kFeatureClassCount <= gl_layout::kClassColors, "u_class_colors too small");
  glUseProgram(program_.id());
  glUniform4fv(u_class_colors_, static_cast<GLsizei>(palette.class_rgba.size()),
               glm::value_ptr(palette.class_rgba[0]));
  glUniform3fv(u_fade_color_, 1, glm::value_ptr(palette.fade));
  clear_color_ = palette.sky_horizon;
}

void GeometryPass::draw_mesh(const GpuMesh& g, const glm::dvec3& camera_enu) const {
  const glm::vec3 offset(g.origin - camera_enu);
  glUniform3fv(u_mesh_offset_, 1, glm::value_ptr(offset));
  glBindVertexArray(g.vao);
  glDrawElements(GL_TRIANGLES, g.index_count, GL_UNSIGNED_INT, nullptr);
}

void GeometryPass::draw_overlays(const std::vector<GpuMesh>& overlays, const glm::dvec3& camera_enu,
                                 GeometryPassStats* stats) const {
  glEnable(GL_POLYGON_OFFSET_FILL);
  float units = 0.0f;
  for (const GpuMesh& g : overlays) {
    units -= 8.0f;  // each overlay on top of the ones before it
    if (g.index_count == 0) continue;
    glPolygonOffset(-2.0f, units);
    draw_mesh(g, camera_enu);
    if (stats == nullptr) continue;
    ++stats->meshes_drawn;
    stats->triangles_drawn += std::size_t(g.index_count / 3);
  }
  glDisable(GL_POLYGON_OFFSET_FILL);
}

GeometryPassStats GeometryPass::draw(const GBuffer& target, const std::vector<GpuMesh>& meshes,
                                     const DrawList& list, const std::vector<GpuMesh>& overlays,
                                     const FeatureStyleTextures& styles,
                                     const glm::dmat4& view_projection,
                                     const glm::dvec3& camera_enu) const {
  GeometryPassStats stats;
  const glm::ivec2 size = target.size();
  glBindFramebuffer(GL_FRAMEBUFFER, target.gbuffer_fbo());
  glViewport(0, 0, size.x, size.y);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glEnable(GL_CULL_FACE);
  glCullFace(GL_BACK);
  const GLfloat clear_color[] = {clear_color_.r, clear_color_.g, clear_color_.b, 1.0f};
  const GLuint clear_id[] = {0, 0, 0, 0};
  glClearBufferfv(GL_COLOR, 0, clear_color);
  glClearBufferuiv(GL_COLOR, 1, clear_id);
  glClearBufferfi(GL_DEPTH_STENCIL, 0, 1.0f, 0);
  glUseProgram(program_.id());
  const glm::mat4 vpf(view_projection);
  glUniformMatrix4fv(u_view_projection_, 1, GL_FALSE, glm::value_ptr(vpf));
  glUniform1ui(u_feature_count_, styles.count());
  glUniform1f(u_camera_z_, static_cast<float>(camera_enu.z));
  styles.bind(GL_TEXTURE2, GL_TEXTURE3);
  for (const DrawItem& item : list.items()) {
    const GpuMesh& g = meshes[item.mesh];
    draw_mesh(g, camera_enu);
    ++stats.meshes_drawn;
    stats.triangles_drawn += std::size_t(g.index_count / 3);
  }
  if (!overlays.empty()) {
    // On the street surface: pulled towards the camera in depth, not lifted in space.
    glDisable(GL_CULL_FACE);
    glDepthFunc(GL_LEQUAL);
    draw_overlays(overlays, camera_enu, &stats);
    glDepthFunc(GL_LESS);
  }
  glBindVertexArray(0);
  glDisable(GL_CULL_FACE);
  glDisable(GL_DEPTH_TEST);
  return stats;
}

void GeometryPass::draw_xray(const GBuffer& target, const std::vector<GpuMesh>& overlays,
                             const glm::dvec3& camera_enu, float alpha) const {
  glBindFramebuffer(GL_FRAMEBUFFER, target.output_fbo());
  glViewport(0, 0, target.size().x, target.size().y);
  glUseProgram(program_.id());  // the view projection and styles of this frame's draw()
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_GREATER);
  glDepthMask(GL_FALSE);
  glEnable(GL_BLEND);
  glBlendColor(0.0f, 0.0f, 0.0f, alpha);
  glBlendFunc(GL_CONSTANT_ALPHA, GL_ONE_MINUS_CONSTANT_ALPHA);
  draw_overlays(overlays, camera_enu, nullptr);
  glBindVertexArray(0);
  glDisable(GL_BLEND);
  glDepthMask(GL_TRUE);
  glDepthFunc(GL_LESS);
  glDisable(GL_DEPTH_TEST);
}

}  // namespace berann
