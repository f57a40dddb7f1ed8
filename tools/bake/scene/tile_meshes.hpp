// The scene builder's work on tile meshes that knows nothing of features: a mesh's triangles
// dealt into the tiles by their centroid and copied there, the ground grid of a flat tile,
// a tile's base moved onto the far ground, and the skirt under a far tile's border. Not which
// feature goes where (scene_builder.cpp).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <utility>
#include <vector>

#include <glm/vec2.hpp>

#include <berann/scene/mesh.hpp>
#include "bake/geometry/mesh_builder.hpp"
#include "bake/scene/scene_builder.hpp"

namespace berann::bake {

// The triangles of `mesh` (index of their first index) by the tile_m cell of their centroid,
// only the cells `owns` keeps (null: every cell).
std::map<std::pair<int, int>, std::vector<std::uint32_t>> triangles_by_cell(
    const Mesh& mesh, double tile_m, const std::function<bool(int ix, int iy)>& owns);

// Those triangles of `mesh` into `out`, each vertex once; `class_params` per vertex of `mesh`,
// or null (0 each).
void copy_triangles(const Mesh& mesh, const std::vector<std::uint32_t>& triangles,
                    const std::vector<float>* class_params, MeshBuilder& out);

// A flat grid over [lo, hi] at z_m, cells no longer than cell_m, facing up.
void add_ground_grid(glm::dvec2 lo, glm::dvec2 hi, double cell_m, double z_m, MeshBuilder& out);

// Every triangle of `fine` that is not its terrain, into `out`, moved from the fine ground
// onto the far one (each vertex by far(p) - fine(p)), with its feature and class parameter.
void copy_onto_far_ground(const BakedTile& fine, const GroundHeight& fine_ground,
                          const GroundHeight& far_ground, MeshBuilder& out);

// Along each edge of the tile's terrain that one triangle uses, a quad down to depth_m
// below it, wound to face away from that triangle, with the edge's normals.
void add_skirt(BakedTile& tile, double depth_m);

}  // namespace berann::bake
