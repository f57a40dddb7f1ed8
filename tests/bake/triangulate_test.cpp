#include <gtest/gtest.h>

#include <cmath>

#include "bake/geometry/polygon_math.hpp"
#include "bake/geometry/triangulate.hpp"
#include "bake_test_support.hpp"

namespace berann::bake {
namespace {

using test::rectangle;

struct PolygonCase {
  const char* name;
  Polygon polygon;
};

std::vector<PolygonCase> polygon_cases() {
  Polygon l_shape{{{0, 0}, {30, 0}, {30, 10}, {10, 10}, {10, 40}, {0, 40}}, {}};
  Polygon with_hole{rectangle(0, 0, 50, 50), {rectangle(10, 10, 20, 20)}};
  Polygon two_holes{rectangle(0, 0, 100, 40),
                    {rectangle(10, 10, 30, 30), rectangle(60, 5, 90, 35)}};
  Polygon comb{{{0, 0},
                {50, 0},
                {50, 30},
                {40, 30},
                {40, 5},
                {30, 5},
                {30, 30},
                {20, 30},
                {20, 5},
                {10, 5},
                {10, 30},
                {0, 30}},
               {}};
  Polygon far_away{rectangle(1.0e5, -2.0e5, 1.0e5 + 12.5, -2.0e5 + 7.25), {}};
  for (Polygon* p : {&l_shape, &with_hole, &two_holes, &comb, &far_away}) normalize_polygon(*p);
  return {{"l_shape", l_shape},
          {"square_with_hole", with_hole},
          {"two_holes", two_holes},
          {"comb", comb},
          {"far_from_origin", far_away}};
}

TEST(Triangulate, AreaMatchesThePolygonForEveryCase) {
  for (const auto& c : polygon_cases()) {
    for (double max_edge : {0.0, 4.0}) {
      auto t = triangulate(c.polygon, max_edge);
      ASSERT_TRUE(t.ok()) << c.name << ": " << t.error().message;
      EXPECT_NEAR(t->area_m2(), polygon_area(c.polygon), 1e-6 * polygon_area(c.polygon))
          << c.name << " max_edge " << max_edge;
      // Every triangle counter-clockwise and none inside a hole.
      for (std::size_t i = 0; i + 2 < t->indices.size(); i += 3) {
        const glm::dvec2 a = t->points[t->indices[i]], b = t->points[t->indices[i + 1]],
                         d = t->points[t->indices[i + 2]];
        EXPECT_GT((b.x - a.x) * (d.y - a.y) - (d.x - a.x) * (b.y - a.y), 0.0) << c.name;
        EXPECT_TRUE(point_in_polygon(c.polygon, (a + b + d) / 3.0)) << c.name;
      }
    }
  }
}

TEST(Triangulate, RefinementBoundsTheEdgeLength) {
  Polygon big{rectangle(0, 0, 200, 120), {rectangle(50, 40, 80, 70)}};
  normalize_polygon(big);
  TessellationStats stats;
  auto coarse = triangulate(big, 0.0);
  auto fine = triangulate(big, 10.0, &stats);
  ASSERT_TRUE(coarse.ok() && fine.ok());
  EXPECT_GT(longest_edge_xy(coarse->points, coarse->indices), 100.0);
  EXPECT_LE(longest_edge_xy(fine->points, fine->indices), 10.0 * 1.5);
  EXPECT_EQ(stats.base_vertices, coarse->points.size());
  EXPECT_EQ(stats.adaptive_vertices, fine->points.size());
  EXPECT_GT(stats.uniform_vertices(stats.uniform_pieces(10.0)), stats.adaptive_vertices);
}

TEST(Triangulate, DegeneratePolygonIsAnErrorWithAReason) {
  Polygon line{{{0, 0}, {10, 0}, {20, 0}}, {}};
  auto t = triangulate(line, 0.0);
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.error().message.find("covers nothing"), std::string::npos) << t.error().message;
}

TEST(Triangulate, SelfCrossingRingDoesNotThrow) {
  Polygon bow{{{0, 0}, {10, 10}, {10, 0}, {0, 10}}, {}};  // a bow tie
  auto t = triangulate(bow, 0.0);
  ASSERT_TRUE(t.ok()) << t.error().message;
  EXPECT_NEAR(t->area_m2(), 50.0, 1e-6);  // two triangles of 25 m^2 (even-odd inside)
}

TEST(TessellationStats, UniformVerticesFollowTheSplittingFormula) {
  TessellationStats s;
  s.max_edge_m = 5.0;
  s.add_base(3, 3, 1, 10.0);  // one triangle, longest edge 10 m: 2 pieces per edge per shape
  EXPECT_EQ(s.uniform_per_shape_vertices, 6u);
  EXPECT_EQ(s.uniform_vertices(1), 3u);
  EXPECT_EQ(s.uniform_vertices(2), 6u);   // 3 + 3 midpoints
  EXPECT_EQ(s.uniform_vertices(3), 10u);  // 3 + 6 + 1 inside
  EXPECT_EQ(s.uniform_pieces(4.0), 3u);
}

}  // namespace
}  // namespace berann::bake
