#include "bake/dem/terrain_grid.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <tuple>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>

namespace berann::bake {
namespace {
double at(const TerrainGrid& g, int i, int j) {
  i = std::clamp(i, 0, g.columns - 1);
  j = std::clamp(j, 0, g.rows - 1);
  return static_cast<double>(
      g.heights_m[static_cast<std::size_t>(j) * static_cast<std::size_t>(g.columns) +
                  static_cast<std::size_t>(i)]);
}
// Grid coordinates of (x_m, y_m), clamped to the grid.
glm::dvec2 grid_uv(const TerrainGrid& g, double x_m, double y_m) {
  const double u =
      g.columns > 1 && g.spacing_x_m > 0.0
          ? std::clamp((x_m - g.origin.x) / g.spacing_x_m, 0.0, static_cast<double>(g.columns - 1))
          : 0.0;
  const double v =
      g.rows > 1 && g.spacing_y_m > 0.0
          ? std::clamp((y_m - g.origin.y) / g.spacing_y_m, 0.0, static_cast<double>(g.rows - 1))
          : 0.0;
  return {u, v};
}
}  // namespace

TerrainGrid subsample_grid(const TerrainGrid& grid, int k) {
  TerrainGrid out;
  if (grid.empty() || k < 1) return out;
  out.origin = grid.origin;
  out.spacing_x_m = grid.spacing_x_m * k;
  out.spacing_y_m = grid.spacing_y_m * k;
  out.columns = (grid.columns - 1) / k + 1;
  out.rows = (grid.rows - 1) / k + 1;
  out.heights_m.reserve(static_cast<std::size_t>(out.columns) * out.rows);
  for (int j = 0; j < out.rows; ++j)
    for (int i = 0; i < out.columns; ++i) out.heights_m.push_back(float(at(grid, i * k, j * k)));
  return out;
}

double terrain_mesh_height_at(const TerrainGrid& grid, double x_m, double y_m) {
  if (grid.empty()) return 0.0;
  const glm::dvec2 uv = grid_uv(grid, x_m, y_m);
  const int i = std::min(static_cast<int>(uv.x), std::max(grid.columns - 2, 0));
  const int j = std::min(static_cast<int>(uv.y), std::max(grid.rows - 2, 0));
  const double fu = uv.x - i, fv = uv.y - j;
  const double h00 = at(grid, i, j), h11 = at(grid, i + 1, j + 1);
  // Triangles (i, j) (i + 1, j) (i + 1, j + 1) below the diagonal, (i, j) (i + 1, j + 1)
  // (i, j + 1) above it.
  if (fu >= fv) return h00 + fu * (at(grid, i + 1, j) - h00) + fv * (h11 - at(grid, i + 1, j));
  return h00 + fv * (at(grid, i, j + 1) - h00) + fu * (h11 - at(grid, i, j + 1));
}

Mesh build_far_terrain_mesh(const TerrainGrid& fine, int k, double tile_m,
                            std::uint32_t feature_id) {
  const TerrainGrid coarse = subsample_grid(fine, k);
  const Mesh top = build_terrain_mesh(coarse, feature_id);
  Mesh mesh;
  if (coarse.columns < 2 || coarse.rows < 2) return mesh;
  mesh.origin_enu = glm::dvec3(fine.origin, 0.0);
  const double sx = fine.spacing_x_m, sy = fine.spacing_y_m;
  // One vertex per fine grid point used, at the coarse mesh's height and normal there.
  std::vector<std::uint32_t> vertex_of(std::size_t(fine.columns) * fine.rows, UINT32_MAX);
  const auto vertex = [&](int i, int j) {
    std::uint32_t& v = vertex_of[std::size_t(j) * fine.columns + i];
    if (v != UINT32_MAX) return v;
    const int ci = std::min(i / k, coarse.columns - 2), cj = std::min(j / k, coarse.rows - 2);
    const double fu = double(i - ci * k) / k, fv = double(j - cj * k) / k;
    const auto n = [&](int a, int b) {
      return glm::dvec3(top.vertices[std::size_t(cj + b) * coarse.columns + (ci + a)].normal);
    };
    const glm::dvec3 normal = fu >= fv
                                  ? n(0, 0) + fu * (n(1, 0) - n(0, 0)) + fv * (n(1, 1) - n(1, 0))
                                  : n(0, 0) + fv * (n(0, 1) - n(0, 0)) + fu * (n(1, 1) - n(0, 1));
    MeshVertex mv;
    mv.position = glm::vec3(
        float(i * sx), float(j * sy),
        float(terrain_mesh_height_at(coarse, fine.origin.x + i * sx, fine.origin.y + j * sy)));
    mv.normal = glm::vec3(glm::normalize(normal));
    mv.feature_id = feature_id;
    mv.feature_class = static_cast<std::uint8_t>(FeatureClass::terrain);
    v = std::uint32_t(mesh.vertices.size());
    mesh.vertices.push_back(mv);
    return v;
  };
  const auto tile_of = [&](double i, double j) {  // of a point in fine grid units
    return std::pair{int(std::floor((fine.origin.x + i * sx) / tile_m)),
                     int(std::floor((fine.origin.y + j * sy) / tile_m))};
  };
  // The fine cell (i, j)'s triangles as build_terrain_mesh makes them: (a, b, d) below its
  // diagonal, (a, d, c) above.
  const auto fine_triangle = [&](int i, int j, bool below) {
    const std::uint32_t a = vertex(i, j), d = vertex(i + 1, j + 1);
    if (below)
      mesh.indices.insert(mesh.indices.end(), {a, vertex(i + 1, j), d});
    else
      mesh.indices.insert(mesh.indices.end(), {a, d, vertex(i, j + 1)});
  };
  for (int cj = 0; cj + 1 < coarse.rows; ++cj)
    for (int ci = 0; ci + 1 < coarse.columns; ++ci)
      for (const bool below : {true, false}) {
        // The fine sub-triangles: cells below (above) the diagonal whole, on it one half.
        std::vector<std::tuple<int, int, bool>> parts;
        for (int lj = 0; lj < k; ++lj)
          for (int li = 0; li < k; ++li) {
            if (li == lj) {
              parts.emplace_back(li, lj, below);
            } else if ((li > lj) == below) {
              parts.emplace_back(li, lj, true);
              parts.emplace_back(li, lj, false);
            }
          }
        bool one_tile = true;
        std::pair<int, int> first{};
        for (std::size_t n = 0; n < parts.size() && one_tile; ++n) {
          const auto [li, lj, b] = parts[n];
          const double i = ci * k + li + (b ? 2.0 / 3.0 : 1.0 / 3.0);
          const double j = cj * k + lj + (b ? 1.0 / 3.0 : 2.0 / 3.0);
          const auto t = tile_of(i, j);
          if (n == 0) first = t;
          one_tile = t == first;
        }
        if (one_tile) {
          const std::uint32_t a = vertex(ci * k, cj * k), d = vertex(ci * k + k, cj * k + k);
          if (below)
            mesh.indices.insert(mesh.indices.end(), {a, vertex(ci * k + k, cj * k), d});
          else
            mesh.indices.insert(mesh.indices.end(), {a, d, vertex(ci * k, cj * k + k)});
          continue;
        }
        for (const auto& [li, lj, b] : parts) fine_triangle(ci * k + li, cj * k + lj, b);
      }
  return mesh;
}

double terrain_height_at(const TerrainGrid& grid, double x_m, double y_m) {
  if (grid.empty()) return 0.0;
  const glm::dvec2 uv = grid_uv(grid, x_m, y_m);
  const double u = uv.x, v = uv.y;
  const int i = std::min(static_cast<int>(u), std::max(grid.columns - 2, 0));
  const int j = std::min(static_cast<int>(v), std::max(grid.rows - 2, 0));
  const double fu = u - i, fv = v - j;
  const double h00 = at(grid, i, j), h10 = at(grid, i + 1, j);
  const double h01 = at(grid, i, j + 1), h11 = at(grid, i + 1, j + 1);
  return (h00 * (1.0 - fu) + h10 * fu) * (1.0 - fv) + (h01 * (1.0 - fu) + h11 * fu) * fv;
}

Mesh build_terrain_mesh(const TerrainGrid& grid, std::uint32_t feature_id) {
  Mesh mesh;
  if (grid.empty()) return mesh;
  mesh.origin_enu = glm::dvec3(grid.origin, 0.0);
  const auto cols = static_cast<std::size_t>(grid.columns);
  const auto rows = static_cast<std::size_t>(grid.rows);
  mesh.vertices.resize(cols * rows);
  for (int j = 0; j < grid.rows; ++j) {
    for (int i = 0; i < grid.columns; ++i) {
      // Central differences (one-sided at the edges) for the slope.
      const int i0 = std::max(i - 1, 0), i1 = std::min(i + 1, grid.columns - 1);
      const int j0 = std::max(j - 1, 0), j1 = std::min(j + 1, grid.rows - 1);
      const double dx = (i1 - i0) * grid.spacing_x_m;
      const double dy = (j1 - j0) * grid.spacing_y_m;
      const double dzdx = dx > 0.0 ? (at(grid, i1, j) - at(grid, i0, j)) / dx : 0.0;
      const double dzdy = dy > 0.0 ? (at(grid, i, j1) - at(grid, i, j0)) / dy : 0.0;
      MeshVertex& vertex =
          mesh.vertices[static_cast<std::size_t>(j) * cols + static_cast<std::size_t>(i)];
      vertex.position =
          glm::vec3(static_cast<float>(i * grid.spacing_x_m),
                    static_cast<float>(j * grid.spacing_y_m), static_cast<float>(at(grid, i, j)));
      vertex.normal = glm::vec3(glm::normalize(glm::dvec3(-dzdx, -dzdy, 1.0)));
      vertex.feature_id = feature_id;
      vertex.feature_class = static_cast<std::uint8_t>(FeatureClass::terrain);
    }
  }
  if (cols < 2 || rows < 2) return mesh;
  mesh.indices.reserve((cols - 1) * (rows - 1) * 6);
  for (std::size_t j = 0; j + 1 < rows; ++j) {
    for (std::size_t i = 0; i + 1 < cols; ++i) {
      const auto a = static_cast<std::uint32_t>(j * cols + i);  // (i, j)
      const auto b = a + 1;                                     // (i + 1, j)
      const auto c = static_cast<std::uint32_t>(a + cols);      // (i, j + 1)
      const auto d = c + 1;                                     // (i + 1, j + 1)
      mesh.indices.insert(mesh.indices.end(), {a, b, d, a, d, c});
    }
  }
  return mesh;
}

}  // namespace berann::bake
