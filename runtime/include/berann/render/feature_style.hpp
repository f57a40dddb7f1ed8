/// @file
/// How one feature is drawn this frame, beyond its class colour: what the relevance styles
/// decide (DESIGN §4). Indexed by feature id; the renderer uploads it to the GPU per id, so
/// restyling never re-uploads a mesh. No GL here.
#pragma once

#include <cstdint>

#include <glm/vec3.hpp>

namespace berann {

/// How the stylization zones treat a feature: as its zone decides, or overridden by relevance
/// (the route corridor stays at G0: its original buildings always drawn, the block cells that
/// stand for them hidden).
enum class ZoneOverride : unsigned char { none, hidden, shown };

struct FeatureStyle {
  float height_scale = 1.0f;  ///< 1: as baked; 0: flat on its base (lowered buildings)
  float fade = 0.0f;          ///< 0: as lit; 1: the palette's fade colour (faded occluders)
  ZoneOverride zone = ZoneOverride::none;
  std::uint8_t style_index = 0;  ///< the map style's kind colour (Palette::style_rgba); 0: class
};

/// Adaptive landmark scaling (view/landmark_scaling.hpp): the feature is scaled by `scale`
/// about `pivot_enu` (its base) before the bend.
struct LandmarkScaleTexel {
  std::uint32_t feature_id = 0;
  float scale = 1.0f;
  glm::dvec3 pivot_enu{0.0};
};

}  // namespace berann
