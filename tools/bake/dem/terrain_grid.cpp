#include "bake/dem/terrain_grid.hpp"

#include <algorithm>
#include <cmath>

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
}  // namespace

double terrain_height_at(const TerrainGrid& grid, double x_m, double y_m) {
  if (grid.empty()) return 0.0;
  const double u = grid.columns > 1 && grid.spacing_x_m > 0.0
                       ? std::clamp((x_m - grid.origin.x) / grid.spacing_x_m, 0.0,
                                    static_cast<double>(grid.columns - 1))
                       : 0.0;
  const double v = grid.rows > 1 && grid.spacing_y_m > 0.0
                       ? std::clamp((y_m - grid.origin.y) / grid.spacing_y_m, 0.0,
                                    static_cast<double>(grid.rows - 1))
                       : 0.0;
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
