/// @file
/// Screen-space text for the label pass: one quad per glyph of the SDF glyph atlas, placed by
/// the caller (the view's street labels and landmark names), and the atlas image they sample.
/// No GL here.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace berann {

struct TextQuad {
  /// Pixel corners (top-left origin, y down) of the glyph's box, in the order bottom-left,
  /// bottom-right, top-right, top-left of the upright glyph (so a turned glyph turns its box).
  glm::vec2 corner_px[4];
  glm::vec2 uv_min{0.0f}, uv_max{0.0f};  ///< the glyph's box in the atlas, 0..1, v down
  float depth = 0.0f;  ///< window depth [0, 1] the glyph is tested at against the scene
  float alpha = 1.0f;  ///< the fade
};

/// A single-channel signed distance atlas (128 = the glyph edge), row 0 at the top.
struct SdfAtlasImage {
  int width = 0, height = 0;
  float spread_px = 8.0f;  ///< distance range either side of the edge, atlas pixels
  std::vector<std::uint8_t> pixels;
};

struct TextStyle {
  glm::vec3 text_rgb{0.1f, 0.1f, 0.15f};
  glm::vec3 halo_rgb{1.0f};
  float halo = 0.25f;  ///< the halo's reach beyond the edge, in units of the atlas spread (0..1)
};

}  // namespace berann
