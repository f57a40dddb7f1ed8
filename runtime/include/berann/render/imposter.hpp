/// @file
/// Landmark imposters (adaptive landmark scaling, Glander et al. 2007): a small picture of a
/// landmark seen from its best-view direction, drawn once per scene into an RGBA atlas, then
/// shown as a screen quad where the landmark itself would be too small or is hidden. And the
/// occlusion probes that tell the view whether a landmark's top is hidden. No GL here.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace berann {

struct ImposterSource {
  std::vector<glm::vec3> triangles;      ///< 3 per triangle, metres about the landmark's base pivot
  glm::vec3 view_dir{0.0f, 1.0f, 0.0f};  ///< from the viewer towards the landmark (unit)
  glm::vec3 rgb{0.8f, 0.6f, 0.4f};
};

/// Where a source landed in the atlas: its picture's box (uv, v down), and its width over its
/// height in pixels; `ok` false: an empty source, or no room left (no imposter for it).
struct ImposterCell {
  glm::vec2 uv_min{0.0f}, uv_max{0.0f};
  float aspect = 1.0f;
  bool ok = false;
};

/// A probe's result: not known yet (the GPU has not answered), hidden, or visible.
enum class ProbeResult : std::uint8_t { unknown, hidden, visible };

}  // namespace berann
