/// @file
/// A CPU triangle mesh in local ENU metres relative to its own origin (double), the unit the
/// renderer uploads and the scene pack stores. Vertex layout matches shaders/attributes.glsl.
/// Not a scene graph: no transforms beyond the origin, no materials beyond the feature class.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include <berann/core/aabb.hpp>
#include <berann/scene/feature_class.hpp>

namespace berann {

struct MeshVertex {
  glm::vec3 position{0.0f};  ///< metres, relative to Mesh::origin_enu
  glm::vec3 normal{0.0f, 0.0f, 1.0f};
  std::uint32_t feature_id = 0;    ///< index into the scene's feature table (0 = none)
  std::uint8_t feature_class = 0;  ///< FeatureClass
  std::uint8_t pad[3] = {0, 0, 0};
};
static_assert(sizeof(MeshVertex) == 32, "MeshVertex layout is shared with the GPU");

struct Mesh {
  glm::dvec3 origin_enu{0.0};  ///< ENU metres of the scene origin frame
  std::vector<MeshVertex> vertices;
  std::vector<std::uint32_t> indices;  ///< triangles
  Aabb bounds_enu() const;             ///< in scene ENU (origin added)
};

}  // namespace berann
