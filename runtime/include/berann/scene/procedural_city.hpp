/// @file
/// A procedural city built in memory: a street grid, a few thousand box buildings of varied
/// heights, a river and a park, on tessellated ground, split into square tiles. A fixture for
/// render tests and benchmarks (the shipped default scene is baked from OSM by berann-bake).
/// Deterministic for a seed. Not a substitute for real data: no terrain, no labels.
#pragma once

#include <cstdint>
#include <vector>

#include <berann/scene/feature_class.hpp>
#include <berann/scene/mesh.hpp>

namespace berann {

struct ProceduralCityOptions {
  std::uint64_t seed = 1;
  double extent_m = 2400.0;  ///< square side, centred on the origin
  double block_m = 100.0;    ///< street spacing
  double street_width_m = 12.0;
  double tile_m = 200.0;
  double max_edge_m = 12.0;  ///< ground, street and roof edges are split to at most this
};

struct ProceduralCity {
  std::vector<Mesh> tiles;
  std::vector<FeatureClass> feature_classes;  ///< indexed by feature id (0 = none)
  std::size_t building_count = 0;
};

ProceduralCity build_procedural_city(const ProceduralCityOptions& options);

/// Appends a planar grid quad: corner + [0,1]^2 * (edge_u, edge_v), split into nu x nv cells,
/// wound counter-clockwise around `normal`'s side.
void append_quad_grid(Mesh& mesh, const glm::vec3& corner, const glm::vec3& edge_u,
                      const glm::vec3& edge_v, int nu, int nv, std::uint32_t feature_id,
                      FeatureClass feature_class);

}  // namespace berann
