#include <berann/scene/height_field.hpp>

#include <gtest/gtest.h>

#include <cmath>

#include <berann/scene/procedural_city.hpp>

namespace berann {
namespace {

TEST(HeightField, SamplesTerrainAndFillsGaps) {
  // A sloped terrain quad z = 0.1 x over [0, 200] x [0, 100], plus a building that must not count.
  Mesh terrain;
  terrain.origin_enu = {1000.0, 2000.0, 5.0};
  append_quad_grid(terrain, {0, 0, 0}, {200, 0, 20}, {0, 100, 0}, 20, 10, 1, FeatureClass::terrain);
  Mesh building;
  append_quad_grid(building, {1050, 2050, 300}, {10, 0, 0}, {0, 10, 0}, 1, 1, 2,
                   FeatureClass::building);
  const HeightField f =
      HeightField::from_meshes({&terrain, &building}, FeatureClass::terrain, 10.0);
  ASSERT_FALSE(f.empty());
  EXPECT_NEAR(*f.height_at(1100.0, 2050.0), 5.0 + 10.0, 0.6);
  EXPECT_NEAR(*f.height_at(1010.0, 2010.0), 5.0 + 1.0, 0.6);
  EXPECT_NEAR(*f.height_at(-1e6, 2050.0), 5.0, 1e-9);  // clamped to the edge
  EXPECT_FALSE(f.height_at(std::nan(""), 0.0).has_value());
  EXPECT_TRUE(HeightField::from_meshes({&building}, FeatureClass::terrain, 10.0).empty());
  EXPECT_FALSE(HeightField().height_at(0, 0).has_value());
}

TEST(HeightField, EmptyCellsTakeTheNearestHeight) {
  // Two far-apart terrain patches at different heights; the gap between is filled.
  Mesh a, b;
  append_quad_grid(a, {0, 0, 10}, {10, 0, 0}, {0, 10, 0}, 1, 1, 1, FeatureClass::terrain);
  append_quad_grid(b, {500, 0, 50}, {10, 0, 0}, {0, 10, 0}, 1, 1, 1, FeatureClass::terrain);
  const HeightField f = HeightField::from_meshes({&a, &b}, FeatureClass::terrain, 5.0);
  EXPECT_NEAR(*f.height_at(100.0, 5.0), 10.0, 1e-9);
  EXPECT_NEAR(*f.height_at(450.0, 5.0), 50.0, 1e-9);
}

}  // namespace
}  // namespace berann
