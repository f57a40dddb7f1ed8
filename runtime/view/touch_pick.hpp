// Touch-sized picking: a finger covers several millimetres, so a tap a few pixels off a
// building, a landmark or the vehicle must still pick it. Within `radius_px` of the tap, the
// pixel of a pick target nearest to it wins (distance 0 when the tap is on one); surfaces
// (ground, streets, water, green, terrain, the route ribbon) are targets only where no target
// is within reach, and then the tapped pixel itself is picked. Pure: it reads an id window the
// caller read back. Private to berann_view (NavigationView::pick).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <span>

#include <glm/vec2.hpp>

#include <berann/scene/feature_class.hpp>

namespace berann {

// Whether a feature of this class is a thing a tap aims at (not a surface it lands on).
bool is_pick_target(FeatureClass c);

// The pixel to pick for a tap at `tap`: the nearest pixel of `ids` (a window of `size` pixels
// whose top-left pixel is `origin`, rows from the top) within radius_px whose id is a target,
// ties to the first in row order; nullopt when none is.
std::optional<glm::ivec2> nearest_pick_target(std::span<const std::uint32_t> ids, glm::ivec2 origin,
                                              glm::ivec2 size, glm::ivec2 tap, double radius_px,
                                              const std::function<bool(std::uint32_t)>& is_target);

}  // namespace berann
