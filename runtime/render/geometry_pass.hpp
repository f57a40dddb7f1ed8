// The geometry pass: every mesh of the draw list, bent in the vertex shader, lit, into the
// G-buffer (colour, feature id, depth), near to far; then the overlay meshes (the route
// ribbon, markers) on top of the street surface with a depth offset instead of a lift, so
// they neither z-fight nor float; each overlay lies on top of the ones before it. Owns the program;
// requires a current context.
#pragma once

#include <vector>

#include <glm/mat4x4.hpp>

#include <berann/core/result.hpp>
#include <berann/render/draw_list.hpp>
#include <berann/render/palette.hpp>
#include "render/gl_program.hpp"
#include "render/gpu_mesh.hpp"

namespace berann {

class GBuffer;
class FeatureStyleTextures;

struct GeometryPassStats {
  std::size_t meshes_drawn = 0;
  std::size_t triangles_drawn = 0;
};

class GeometryPass {
 public:
  Status create(const Palette& palette);
  void set_palette(const Palette& palette);
  // Clears the G-buffer to the sky (id 0, depth 1) and draws. The bend resources must be bound.
  GeometryPassStats draw(const GBuffer& target, const std::vector<GpuMesh>& meshes,
                         const DrawList& list, const std::vector<GpuMesh>& overlays,
                         const FeatureStyleTextures& styles, const glm::dmat4& view_projection,
                         const glm::dvec3& camera_enu) const;
  // After the composite: the overlays once more into the output colour, only where the scene
  // hides them (depth test GREATER against the G-buffer's depth, no depth writes), blended at
  // `alpha` — the route and the vehicle show through the buildings that stand in front.
  // Feature ids are untouched, so the metrics still count what is truly visible.
  void draw_xray(const GBuffer& target, const std::vector<GpuMesh>& overlays,
                 const glm::dvec3& camera_enu, float alpha) const;

 private:
  void draw_mesh(const GpuMesh& g, const glm::dvec3& camera_enu) const;
  // The overlays in order with a growing depth offset (each on top of the one before).
  void draw_overlays(const std::vector<GpuMesh>& overlays, const glm::dvec3& camera_enu,
                     GeometryPassStats* stats) const;
  GlProgram program_;
  GLint u_view_projection_ = -1, u_mesh_offset_ = -1, u_light_dir_ = -1, u_class_colors_ = -1;
  GLint u_feature_count_ = -1, u_camera_z_ = -1, u_fade_color_ = -1;
  glm::vec3 clear_color_{0.0f};
};

}  // namespace berann
