// Queries on a TerrainGrid (bake/model.hpp) and its mesh: bilinear heights for setting
// buildings and streets on the ground, and a regular-grid triangulation with normals from
// central differences as a berann::Mesh of FeatureClass::terrain; a coarser grid of every
// k-th sample (the far ground, whose points coincide with the fine grid's), the height on
// the mesh's own triangles, and the far ground's mesh.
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

// Every k-th sample of `grid` from its origin (k >= 1), so each point is one of the grid's:
// (columns - 1) / k + 1 columns (the fine samples past the last whole coarse cell are dropped).
TerrainGrid subsample_grid(const TerrainGrid& grid, int k);

// The height on build_terrain_mesh's triangles (planar per triangle, each cell split along
// its (i, j)-(i + 1, j + 1) diagonal); outside the grid the nearest edge point's.
double terrain_mesh_height_at(const TerrainGrid& grid, double x_m, double y_m);

// The far ground's terrain: the mesh of subsample_grid(fine, k), except that a coarse
// triangle whose k x k fine sub-triangles do not all have their centroids in one tile of
// `tile_m` is given as those sub-triangles (on the coarse triangle's plane, so they meet
// their neighbours without a crack). Split into tiles by triangle centroid, as the fine mesh
// is, each tile then covers exactly the ground the fine mesh's tile covers. Every vertex is a
// fine grid point; normals interpolate the coarse mesh's.
Mesh build_far_terrain_mesh(const TerrainGrid& fine, int k, double tile_m,
                            std::uint32_t feature_id);

}  // namespace berann::bake
