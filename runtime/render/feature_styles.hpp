// The per-feature-id textures the geometry shader reads (shaders/geometry.vert): RGBA8 styles
// (height scale, fade), rewritten when the view restyles, and the R32F base height of each
// feature, written once per scene. Both are BERANN_FEATURE_STYLE_WIDTH texels wide, one row per
// that many ids. Requires a current context.
#pragma once

#include <GLES3/gl3.h>

#include <cstdint>
#include <span>
#include <vector>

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
  std::uint32_t count() const { return count_; }
  void bind(GLenum style_unit, GLenum base_unit) const;

 private:
  void allocate(std::uint32_t count);
  GLuint style_tex_ = 0, base_tex_ = 0;
  std::uint32_t count_ = 0;
  int rows_ = 0;
  std::vector<std::uint8_t> style_scratch_;
  std::vector<float> base_scratch_;
};

}  // namespace berann
