// Queries on a TerrainGrid (bake/model.hpp) and its mesh: bilinear heights for setting
// buildings and streets on the ground, and a regular-grid triangulation with normals from
// central differences as a berann::Mesh of FeatureClass::terrain.
// Not a DEM reader (srtm.hpp) and not simplified: one vertex per grid sample.
#pragma once

#include <cstdint>

#include <berann/scene/mesh.hpp>
#include "bake/model.hpp"

namespace berann::bake {

// Bilinear between the four samples around (x_m, y_m); outside the grid the nearest edge
// value. 0 for an empty grid.
double terrain_height_at(const TerrainGrid& grid, double x_m, double y_m);

// Vertices at the samples (positions relative to Mesh::origin_enu = the grid origin at z 0),
// two counter-clockwise (seen from above) triangles per cell.
Mesh build_terrain_mesh(const TerrainGrid& grid, std::uint32_t feature_id);

}  // namespace berann::bake
