#include <gtest/gtest.h>

#include "bake/geometry/corridor.hpp"
#include "bake/geometry/polygon_math.hpp"
#include "bake/loa/block_cells.hpp"
#include "bake_test_support.hpp"

namespace berann::bake {
namespace {

TEST(Corridor, KeepsOnlyWhatLiesAlongTheRoute) {
  const Corridor corridor({{0, 0}, {1000, 0}}, 100.0);
  EXPECT_NEAR(corridor.area_m2(), 1000.0 * 200.0 + 3.14159265 * 100.0 * 100.0, 0.01 * 230000.0);
  CityModel model;
  model.buildings.push_back(test::box_building("near", 10, 10, 30, 30, 10));
  model.buildings.push_back(test::box_building("far", 10, 500, 30, 520, 10));
  model.streets.push_back(test::street("crossing", {500, -500}, {500, 500}));
  Area park;
  park.source_id = "park";
  park.polygon.outer = test::rectangle(200, -300, 400, 300);
  model.areas.push_back(park);
  ImportReport report;
  clip_model(model, corridor, report);
  ASSERT_EQ(model.buildings.size(), 1u);
  EXPECT_EQ(model.buildings[0].source_id, "near");
  EXPECT_EQ(report.get("corridor:dropped:building"), 1u);
  ASSERT_EQ(model.streets.size(), 1u);
  EXPECT_NEAR(polyline_length(model.streets[0].centerline), 200.0, 0.5);
  ASSERT_EQ(model.areas.size(), 1u);
  EXPECT_NEAR(polygon_area(model.areas[0].polygon), 200.0 * 200.0, 1.0);
}

// A 3 x 3 grid of blocks; buildings in four of them. G1 keeps a cell per occupied block with
// the footprint-weighted mean height; G2 (major streets only: the outer ring is secondary)
// merges the inner blocks into one.
TEST(BlockCells, OneCellPerOccupiedBlockWithWeightedHeight) {
  std::vector<Street> streets;
  for (int i = 0; i <= 3; ++i) {
    const double v = i * 100.0;
    const StreetClass cls = (i == 0 || i == 3) ? StreetClass::secondary : StreetClass::residential;
    streets.push_back(test::street("h" + std::to_string(i), {-20, v}, {320, v}, cls));
    streets.push_back(test::street("v" + std::to_string(i), {v, -20}, {v, 320}, cls));
  }
  std::vector<Building> buildings{
      test::box_building("a", 20, 20, 40, 40, 10), test::box_building("b", 50, 50, 90, 70, 20),
      test::box_building("c", 120, 20, 180, 80, 30), test::box_building("d", 220, 220, 260, 260, 6),
      test::box_building("e", 120, 220, 150, 250, 9)};
  const auto g1 = build_block_cells(streets, buildings, {}, false);
  ASSERT_EQ(g1.size(), 4u);
  std::size_t total = 0;
  for (const auto& cell : g1) {
    total += cell.building_count;
    if (cell.building_count == 2) {
      // (400 * 10 + 800 * 20) / 1200
      EXPECT_NEAR(cell.height_m, 20000.0 / 1200.0, 1e-9);
      // The buildings grown by kCellReachM, within the block (80.5 m square inside the extent).
      EXPECT_GT(polygon_area(cell.polygon), 1200.0 + 2000.0);
      EXPECT_LT(polygon_area(cell.polygon), 80.5 * 80.5);
    }
  }
  EXPECT_EQ(total, buildings.size());
  // G2: one block (the inner streets are residential); its cells are the pieces of the grown
  // footprints, all at the block's mean height.
  const auto g2 = build_block_cells(streets, buildings, {}, true);
  ASSERT_FALSE(g2.empty());
  const double mean = (400 * 10 + 800 * 20 + 3600 * 30 + 1600 * 6 + 900 * 9) / 7300.0;
  for (const auto& cell : g2) {
    EXPECT_EQ(cell.building_count, buildings.size());
    EXPECT_NEAR(cell.height_m, mean, 1e-9);
  }
}

TEST(BlockCells, WaterIsNotFilled) {
  std::vector<Building> buildings{test::box_building("pier", 40, 40, 50, 50, 6)};
  Area sea;
  sea.feature_class = FeatureClass::water;
  sea.polygon.outer = test::rectangle(0, 0, 45, 100);
  const auto cells =
      build_block_cells({test::street("s", {-50, -20}, {150, -20})}, buildings, {sea}, false);
  ASSERT_EQ(cells.size(), 1u);
  for (const auto& p : cells[0].polygon.outer) EXPECT_GE(p.x, 45.0 - 1e-3);
}

TEST(BlockCells, LandmarksAreNotMerged) {
  std::vector<Building> buildings{test::box_building("tower", 20, 20, 40, 40, 120)};
  buildings[0].landmark = true;
  EXPECT_TRUE(
      build_block_cells({test::street("s", {-50, 0}, {50, 0})}, buildings, {}, false).empty());
}

}  // namespace
}  // namespace berann::bake
