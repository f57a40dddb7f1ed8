// The per-feature-id textures the geometry shader reads (shaders/geometry.vert): RGBA8 styles
// (height scale, fade, zone override, map style index), rewritten when the view restyles;
// RGBA32F (base height, footprint centre x, y, radius — ENU metres) of each feature, written
// once per scene and where streamed tiles change it (the zones drop a feature whose footprint
// lies wholly outside its LoA's zones before it is rasterised), from the caller's tables with
// no copy of its own; and the RGBA32F landmark scale (scale, camera-relative pivot;
// shaders/landmark_scale.glsl), written per landmark per frame (scale 0: not scaled). All are
// BERANN_FEATURE_STYLE_WIDTH texels wide, one row per that many ids. Requires a current
// context.
#pragma once

#include <GLES3/gl3.h>

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <berann/render/feature_style.hpp>

namespace berann {

class FeatureStyleTextures {
 public:
  FeatureStyleTextures() = default;
  ~FeatureStyleTextures();
  FeatureStyleTextures(const FeatureStyleTextures&) = delete;
  FeatureStyleTextures& operator=(const FeatureStyleTextures&) = delete;

  void create();
  // Sets the count of styled ids to `count` (0: none) and writes the base texels of ids
  // [first, last] (up to count - 1) and those sharing their texture rows, as `write` gives
  // them (Renderer::FeatureBaseWriter). Another count sizes the textures afresh: every style
  // back to its default, every base written.
  using BaseWriter = std::function<void(std::uint32_t first, std::span<glm::vec4> texels)>;
  void set_bases(std::uint32_t count, std::uint32_t first, std::uint32_t last,
                 const BaseWriter& write);
  // Styles of features 0..min(n, count)-1; the rest keep theirs.
  void set_styles(std::span<const FeatureStyle> styles);
  // The radius of a feature without a footprint: never dropped by the zones.
  static constexpr float kNoFootprint = 1e9f;
  // Landmark scales of this frame: every id in `scales` gets (scale, pivot - camera); the
  // ids of the last call go back to unscaled first.
  void set_landmark_scales(std::span<const LandmarkScaleTexel> scales,
                           const glm::dvec3& camera_enu);
  std::uint32_t count() const { return count_; }
  // Whether any landmark was ever scaled (the texture holds rows): then the vertex shader
  // reads it (and keeps reading it, so a landmark coming into view does not switch programs).
  bool has_landmarks() const { return landmark_rows_ > 0; }
  // Binds the style and base textures, and the landmark scales at
  // gl_layout::kLandmarkScaleUnit.
  void bind(GLenum style_unit, GLenum base_unit) const;

 private:
  void allocate(std::uint32_t count);
  struct ChangedRows;  // the texture rows a change touches
  void write_base_rows(int row0, int row1, const BaseWriter& write);
  void allocate_landmarks(int rows);
  void write_landmark(std::uint32_t id, const float texel[4]);
  GLuint style_tex_ = 0, base_tex_ = 0, landmark_tex_ = 0;
  std::vector<std::uint32_t> landmark_ids_;  // written by the last set_landmark_scales
  int landmark_rows_ = 0;
  std::uint32_t count_ = 0;
  int rows_ = 0;
  std::vector<std::uint8_t> style_scratch_;  // what the style texture holds, to upload changes
  // A few rows of base texels on their way to the texture (the caller holds the bases).
  std::vector<glm::vec4> base_rows_;
};

}  // namespace berann
