// TerrainGrid queries and the terrain mesh on small grids with known surfaces.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include "bake/dem/terrain_grid.hpp"

namespace berann::test {
namespace {

// z = 2x + 3y + 5 sampled on a 4 x 3 grid, origin (10, 20), spacing 5 m x 10 m.
bake::TerrainGrid plane_grid() {
  bake::TerrainGrid g;
  g.origin = glm::dvec2(10.0, 20.0);
  g.spacing_x_m = 5.0;
  g.spacing_y_m = 10.0;
  g.columns = 4;
  g.rows = 3;
  for (int j = 0; j < g.rows; ++j)
    for (int i = 0; i < g.columns; ++i)
      g.heights_m.push_back(
          static_cast<float>(2.0 * (g.origin.x + i * 5.0) + 3.0 * (g.origin.y + j * 10.0) + 5.0));
  return g;
}

struct HeightCase {
  double x, y, expected;
};

TEST(TerrainGrid, BilinearInsideClampedOutside) {
  const bake::TerrainGrid g = plane_grid();
  const HeightCase cases[] = {
      {10.0, 20.0, 2 * 10.0 + 3 * 20.0 + 5},    // first sample
      {12.5, 27.0, 2 * 12.5 + 3 * 27.0 + 5},    // inside a cell: a plane is exact
      {25.0, 40.0, 2 * 25.0 + 3 * 40.0 + 5},    // last sample
      {0.0, 30.0, 2 * 10.0 + 3 * 30.0 + 5},     // west of the grid: its west edge
      {100.0, 100.0, 2 * 25.0 + 3 * 40.0 + 5},  // beyond the NE corner
      {17.0, -5.0, 2 * 17.0 + 3 * 20.0 + 5},    // south of the grid
  };
  for (const HeightCase& c : cases)
    EXPECT_NEAR(bake::terrain_height_at(g, c.x, c.y), c.expected, 1e-4) << c.x << ", " << c.y;
  EXPECT_EQ(bake::terrain_height_at(bake::TerrainGrid{}, 1.0, 2.0), 0.0);
}

TEST(TerrainGrid, MeshHasOneVertexPerSampleAndUpwardPlaneNormals) {
  const bake::TerrainGrid g = plane_grid();
  const Mesh mesh = bake::build_terrain_mesh(g, 7);
  ASSERT_EQ(mesh.vertices.size(), 12u);
  ASSERT_EQ(mesh.indices.size(), 3u * 2u * 6u);
  EXPECT_EQ(mesh.origin_enu, glm::dvec3(10.0, 20.0, 0.0));
  const glm::vec3 expected_normal = glm::normalize(glm::vec3(-2.0f, -3.0f, 1.0f));
  for (const MeshVertex& v : mesh.vertices) {
    EXPECT_EQ(v.feature_id, 7u);
    EXPECT_EQ(v.feature_class, static_cast<std::uint8_t>(FeatureClass::terrain));
    EXPECT_NEAR(glm::distance(v.normal, expected_normal), 0.0f, 1e-5f);
    const glm::dvec3 p = mesh.origin_enu + glm::dvec3(v.position);
    EXPECT_NEAR(p.z, 2 * p.x + 3 * p.y + 5, 1e-3);
  }
  for (std::size_t t = 0; t < mesh.indices.size(); t += 3) {
    const glm::vec3 a = mesh.vertices[mesh.indices[t]].position;
    const glm::vec3 b = mesh.vertices[mesh.indices[t + 1]].position;
    const glm::vec3 c = mesh.vertices[mesh.indices[t + 2]].position;
    EXPECT_GT(glm::cross(b - a, c - a).z, 0.0f) << "triangle " << t / 3 << " faces down";
  }
  const Aabb box = mesh.bounds_enu();
  EXPECT_EQ(box.min.x, 10.0);
  EXPECT_EQ(box.max.y, 40.0);
}

TEST(TerrainGrid, EmptyGridGivesEmptyMesh) {
  const Mesh mesh = bake::build_terrain_mesh(bake::TerrainGrid{}, 1);
  EXPECT_TRUE(mesh.vertices.empty());
  EXPECT_TRUE(mesh.indices.empty());
}

}  // namespace
}  // namespace berann::test
