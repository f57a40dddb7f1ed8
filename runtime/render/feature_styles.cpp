#include "render/feature_styles.hpp"

#include <algorithm>
#include <cmath>

#include "render/gl_layout.hpp"
#include "render/gl_program.hpp"

namespace berann {
namespace {

constexpr int kWidth = gl_layout::kFeatureStyleWidth;

std::uint8_t unorm8(float v) {
  if (!std::isfinite(v)) return 0;
  return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
}

}  // namespace

FeatureStyleTextures::~FeatureStyleTextures() {
  const GLuint textures[] = {style_tex_, base_tex_, landmark_tex_};
  glDeleteTextures(3, textures);
}

void FeatureStyleTextures::create() {
  style_tex_ = gen_nearest_texture();
  base_tex_ = gen_nearest_texture();
  landmark_tex_ = gen_nearest_texture();
  allocate(0);
}

void FeatureStyleTextures::allocate(std::uint32_t count) {
  count_ = count;
  rows_ = std::max(1, static_cast<int>((count + kWidth - 1) / kWidth));
  const std::size_t texels = std::size_t(rows_) * kWidth;
  style_scratch_.assign(texels * 4, 0);
  for (std::size_t i = 0; i < texels; ++i) style_scratch_[4 * i] = 255;  // height scale 1
  glBindTexture(GL_TEXTURE_2D, style_tex_);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, kWidth, rows_, 0, GL_RGBA, GL_UNSIGNED_BYTE,
               style_scratch_.data());
  glBindTexture(GL_TEXTURE_2D, base_tex_);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, kWidth, rows_, 0, GL_RGBA, GL_FLOAT, nullptr);
  allocate_landmarks(1);
}

void FeatureStyleTextures::allocate_landmarks(int rows) {
  landmark_rows_ = rows;
  const std::vector<float> unscaled(std::size_t(rows) * kWidth * 4, 0.0f);
  glBindTexture(GL_TEXTURE_2D, landmark_tex_);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, kWidth, rows, 0, GL_RGBA, GL_FLOAT, unscaled.data());
  landmark_ids_.clear();
}

// The rows of the texture that feature ids [first, last] fall in (none when first > last).
struct FeatureStyleTextures::ChangedRows {
  std::size_t first = SIZE_MAX, last = 0;
  void add(std::size_t i) {
    first = std::min(first, i);
    last = std::max(last, i);
  }
  bool any() const { return first <= last; }
  int row0() const { return static_cast<int>(first / kWidth); }
  int rows() const { return static_cast<int>(last / kWidth) - row0() + 1; }
};

void FeatureStyleTextures::set_bases(std::uint32_t count, std::uint32_t first, std::uint32_t last,
                                     const BaseWriter& write) {
  if (count != count_ || count == 0) {
    allocate(count);
    write_base_rows(0, rows_ - 1, write);
    return;
  }
  last = std::min(last, count - 1);
  if (first > last) return;
  write_base_rows(static_cast<int>(first / kWidth), static_cast<int>(last / kWidth), write);
}

// A few rows at a time: the caller's tables are the only copy of the bases, so a row is
// written whole from them (ids past the count get the defaults: base 0, no footprint).
void FeatureStyleTextures::write_base_rows(int row0, int row1, const BaseWriter& write) {
  constexpr int kRowsAtOnce = 8;
  base_rows_.resize(std::size_t(kRowsAtOnce) * kWidth);
  glBindTexture(GL_TEXTURE_2D, base_tex_);
  for (int row = row0; row <= row1; row += kRowsAtOnce) {
    const int rows = std::min(kRowsAtOnce, row1 - row + 1);
    const std::uint32_t id0 = static_cast<std::uint32_t>(row) * kWidth;
    const std::size_t texels = std::size_t(rows) * kWidth;
    const std::size_t ids = id0 < count_ ? std::min<std::size_t>(texels, count_ - id0) : 0;
    const std::span<glm::vec4> out(base_rows_.data(), texels);
    if (ids > 0) write(id0, out.first(ids));
    for (std::size_t i = 0; i < texels; ++i) {
      glm::vec4& t = out[i];
      if (i >= ids) t = glm::vec4(0.0f, 0.0f, 0.0f, kNoFootprint);
      if (!std::isfinite(t.x)) t.x = 0.0f;
      if (!std::isfinite(t.y) || !std::isfinite(t.z)) t = glm::vec4(t.x, 0.0f, 0.0f, -1.0f);
      if (!(t.w >= 0.0f) || !std::isfinite(t.w)) t.w = kNoFootprint;
    }
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, row, kWidth, rows, GL_RGBA, GL_FLOAT, base_rows_.data());
  }
}

