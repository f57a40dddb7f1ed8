#include <berann/scene/mesh.hpp>

#include <glm/common.hpp>

namespace berann {

Aabb Mesh::bounds_enu() const {
  Aabb box{glm::dvec3(1e300), glm::dvec3(-1e300)};
  for (const MeshVertex& v : vertices) {
    glm::dvec3 p = origin_enu + glm::dvec3(v.position);
    box.min = glm::min(box.min, p);
    box.max = glm::max(box.max, p);
  }
  return box;
}

}  // namespace berann
