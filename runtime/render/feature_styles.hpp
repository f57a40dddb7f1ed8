// The per-feature-id textures the geometry shader reads (shaders/geometry.vert): RGBA8 styles
// (height scale, fade, zone override), rewritten when the view restyles, and RGBA32F (base
// height, footprint centre x, y, radius — ENU metres) of each feature, written once per scene;
// the zones drop a feature whose footprint lies wholly outside its LoA's zones before it is
// rasterised. Both are BERANN_FEATURE_STYLE_WIDTH texels wide, one row per
// that many ids. Requires a current context.
#pragma once

#include <GLES3/gl3.h>

#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include <berann/render/feature_style.hpp>

namespace berann {

class FeatureStyleTextures {
 public:
  FeatureStyleTextures() = default;
  ~FeatureStyleTextures();
  FeatureStyleTextures(const FeatureStyleTextures&) = delete;
  FeatureStyleTextures& operator=(const FeatureStyleTextures&) = delete;

  void create();
  // The base z (ENU metres) of features 0..n-1; sets the count of styled ids to n (0: none).
  void set_bases(std::span<const float> base_z_m);
  // Styles of features 0..min(n, count)-1; the rest keep theirs.
  void set_styles(std::span<const FeatureStyle> styles);
  // Footprint centre (x, y) and radius of features 0..min(n, count)-1 (after set_bases); a
  // feature without one (radius kNoFootprint, or not finite) is never dropped by the zones.
  static constexpr float kNoFootprint = 1e9f;
  void set_footprints(std::span<const glm::vec3> centre_radius);
  std::uint32_t count() const { return count_; }
  void bind(GLenum style_unit, GLenum base_unit) const;

 private:
  void allocate(std::uint32_t count);
  void upload_bases();
  GLuint style_tex_ = 0, base_tex_ = 0;
  std::uint32_t count_ = 0;
  int rows_ = 0;
  std::vector<std::uint8_t> style_scratch_;
  std::vector<float> base_scratch_;
};

}  // namespace berann
