#include "bake/scene/tile_meshes.hpp"

#include <algorithm>
#include <cmath>

#include <glm/vec3.hpp>

namespace berann::bake {

std::map<std::pair<int, int>, std::vector<std::uint32_t>> triangles_by_cell(
    const Mesh& mesh, double tile_m, const std::function<bool(int, int)>& owns) {
  std::map<std::pair<int, int>, std::vector<std::uint32_t>> by_cell;
  for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const glm::dvec3 c = mesh.origin_enu + glm::dvec3(mesh.vertices[mesh.indices[t]].position +
                                                      mesh.vertices[mesh.indices[t + 1]].position +
                                                      mesh.vertices[mesh.indices[t + 2]].position) /
                                               3.0;
    const int ix = static_cast<int>(std::floor(c.x / tile_m));
    const int iy = static_cast<int>(std::floor(c.y / tile_m));
    if (owns && !owns(ix, iy)) continue;
    by_cell[{ix, iy}].push_back(static_cast<std::uint32_t>(t));
  }
  return by_cell;
}

void copy_triangles(const Mesh& mesh, const std::vector<std::uint32_t>& triangles,
                    const std::vector<float>* class_params, MeshBuilder& out) {
  std::map<std::uint32_t, std::uint32_t> remap;
  for (std::uint32_t t : triangles) {
    std::uint32_t v[3];
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t src = mesh.indices[t + k];
      auto [it, inserted] = remap.try_emplace(src, 0);
      if (inserted) {
        const MeshVertex& mv = mesh.vertices[src];
        it->second = out.add_vertex(mesh.origin_enu + glm::dvec3(mv.position), mv.normal,
                                    class_params != nullptr ? (*class_params)[src] : 0.0f);
      }
      v[k] = it->second;
    }
    out.add_triangle(v[0], v[1], v[2]);
  }
}

void add_ground_grid(glm::dvec2 lo, glm::dvec2 hi, double cell_m, double z_m, MeshBuilder& out) {
  const glm::vec3 up{0.0f, 0.0f, 1.0f};
  const int nx = std::max(1, static_cast<int>(std::ceil((hi.x - lo.x) / cell_m)));
  const int ny = std::max(1, static_cast<int>(std::ceil((hi.y - lo.y) / cell_m)));
  const std::uint32_t first = static_cast<std::uint32_t>(out.vertex_count());
  for (int j = 0; j <= ny; ++j) {
    for (int i = 0; i <= nx; ++i) {
      const glm::dvec2 p =
          lo + (hi - lo) * glm::dvec2(static_cast<double>(i) / nx, static_cast<double>(j) / ny);
      out.add_vertex({p.x, p.y, z_m}, up);
    }
  }
  const auto at = [&](int i, int j) {
    return first + static_cast<std::uint32_t>(j * (nx + 1) + i);
  };
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      out.add_triangle(at(i, j), at(i + 1, j), at(i + 1, j + 1));
      out.add_triangle(at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
  }
}

void copy_onto_far_ground(const BakedTile& fine, const GroundHeight& fine_ground,
                          const GroundHeight& far_ground, MeshBuilder& out) {
  std::map<std::uint32_t, std::uint32_t> remap;
  const auto is_terrain = [&fine](std::uint32_t v) {
    return fine.mesh.vertices[v].feature_class == std::uint8_t(FeatureClass::terrain);
  };
  for (std::size_t t = 0; t + 2 < fine.mesh.indices.size(); t += 3) {
    const std::uint32_t* tri = &fine.mesh.indices[t];
    if (is_terrain(tri[0]) && is_terrain(tri[1]) && is_terrain(tri[2])) continue;
    std::uint32_t v[3];
    for (int k = 0; k < 3; ++k) {
      auto [it, inserted] = remap.try_emplace(tri[k], 0);
      if (inserted) {
        const MeshVertex& mv = fine.mesh.vertices[tri[k]];
        glm::dvec3 p = fine.mesh.origin_enu + glm::dvec3(mv.position);
        p.z += far_ground(glm::dvec2(p)) - fine_ground(glm::dvec2(p));
        out.set_feature(mv.feature_id, FeatureClass(mv.feature_class));
        it->second = out.add_vertex(p, mv.normal,
                                    fine.class_params.empty() ? 0.0f : fine.class_params[tri[k]]);
      }
      v[k] = it->second;
    }
    out.add_triangle(v[0], v[1], v[2]);
  }
}

void add_skirt(BakedTile& tile, double depth_m) {
  Mesh& mesh = tile.mesh;
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> uses;  // undirected edge: count
  std::vector<std::pair<std::uint32_t, std::uint32_t>> directed;
  for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const std::uint32_t* tri = &mesh.indices[t];
    if (mesh.vertices[tri[0]].feature_class != std::uint8_t(FeatureClass::terrain)) continue;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = tri[k], c = tri[(k + 1) % 3];
      ++uses[{std::min(a, c), std::max(a, c)}];
      directed.emplace_back(a, c);
    }
  }
  MeshBuilder b(mesh, &tile.class_params);
  std::map<std::uint32_t, std::uint32_t> below;  // top vertex: its copy depth_m down
  const auto down = [&](std::uint32_t v) {
    auto [it, inserted] = below.try_emplace(v, 0);
    if (inserted) {
      const MeshVertex top = mesh.vertices[v];
      b.set_feature(top.feature_id, FeatureClass(top.feature_class));
      it->second = b.add_vertex(
          mesh.origin_enu + glm::dvec3(top.position) - glm::dvec3(0.0, 0.0, depth_m), top.normal);
    }
    return it->second;
  };
  for (const auto& [a, c] : directed) {
    if (uses[{std::min(a, c), std::max(a, c)}] != 1) continue;
    // The triangle lies left of a -> c (counter-clockwise seen from above): (a, a', c) and
    // (c, a', c') face right, away from it.
    const std::uint32_t ad = down(a), cd = down(c);
    b.add_triangle(a, ad, c);
    b.add_triangle(c, ad, cd);
  }
}

}  // namespace berann::bake
