#include <gtest/gtest.h>

#include <cmath>

#include <glm/geometric.hpp>

#include "bake/geometry/mesh_builder.hpp"
#include "bake/geometry/polygon_math.hpp"
#include "bake_test_support.hpp"

namespace berann::bake {
namespace {

const GroundHeight kFlat = [](const glm::dvec2&) { return 0.0; };

TEST(Extrude, WallNormalsPointOutOfTheSolidAndTheRoofIsUp) {
  BuildingPart part;
  part.footprint = {test::rectangle(0, 0, 20, 10), {test::rectangle(5, 3, 8, 6)}};
  ASSERT_TRUE(normalize_polygon(part.footprint));
  part.height_m = 12.0;
  Mesh mesh;
  mesh.origin_enu = {100.0, 50.0, 0.0};
  MeshBuilder out(mesh);
  out.set_feature(7, FeatureClass::building);
  auto area = add_extruded_part(part, 2.0, 0.0, out, nullptr);
  ASSERT_TRUE(area.ok());
  EXPECT_NEAR(*area, 200.0 - 9.0, 1e-9);
  for (const MeshVertex& v : mesh.vertices) {
    EXPECT_EQ(v.feature_id, 7u);
    EXPECT_EQ(v.feature_class, static_cast<std::uint8_t>(FeatureClass::building));
    const glm::dvec3 p = mesh.origin_enu + glm::dvec3(v.position);
    EXPECT_GE(p.z, 2.0 - 1e-4);
    EXPECT_LE(p.z, 14.0 + 1e-4);
    if (v.normal.z > 0.5f) {
      EXPECT_NEAR(p.z, 14.0, 1e-4);  // the roof
    }
  }
  int walls = 0;
  for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const MeshVertex& a = mesh.vertices[mesh.indices[t]];
    if (std::abs(a.normal.z) > 0.5f) continue;
    ++walls;
    // A wall triangle's centre lies inside its wall edge: a step along the normal leaves the
    // footprint, a step against it enters (outer ring and hole alike).
    glm::dvec3 c{0.0};
    for (int k = 0; k < 3; ++k) c += glm::dvec3(mesh.vertices[mesh.indices[t + k]].position);
    const glm::dvec2 at = glm::dvec2(mesh.origin_enu) + glm::dvec2(c / 3.0);
    const glm::dvec2 n{a.normal.x, a.normal.y};
    EXPECT_FALSE(point_in_polygon(part.footprint, at + 0.01 * n)) << at.x << "," << at.y;
    EXPECT_TRUE(point_in_polygon(part.footprint, at - 0.01 * n)) << at.x << "," << at.y;
  }
  EXPECT_EQ(walls, 2 * 8);
}

TEST(Extrude, RaisedPartGetsABottomCapFacingDown) {
  BuildingPart part;
  part.footprint.outer = test::rectangle(0, 0, 10, 10);
  part.min_height_m = 5.0;
  part.height_m = 9.0;
  Mesh mesh;
  MeshBuilder out(mesh);
  ASSERT_TRUE(add_extruded_part(part, 0.0, 0.0, out, nullptr).ok());
  int down = 0;
  for (const auto& v : mesh.vertices) {
    if (v.normal.z < -0.5f) {
      ++down;
      EXPECT_NEAR(v.position.z, 5.0f, 1e-5f);
    }
  }
  EXPECT_EQ(down, 4);
}

TEST(Ribbon, HasTheStreetWidthAndFollowsTheGround) {
  const GroundHeight slope = [](const glm::dvec2& p) { return 0.1 * p.x; };
  Mesh mesh;
  MeshBuilder out(mesh);
  TessellationStats stats;
  add_ribbon({{0, 0}, {100, 0}}, 8.0, slope, 0.2, 10.0, out, &stats);
  ASSERT_EQ(mesh.vertices.size(), 22u);  // 11 stations x 2 sides
  for (const auto& v : mesh.vertices) {
    EXPECT_NEAR(std::abs(v.position.y), 4.0f, 1e-4f);
    EXPECT_NEAR(v.position.z, 0.1f * v.position.x + 0.2f, 1e-4f);
  }
  EXPECT_EQ(stats.base_vertices, 4u);
  EXPECT_EQ(stats.adaptive_vertices, 22u);
  EXPECT_EQ(mesh.indices.size(), 20u * 3u);
}

TEST(DrapedPolygon, EveryVertexSitsOnTheGround) {
  const GroundHeight hill = [](const glm::dvec2& p) { return 0.01 * p.x * p.y; };
  Polygon park{test::rectangle(0, 0, 60, 40), {}};
  normalize_polygon(park);
  Mesh mesh;
  MeshBuilder out(mesh);
  auto area = add_draped_polygon(park, hill, 0.1, 8.0, out, nullptr);
  ASSERT_TRUE(area.ok());
  EXPECT_NEAR(*area, 2400.0, 1e-6);
  EXPECT_GT(mesh.vertices.size(), 40u);  // refined inside, so the drape can follow the hill
  for (const auto& v : mesh.vertices) {
    EXPECT_NEAR(v.position.z, 0.01f * v.position.x * v.position.y + 0.1f, 1e-3f);
  }
}

// A block cell on a slope: the roof at the ground plus its height at every vertex, the walls
// from below the ground to the roof, facing out; the roof's area the footprint's.
TEST(DrapedPrism, FollowsTheGroundWithWallsReachingBelowIt) {
  const GroundHeight slope = [](const glm::dvec2& p) { return 0.2 * p.x; };  // 20 m in 100
  Polygon block{test::rectangle(0, 0, 100, 30), {}};
  normalize_polygon(block);
  Mesh mesh;
  MeshBuilder out(mesh);
  auto area = add_draped_prism(block, slope, 12.0, 2.0, 10.0, out, nullptr);
  ASSERT_TRUE(area.ok());
  EXPECT_NEAR(*area, 3000.0, 1e-6);
  std::size_t roof = 0, top = 0, bottom = 0;
  for (const auto& v : mesh.vertices) {
    const float ground = 0.2f * v.position.x;
    if (v.normal.z > 0.9f) {
      ++roof;
      EXPECT_NEAR(v.position.z, ground + 12.0f, 1e-3f);
    } else {
      // A wall: at the top of the prism or 2 m below the ground, facing away from the middle.
      const bool at_top = std::abs(v.position.z - (ground + 12.0f)) < 1e-3f;
      const bool at_bottom = std::abs(v.position.z - (ground - 2.0f)) < 1e-3f;
      EXPECT_TRUE(at_top || at_bottom) << v.position.x << " " << v.position.z;
      top += at_top, bottom += at_bottom;
      const glm::vec2 out_dir = glm::vec2(v.position.x - 50.0f, v.position.y - 15.0f);
      EXPECT_GT(glm::dot(glm::vec2(v.normal.x, v.normal.y), out_dir), 0.0f);
    }
  }
  EXPECT_GT(roof, 10u);  // refined to 10 m, so the roof bends with the slope
  EXPECT_EQ(top, bottom);
  EXPECT_GT(top, 0u);
}

TEST(Surfaces, FaceNormalsFromWinding) {
  Mesh mesh;
  MeshBuilder out(mesh);
  add_surfaces({{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 0, 0}, {0, 0, 1}, {1, 0, 0}}}, 0.0, 0.0,
               out, nullptr);
  ASSERT_EQ(mesh.vertices.size(), 6u);
  EXPECT_NEAR(mesh.vertices[0].normal.z, 1.0f, 1e-6f);
  EXPECT_NEAR(mesh.vertices[3].normal.y, 1.0f, 1e-6f);
}

