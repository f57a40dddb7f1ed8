#include "view/touch_pick.hpp"

#include <cmath>

namespace berann {

bool is_pick_target(FeatureClass c) {
  switch (c) {
    case FeatureClass::building:
    case FeatureClass::landmark:
    case FeatureClass::railway:
    case FeatureClass::marker:
    case FeatureClass::vehicle:
      return true;
    default:
      return false;
  }
}

std::optional<glm::ivec2> nearest_pick_target(std::span<const std::uint32_t> ids, glm::ivec2 origin,
                                              glm::ivec2 size, glm::ivec2 tap, double radius_px,
                                              const std::function<bool(std::uint32_t)>& is_target) {
  if (!(radius_px >= 0.0) || size.x <= 0 || size.y <= 0 ||
      ids.size() < std::size_t(size.x) * std::size_t(size.y))
    return std::nullopt;
  const double r2 = radius_px * radius_px;
  std::optional<glm::ivec2> best;
  double best_d2 = INFINITY;
  std::uint32_t last_id = 0;  // runs of one id ask is_target once
  bool last_target = false;
  for (int y = 0; y < size.y; ++y) {
    const double dy = double(origin.y + y - tap.y);
    if (dy * dy > r2 || dy * dy >= best_d2) continue;
    for (int x = 0; x < size.x; ++x) {
      const double dx = double(origin.x + x - tap.x);
      const double d2 = dx * dx + dy * dy;
      if (d2 > r2 || d2 >= best_d2) continue;
      const std::uint32_t id = ids[std::size_t(y) * size.x + x];
      if (id == 0) continue;
      if (id != last_id) {
        last_id = id;
        last_target = is_target(id);
      }
      if (!last_target) continue;
      best_d2 = d2;
      best = glm::ivec2(origin.x + x, origin.y + y);
    }
  }
  return best;
}

}  // namespace berann
