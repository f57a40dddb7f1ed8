/// @file
/// How one feature is drawn this frame, beyond its class colour: what the relevance styles
/// decide (DESIGN §4). Indexed by feature id; the renderer uploads it to the GPU per id, so
/// restyling never re-uploads a mesh. No GL here.
#pragma once

namespace berann {

struct FeatureStyle {
  float height_scale = 1.0f;  ///< 1: as baked; 0: flat on its base (lowered buildings)
  float fade = 0.0f;          ///< 0: as lit; 1: the palette's fade colour (faded occluders)
};

}  // namespace berann
