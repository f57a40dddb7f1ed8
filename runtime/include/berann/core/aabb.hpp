/// @file
/// An axis-aligned box in ENU metres (double): what meshes, tiles and bent bounds share.
/// Empty when min lies above max on any axis. No transforms, no intersection tests.
#pragma once

#include <glm/vec3.hpp>

namespace berann {

struct Aabb {
  glm::dvec3 min{0.0};
  glm::dvec3 max{0.0};
  bool empty() const { return min.x > max.x || min.y > max.y || min.z > max.z; }
};

}  // namespace berann