TEST(Surfaces, LongEdgesAreSplitForTheBend) {
  // A right triangle with 100 m legs and a 10 m budget: its 141 m hypotenuse needs 15 pieces,
  // so 15 x 15 similar triangles; area and winding kept, no edge longer than the budget.
  Mesh mesh;
  MeshBuilder out(mesh);
  TessellationStats stats;
  stats.max_edge_m = 10.0;
  add_surfaces({{{0, 0, 20}, {100, 0, 20}, {0, 100, 20}}}, 0.0, 10.0, out, &stats);
  EXPECT_EQ(mesh.indices.size(), 3u * 15u * 15u);
  double area = 0.0, longest = 0.0;
  for (std::size_t i = 0; i < mesh.indices.size(); i += 3) {
    const glm::dvec3 a(mesh.vertices[mesh.indices[i]].position),
        b(mesh.vertices[mesh.indices[i + 1]].position),
        c(mesh.vertices[mesh.indices[i + 2]].position);
    const glm::dvec3 n = glm::cross(b - a, c - a);
    EXPECT_GT(n.z, 0.0);  // winding kept
    area += 0.5 * glm::length(n);
    longest = std::max({longest, glm::length(b - a), glm::length(c - b), glm::length(a - c)});
  }
  EXPECT_NEAR(area, 5000.0, 1e-3);
  EXPECT_LE(longest, 10.0 + 1e-3);
  EXPECT_EQ(stats.adaptive_vertices, 16u * 17u / 2u);
  EXPECT_EQ(stats.base_vertices, 3u);
}

}  // namespace
}  // namespace berann::bake