void FeatureStyleTextures::set_styles(std::span<const FeatureStyle> styles) {
  const std::size_t n = std::min<std::size_t>(styles.size(), count_);
  if (n == 0) return;
  ChangedRows changed;
  for (std::size_t i = 0; i < n; ++i) {
    // geometry_main.glsl: zone 0 the zones decide, 0.5 hidden, 1 always drawn.
    const std::uint8_t texel[4] = {unorm8(styles[i].height_scale), unorm8(styles[i].fade),
                                   std::uint8_t(styles[i].zone == ZoneOverride::none     ? 0
                                                : styles[i].zone == ZoneOverride::hidden ? 128
                                                                                         : 255),
                                   std::uint8_t(styles[i].style_index)};
    std::uint8_t* at = &style_scratch_[4 * i];
    if (std::equal(texel, texel + 4, at)) continue;
    std::copy(texel, texel + 4, at);
    changed.add(i);
  }
  if (!changed.any()) return;
  glBindTexture(GL_TEXTURE_2D, style_tex_);
  glTexSubImage2D(GL_TEXTURE_2D, 0, 0, changed.row0(), kWidth, changed.rows(), GL_RGBA,
                  GL_UNSIGNED_BYTE,
                  style_scratch_.data() + std::size_t(changed.row0()) * kWidth * 4);
}

void FeatureStyleTextures::write_landmark(std::uint32_t id, const float texel[4]) {
  glTexSubImage2D(GL_TEXTURE_2D, 0, int(id % kWidth), int(id / kWidth), 1, 1, GL_RGBA, GL_FLOAT,
                  texel);
}

void FeatureStyleTextures::set_landmark_scales(std::span<const LandmarkScaleTexel> scales,
                                               const glm::dvec3& camera_enu) {
  if (landmark_ids_.empty() && scales.empty()) return;
  // On its own unit: this runs inside a frame, after the bend LUT is bound to unit 0.
  glActiveTexture(GL_TEXTURE0 + gl_layout::kLandmarkScaleUnit);
  // Sized for the highest id (not the styled count: landmarks scale without relevance too).
  std::uint32_t highest = 0;
  for (const LandmarkScaleTexel& l : scales) highest = std::max(highest, l.feature_id);
  if (int(highest / kWidth) >= landmark_rows_) allocate_landmarks(int(highest / kWidth) + 1);
  glBindTexture(GL_TEXTURE_2D, landmark_tex_);
  const float unscaled[4] = {0.0f, 0.0f, 0.0f, 0.0f};
  for (const std::uint32_t id : landmark_ids_) write_landmark(id, unscaled);
  landmark_ids_.clear();
  for (const LandmarkScaleTexel& l : scales) {
    if (!std::isfinite(l.scale) || l.scale == 1.0f) continue;
    const glm::vec3 pivot(l.pivot_enu - camera_enu);
    const float texel[4] = {l.scale, pivot.x, pivot.y, pivot.z};
    write_landmark(l.feature_id, texel);
    landmark_ids_.push_back(l.feature_id);
  }
  glActiveTexture(GL_TEXTURE0);
}

void FeatureStyleTextures::bind(GLenum style_unit, GLenum base_unit) const {
  glActiveTexture(style_unit);
  glBindTexture(GL_TEXTURE_2D, style_tex_);
  glActiveTexture(base_unit);
  glBindTexture(GL_TEXTURE_2D, base_tex_);
  glActiveTexture(GL_TEXTURE0 + gl_layout::kLandmarkScaleUnit);
  glBindTexture(GL_TEXTURE_2D, landmark_tex_);
  glActiveTexture(GL_TEXTURE0);
}

}  // namespace berann
