// The geometry pass: every mesh of the draw list, bent in the vertex shader, lit, into the
// G-buffer (colour, feature id, depth), near to far; then the overlay meshes (the route
// ribbon, markers) on top of the street surface with a depth offset instead of a lift, so
// they neither z-fight nor float; each overlay lies on top of the ones before it. LoA meshes
// the draw list marks `zoned` are drawn with the zones' screen door (geometry_zoned.frag),
// after the whole ones, so the plain program keeps early depth rejection. With a batch size
// (set_batch_triangles: software rasterizers), the draws are handed over in batches of about
// that many triangles with a fence after each, and the pass waits for the batch before last:
// at most two batches are binned or rasterized at once. The programs come in variants compiled
// with only what a frame uses (llvmpipe runs both sides of a branch, so what a uniform turns off
// still costs every fragment): the palette's map-style features, relevance styles and landmark
// scales once there are any, and per mesh no tree signatures or hachures where it has neither
// green nor terrain. Each is built the first time it is asked for, and llvmpipe compiles it once
// more at its first draw (a slower frame, once per variant). A variant that fails to build is
// reported once; the pass draws on with the programs it has. Owns the programs; requires a
// current context.
#pragma once

#include <array>
#include <bitset>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>

#include <berann/core/result.hpp>
#include <berann/panorama/preset.hpp>
#include <berann/render/draw_list.hpp>
#include <berann/render/palette.hpp>
#include "render/gl_program.hpp"
#include "render/gpu_mesh.hpp"

namespace berann {

class GBuffer;
class FeatureStyleTextures;

struct GeometryPassStats {
  std::size_t meshes_drawn = 0;
  std::size_t meshes_zoned = 0;  // of which with the zones' screen door
  std::size_t triangles_drawn = 0;
};

class GeometryPass {
 public:
  // The defines of the variants' features, bit k of a variant's key: names[k] (the shaders
  // test each with #ifdef).
  static constexpr const char* kDefineNames[] = {"BERANN_TREES",   "BERANN_HACHURES",
                                                 "BERANN_FLATTEN", "BERANN_FACETS",
                                                 "BERANN_STYLES",  "BERANN_LANDMARKS"};
  Status create(const Palette& palette);
  // A palette whose map-style features differ from the last one's builds (once) the programs
  // compiled with exactly those, as does a frame whose styles or landmark scales first appear
  // (draw); where that fails, the pass warns and keeps the programs it has.
  void set_palette(const Palette& palette);
  // 0: no batches (the GPU's driver paces itself). Mesa's llvmpipe bins a frame's triangles
  // (~0.5 KB each) until the frame is rasterized and keeps them until it reuses the scene:
  // unbatched, its heap's high-water mark is the heaviest frame drawn so far.
  void set_batch_triangles(std::size_t triangles) { batch_triangles_ = triangles; }
  // Clears the G-buffer to the sky (id 0, depth 1) and draws. The bend resources must be bound.
  // `layers[i]`: mesh i's LoA index (for zoned items); `zones` those of the frame.
  GeometryPassStats draw(const GBuffer& target, const std::vector<GpuMesh>& meshes,
                         const DrawList& list, const std::vector<GpuMesh>& overlays,
                         const FeatureStyleTextures& styles, const glm::dmat4& view_projection,
                         const glm::dvec3& camera_enu, std::span<const int> layers = {},
                         const panorama::StylizationZones& zones = {});
  // After the composite: the overlays once more into the output colour, only where the scene
  // hides them (depth test GREATER against the G-buffer's depth, no depth writes), blended at
  // `alpha` — the route and the vehicle show through the buildings that stand in front.
  // Feature ids are untouched, so the metrics still count what is truly visible.
  void draw_xray(const GBuffer& target, const std::vector<GpuMesh>& overlays,
                 const glm::dvec3& camera_enu, float alpha) const;

 private:
  // One linked program and its uniforms: the plain one and the zoned one share the vertex
  // shader and every uniform but the zones'.
  struct Program {
    GlProgram gl;
    GLint u_view_projection = -1, u_mesh_offset = -1, u_light_dir = -1, u_class_colors = -1;
    GLint u_feature_count = -1, u_camera_z = -1, u_camera_xy = -1, u_fade_color = -1;
    GLint u_mesh_loa = -1, u_zone_count = -1, u_zone_loa = -1, u_zone_edge = -1, u_zone_blend = -1,
          u_zone_cull = -1;
    GLint u_style_colors = -1, u_flatten = -1, u_tree_color = -1, u_tree_spacing = -1,
          u_hachure_color = -1, u_hachure_spacing = -1;
    Status create(const char* fragment_name, const std::string& defines);
    // The frame's uniforms: view projection, styles count, camera height.
    void use(const glm::mat4& view_projection, std::uint32_t feature_count,
             const glm::dvec3& camera_enu) const;
  };
  // The programs of one set of shading features (kTrees...: which parts of the map style the
  // fragment shader is compiled with, and whether the vertex shader reads relevance styles and
  // landmark scales), built the first time a palette or a frame asks for them.
  struct Variant {
    Program plain, zoned;
  };
  static constexpr unsigned kTrees = 1, kHachures = 2, kFlatten = 4, kFacets = 8;
  static constexpr unsigned kStyles = 16, kLandmarks = 32;
  static constexpr unsigned kVariants = 64;
  static unsigned features_of(const Palette& palette);
  Status build_variant(unsigned features);
  // Whether variant `key` is there, building it if it never failed; a failure is reported
  // once and not tried again.
  bool ensure(unsigned key);
  void apply_palette(const Variant& v) const;
  // The variant for this palette and `styles` (built if need be), current from then on.
  void select(const FeatureStyleTextures& styles);
  const Program& program(unsigned key, bool zoned) const {
    return zoned ? variants_[key]->zoned : variants_[key]->plain;
  }
  const Program& plain() const { return program(current_, false); }  // the frame's
  void set_zones(const Program& p, const panorama::StylizationZones& zones) const;
  std::size_t batch_triangles_ = 0;
  // One chunk of `g` (DrawItem::kWhole: all of it); returns the triangles drawn.
  std::size_t draw_mesh(const Program& p, const GpuMesh& g, const glm::dvec3& camera_enu,
                        std::uint32_t chunk) const;
  // The overlays in order with a growing depth offset (each on top of the one before).
  void draw_overlays(const std::vector<GpuMesh>& overlays, const glm::dvec3& camera_enu,
                     GeometryPassStats* stats) const;
  std::array<std::unique_ptr<Variant>, kVariants> variants_;
  std::bitset<kVariants> failed_;
  // Per program (2 * key + zoned) the frame whose view projection and zones it holds.
  std::array<std::uint64_t, 2 * kVariants> frame_uniforms_{};
  std::uint64_t frame_ = 0;
  unsigned current_ = 0;
  Palette palette_;
  glm::vec3 clear_color_{0.0f};
};

}  // namespace berann
