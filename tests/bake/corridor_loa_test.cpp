#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>
#include <utility>

#include <glm/geometric.hpp>

#include "bake/bake_pipeline.hpp"
#include "bake/geometry/corridor.hpp"
#include "bake/geometry/polygon_math.hpp"
#include "bake/loa/block_cells.hpp"
#include "bake/osm/osm_extracts.hpp"
#include "bake/osm/osm_import.hpp"
#include "bake_test_support.hpp"
#include "support/test_data.hpp"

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

// A coast of 4,000 points across 7 x 5 cells (and past them), cut by halving the range: each cell's
// pieces are what clipping the whole polygon to that cell gives, their areas sum to the polygon's,
// and only the wanted cells come back.
// The rectangles the import keeps objects in: every point of the corridor grown by the margin
// lies in them (a zig-zag route with a 3 km diagonal), few points beyond; the indexed test
// answers as testing every rectangle does.
TEST(Corridor, ReachCoversTheCorridorGrownByTheMargin) {
  const std::vector<glm::dvec2> route = {
      {0, 0}, {400, 300}, {-200, 900}, {2000, 3000}, {2100, 3050}};
  const Corridor corridor(route, 150.0);
  const Region reach = corridor.reach(50.0);
  Region linear;
  linear.parts = reach.parts;                   // not indexed
  EXPECT_GT(reach.parts.size(), route.size());  // the long diagonal in pieces
  const auto distance_to_route = [&](glm::dvec2 p) {
    double best = 1e300;
    for (std::size_t i = 0; i + 1 < route.size(); ++i) {
      const glm::dvec2 a = route[i], d = route[i + 1] - a;
      const double t = std::clamp(glm::dot(p - a, d) / glm::dot(d, d), 0.0, 1.0);
      best = std::min(best, glm::length(p - (a + t * d)));
    }
    return best;
  };
  std::size_t inside = 0, beyond = 0, tested = 0;
  for (double y = -700.0; y < 3800.0; y += 23.0)
    for (double x = -900.0; x < 2900.0; x += 29.0) {
      const Bounds2 point{{x, y}, {x, y}};
      const bool in_reach = reach.overlaps(point);
      ASSERT_EQ(in_reach, linear.overlaps(point)) << x << "," << y;
      const double d = distance_to_route({x, y});
      if (d <= 200.0) {
        ++inside;
        EXPECT_TRUE(in_reach) << x << "," << y;
      } else if (in_reach) {
        ++beyond;
        EXPECT_LT(d, 200.0 * std::sqrt(2.0) * 1.6) << x << "," << y;  // a rectangle's corner
      }
      ++tested;
    }
  EXPECT_GT(inside, 1000u);
  EXPECT_LT(double(beyond), 0.6 * double(inside));
  // The extent without a route: its rectangle, grown.
  const Corridor extent(Bounds2{glm::dvec2(-100.0), glm::dvec2(100.0)});
  EXPECT_TRUE(extent.reach(50.0).overlaps(Bounds2{glm::dvec2(140.0), glm::dvec2(160.0)}));
  EXPECT_FALSE(extent.reach(50.0).overlaps(Bounds2{glm::dvec2(160.0), glm::dvec2(170.0)}));
}

TEST(Corridor, CutToCellsIsClippingToEachCell) {
  Polygon coast;
  for (int k = 0; k < 4000; ++k) {
    const double a = 2.0 * 3.14159265358979 * k / 4000.0;
    const double r = 1500.0 + 300.0 * std::sin(37.0 * a) + 90.0 * std::sin(211.0 * a);
    coast.outer.emplace_back(1700.0 + r * std::cos(a), 1250.0 + 0.8 * r * std::sin(a));
  }
  std::vector<double> xs, ys;
  for (int i = 0; i <= 7; ++i) xs.push_back(i * 500.0);
  for (int j = 0; j <= 5; ++j) ys.push_back(j * 500.0);
  const auto pieces = cut_to_cells(coast, xs, ys);
  std::map<std::pair<int, int>, double> by_cell;
  double total = 0.0;
  for (const CellPiece& p : pieces) {
    const Bounds2 b = ring_bounds(p.polygon.outer);
    EXPECT_GE(b.min.x, xs[p.i] - 1e-3);
    EXPECT_LE(b.max.x, xs[p.i + 1] + 1e-3);
    EXPECT_GE(b.min.y, ys[p.j] - 1e-3);
    EXPECT_LE(b.max.y, ys[p.j + 1] + 1e-3);
    by_cell[{p.i, p.j}] += polygon_area(p.polygon);
    total += polygon_area(p.polygon);
  }
  double in_grid = 0.0;  // the coast reaches past the grid: what lies on it
  for (const Polygon& q :
       Corridor(Bounds2{{xs.front(), ys.front()}, {xs.back(), ys.back()}}).clip(coast))
    in_grid += polygon_area(q);
  EXPECT_LT(in_grid, polygon_area(coast));
  EXPECT_NEAR(total, in_grid, 1e-4 * in_grid);
  std::size_t cells = 0;
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 7; ++i) {
      double direct = 0.0;
      for (const Polygon& q : Corridor(Bounds2{{xs[i], ys[j]}, {xs[i + 1], ys[j + 1]}}).clip(coast))
        direct += polygon_area(q);
      if (direct > 0.0) ++cells;
      EXPECT_NEAR((by_cell[{i, j}]), direct, 0.05 + 1e-6 * direct) << i << "," << j;
    }
  EXPECT_GT(cells, 25u);
  const auto east = cut_to_cells(coast, xs, ys, [](int i, int) { return i >= 5; });
  ASSERT_FALSE(east.empty());
  for (const CellPiece& p : east) EXPECT_GE(p.i, 5);
}

// Streets every 100 m, 4 each way: 3 x 3 blocks; the outer ring secondary, the rest residential.
std::vector<Street> grid_streets() {
  std::vector<Street> streets;
  for (int i = 0; i <= 3; ++i) {
    const double v = i * 100.0;
    const StreetClass cls = (i == 0 || i == 3) ? StreetClass::secondary : StreetClass::residential;
    streets.push_back(test::street("h" + std::to_string(i), {-20, v}, {320, v}, cls));
    streets.push_back(test::street("v" + std::to_string(i), {v, -20}, {v, 320}, cls));
  }
  return streets;
}

// A 3 x 3 grid of blocks; buildings in four of them. G1 keeps a cell per occupied block with
// the footprint-weighted mean height; G2 (major streets only: the outer ring is secondary)
// merges the inner blocks into one.
TEST(BlockCells, OneCellPerOccupiedBlockWithWeightedHeight) {
  const std::vector<Street> streets = grid_streets();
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

// The cells by block (their buildings and height, what the block decides): how many
// polygons, their area and their outline points.
struct CellsOfBlock {
  std::size_t polygons = 0;
  double area_m2 = 0.0;
  std::size_t points = 0;
};
std::map<std::pair<std::size_t, double>, CellsOfBlock> cells_by_block(
    const std::vector<BlockCell>& cells) {
  std::map<std::pair<std::size_t, double>, CellsOfBlock> out;
  for (const BlockCell& c : cells) {
    CellsOfBlock& b = out[{c.building_count, c.height_m}];
    ++b.polygons;
    b.area_m2 += polygon_area(c.polygon);
    b.points += c.polygon.outer.size();
  }
  return out;
}

// The same blocks (the same buildings at the same height, as many polygons), outlines within
// Clipper's millimetre rounding of the seams and the cleaning's choices near them (a point
// within kCellCleanM of a seam may go or stay): 1 % of a block's cells' area.
void expect_same_cells(const std::vector<BlockCell>& united,
                       const std::vector<BlockCell>& squared) {
  EXPECT_EQ(united.size(), squared.size());
  const auto a = cells_by_block(united), b = cells_by_block(squared);
  ASSERT_EQ(a.size(), b.size());
  double area_a = 0.0, area_b = 0.0;
  for (auto ia = a.begin(), ib = b.begin(); ia != a.end(); ++ia, ++ib) {
    ASSERT_EQ(ia->first.first, ib->first.first);
    ASSERT_NEAR(ia->first.second, ib->first.second, 1e-9);
    EXPECT_EQ(ia->second.polygons, ib->second.polygons) << ia->first.first << " buildings";
    EXPECT_NEAR(ia->second.area_m2, ib->second.area_m2, 1.0 + 1e-2 * ia->second.area_m2)
        << ia->first.first << " buildings";
    EXPECT_NEAR(double(ia->second.points), double(ib->second.points),
                2.0 + 0.05 * double(ia->second.points))
        << ia->first.first << " buildings";
    area_a += ia->second.area_m2;
    area_b += ib->second.area_m2;
  }
  EXPECT_NEAR(area_a, area_b, 1e-3 * area_a);
}

// Cells the same to the last bit: the same polygons in the same order, each point.
void expect_identical_cells(const std::vector<BlockCell>& a, const std::vector<BlockCell>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    SCOPED_TRACE("cell " + std::to_string(i));
    EXPECT_EQ(a[i].building_count, b[i].building_count);
    EXPECT_EQ(a[i].height_m, b[i].height_m);
    EXPECT_EQ(a[i].polygon.outer, b[i].polygon.outer);
    EXPECT_EQ(a[i].polygon.holes, b[i].polygon.holes);
  }
}

// The same cells to the last bit in any order (bands of another height close the blocks in
// another order).
void expect_identical_cell_sets(std::vector<BlockCell> a, std::vector<BlockCell> b) {
  const auto by_outline = [](const BlockCell& x, const BlockCell& y) {
    const auto key = [](const BlockCell& c) {
      return std::tuple(c.polygon.outer.front().x, c.polygon.outer.front().y, c.height_m,
                        c.polygon.outer.size(), c.building_count);
    };
    return key(x) < key(y);
  };
  ASSERT_EQ(a.size(), b.size());
  for (const BlockCell& c : a) ASSERT_FALSE(c.polygon.outer.empty());
  for (const BlockCell& c : b) ASSERT_FALSE(c.polygon.outer.empty());
  std::sort(a.begin(), a.end(), by_outline);
  std::sort(b.begin(), b.end(), by_outline);
  expect_identical_cells(a, b);
}

// Buildings over the 3 x 3 grid's blocks at odd places, some gaps, heights 5..13 m.
std::vector<Building> scattered_buildings() {
  std::vector<Building> buildings;
  for (int i = 0; i < 12; ++i)
    for (int j = 0; j < 12; ++j)
      if ((i * 7 + j * 3) % 5 != 0)
        buildings.push_back(test::box_building("b" + std::to_string(i * 12 + j), 8 + i * 25.3,
                                               9 + j * 24.7, 20 + i * 25.3, 19 + j * 24.7,
                                               5 + (i + j) % 9));
  return buildings;
}

// The network united square by square: blocks cut at the squares' borders come out whole
// again, the same cells as with one square over everything. Squares of 37 m cut the 3 x 3
// grid's blocks (and G2's one big block) many times over, at odd places.
TEST(BlockCells, SquaresGiveTheCellsOfOneUnitedNetwork) {
  const std::vector<Street> streets = grid_streets();
  const std::vector<Building> buildings = scattered_buildings();
  for (const bool major : {false, true}) {
    SCOPED_TRACE(major ? "G2" : "G1");
    const auto united = build_block_cells(streets, buildings, {}, major, 1, 1e6);
    ASSERT_FALSE(united.empty());
    expect_same_cells(united, build_block_cells(streets, buildings, {}, major, 2, 37.0));
    expect_same_cells(united, build_block_cells(streets, buildings, {}, major, 1, 150.0));
  }
}

// The same on a real city, with its sea: Monaco's cells in 1 km squares against one square.
TEST(BlockCells, SquaresGiveTheCellsOfOneUnitedNetworkInMonaco) {
  BERANN_REQUIRE_DATA(path, "osm/monaco_2023-11-21.osm.pbf");
  ImportReport report;
  auto imported = import_osm(path, LocalFrame({43.73, 7.42, 0.0}), report);
  ASSERT_TRUE(imported.ok()) << imported.error().message;
  const CityModel& m = imported->model;
  for (const bool major : {false, true}) {
    SCOPED_TRACE(major ? "G2" : "G1");
    const auto united = build_block_cells(m.streets, m.buildings, m.areas, major, 2, 1e6);
    ASSERT_GT(united.size(), major ? 20u : 200u);
    expect_same_cells(united, build_block_cells(m.streets, m.buildings, m.areas, major, 2));
    const auto squared = build_block_cells(m.streets, m.buildings, m.areas, major, 2, 230.0);
    expect_same_cells(united, squared);
    // In bands of one row (the default) as in one band over everything, bit for bit.
    expect_identical_cell_sets(
        squared, build_block_cells(m.streets, m.buildings, m.areas, major, 2, 230.0, 1000));
  }
}

// Band by band, the cells are the ones the whole extent at once gives, bit for bit, whatever
// the band: a block across bands is kept open until its last piece is in. Here a dead-end
// street splits the block in the lower rows, and its two arms join only above the street's
// end, two bands up; water crosses many squares and bands.
TEST(BlockCells, BandsGiveTheCellsOfTheWholeExtent) {
  std::vector<Street> streets = grid_streets();
  streets.push_back(test::street("dead end", {400, -200}, {400, 30}));
  std::vector<Building> buildings = scattered_buildings();
  buildings.push_back(test::box_building("west arm", 370, -150, 390, -130, 8));
  buildings.push_back(test::box_building("east arm", 410, -150, 430, -130, 12));
  buildings.push_back(test::box_building("above", 390, 60, 410, 80, 6));
  Area lake;
  lake.feature_class = FeatureClass::water;
  lake.polygon.outer = {{-30, -120}, {330, -110}, {340, -60}, {150, -40}, {-25, -70}};
  lake.polygon.holes.push_back({{100, -80}, {100, -70}, {120, -70}, {120, -80}});
  for (const bool major : {false, true}) {
    SCOPED_TRACE(major ? "G2" : "G1");
    const auto whole = build_block_cells(streets, buildings, {lake}, major, 2, 37.0, 1000);
    ASSERT_GT(whole.size(), major ? 1u : 9u);
    for (const int rows : {1, 2, 3}) {
      SCOPED_TRACE(std::to_string(rows) + " rows a band");
      expect_identical_cell_sets(
          whole, build_block_cells(streets, buildings, {lake}, major, 2, 37.0, rows));
    }
    // The dead end's block: both arms and the building above, joined two bands up.
    const auto arms = std::find_if(whole.begin(), whole.end(), [](const BlockCell& c) {
      return std::abs(c.height_m - (400.0 * 8 + 400.0 * 12 + 400.0 * 6) / 1200.0) < 1e-9;
    });
    ASSERT_NE(arms, whole.end());
    EXPECT_EQ(arms->building_count, 3u);
  }
  const BlockCellSets sets = build_block_cell_sets(streets, buildings, {lake}, 1, 37.0, 1);
  expect_identical_cells(build_block_cells(streets, buildings, {lake}, false, 1, 37.0), sets.g1);
  expect_identical_cells(build_block_cells(streets, buildings, {lake}, true, 1, 37.0), sets.g2);
}

// The cells fed band by band from each band's own extract, as a plan importing region by
// region would, are bit for bit those of the whole import: each band's streets, water and
// buildings from the import of its rows and a halo, the buildings keyed by their ordinals.
// Handed to a sink, they come in that order as the bands close their blocks: most of them
// before the last band, not all at the end; a sink's error ends its band.
TEST(BlockCellBands, FromEachBandsExtractTheCellsOfTheWholeImport) {
  BERANN_REQUIRE_DATA(path, "osm/monaco_2016-03-05.osm.pbf");
  const std::string dir = test::fresh_temp_dir("block_cell_bands");
  const LocalFrame frame(GeoPoint{43.735, 7.42, 0.0});
  const auto whole = test::import_recording_relations(path, frame);
  ASSERT_TRUE(whole);
  const CityModel& m = whole->model;
  constexpr double kSquareM = 400.0;
  const BlockCellSets expected =
      build_block_cell_sets(m.streets, m.buildings, m.areas, 2, kSquareM);
  ASSERT_GT(expected.g1.size(), 200u);
  std::vector<std::vector<BlockCell>> cells(2);
  BlockCellBands bands(block_cell_extent(m.buildings), 2, kSquareM, kBlockBandRows, {false, true},
                       [&cells](std::size_t level, BlockCell&& c) {
                         cells.at(level).push_back(std::move(c));
                         return ok_status();
                       });
  ASSERT_GE(bands.bands(), 5u);
  std::size_t g1_before_last = 0;
  std::vector<OsmExtract> extracts(bands.bands());
  for (std::size_t k = 0; k < extracts.size(); ++k) {
    const Bounds2 rows = bands.rows(k);
    extracts[k].region.parts.push_back(
        Bounds2{rows.min - glm::dvec2(kImportHaloM), rows.max + glm::dvec2(kImportHaloM)});
    extracts[k].path = dir + "/band_" + std::to_string(k) + ".osm.pbf";
  }
  ASSERT_TRUE(write_osm_extracts(path, frame, whole->relations, extracts, {}).ok());
  // Band 1 before band 0 is refused, naming both.
  const Status early = bands.add(1, {}, {}, {});
  ASSERT_FALSE(early.ok());
  EXPECT_NE(early.error().message.find("band 1 given, band 0"), std::string::npos);
  for (std::size_t k = 0; k < extracts.size(); ++k) {
    SCOPED_TRACE(extracts[k].path);
    ImportReport band_report;
    OsmImportOptions options;
    options.regions = {extracts[k].region};
    options.locations_on_ways = true;
    auto band = import_osm(extracts[k].path, frame, band_report, options);
    ASSERT_TRUE(band.ok()) << band.error().message;
    const CityModel& b = band->model;
    ASSERT_LT(b.buildings.size(), m.buildings.size());
    std::vector<const Street*> streets;
    for (const Street& s : b.streets) streets.push_back(&s);
    std::vector<const Area*> areas;
    for (const Area& a : b.areas) areas.push_back(&a);
    std::vector<BlockCellBuilding> buildings;
    for (const Building& one : b.buildings) buildings.push_back({one.ordinal, &one});
    if (k + 1 == extracts.size()) g1_before_last = cells[0].size();
    const Status added = bands.add(k, streets, areas, buildings);
    ASSERT_TRUE(added.ok()) << added.error().message;
  }
  for (const auto& kept : bands.cells()) EXPECT_TRUE(kept.empty()) << "every cell handed on";
  expect_identical_cells(expected.g1, cells[0]);
  expect_identical_cells(expected.g2, cells[1]);
  // 43 %: the last band closes the network's outside, which reaches every band.
  EXPECT_GT(g1_before_last, expected.g1.size() / 3) << "handed on as their blocks close";

  // A sink that fails: the band's error, the band not given again.
  BlockCellBands failing(block_cell_extent(m.buildings), 2, 1e6, kBlockBandRows, {false},
                         [](std::size_t, BlockCell&&) { return Status{Error{"disk full"}}; });
  ASSERT_EQ(failing.bands(), 1u);
  std::vector<const Street*> all_streets;
  for (const Street& x : m.streets) all_streets.push_back(&x);
  std::vector<BlockCellBuilding> all_buildings;
  for (const Building& one : m.buildings) all_buildings.push_back({one.ordinal, &one});
  const Status failed = failing.add(0, all_streets, {}, all_buildings);
  ASSERT_FALSE(failed.ok());
  EXPECT_EQ(failed.error().message, "disk full");
  EXPECT_FALSE(failing.add(0, all_streets, {}, all_buildings).ok());
}

// A block taller than kBlockMaxSpanM is closed at the top of the band that reaches it: here a
// row of buildings 9.5 km long with no street, 10 m tall below 7,995 m (the top of the eighth
// band of 1 km squares) and 30 m above, gives cells of 10 m and 30 m; in one band over the
// whole extent (where nothing stays open) it is one block at their mean height.
TEST(BlockCells, ABlockTallerThanTheSpanIsCutAtABandsTop) {
  std::vector<Building> buildings;
  for (int i = 0; i < 95; ++i)
    buildings.push_back(test::box_building("b" + std::to_string(i), 0, 100.0 * i, 10,
                                           100.0 * i + 10, i < 80 ? 10.0 : 30.0));
  const auto cut = build_block_cells({}, buildings, {}, false, 2);
  ASSERT_EQ(cut.size(), 95u);
  for (const BlockCell& c : cut) {
    const double y = polygon_centroid(c.polygon).y;
    EXPECT_EQ(c.building_count, y < 7995.0 ? 80u : 15u) << y;
    EXPECT_DOUBLE_EQ(c.height_m, y < 7995.0 ? 10.0 : 30.0) << y;
  }
  const auto whole = build_block_cells({}, buildings, {}, false, 2, kBlockSquareM, 1000);
  ASSERT_EQ(whole.size(), 95u);
  for (const BlockCell& c : whole) {
    EXPECT_EQ(c.building_count, 95u);
    EXPECT_NEAR(c.height_m, (80 * 10.0 + 15 * 30.0) / 95.0, 1e-9);
  }
  // A block cut so and begun again joins, above, a block open since below the cut: the two
  // count from the older one's rows. Here the east block, walled off by a street from 2.5 km
  // to 9.5 km, joins the west one (cut at 8 km) at 9.5 km: cut there, 8 km up from its
  // bottom, not 8 km up from the west block's cut.
  std::vector<Building> two;
  for (int i = 0; i < 120; ++i) {
    two.push_back(test::box_building("w" + std::to_string(i), 240, 100.0 * i, 250, 100.0 * i + 10,
                                     5.0 + i % 7));
    if (i >= 26)
      two.push_back(test::box_building("e" + std::to_string(i), 1000, 100.0 * i, 1010,
                                       100.0 * i + 10, 6.0 + i % 5));
  }
  const std::vector<Street> wall{test::street("south wall", {2000.0, 2500.0}, {500.0, 2500.0}),
                                 test::street("west wall", {500.0, 2500.0}, {500.0, 9500.0})};
  std::map<std::pair<std::size_t, double>, std::pair<double, double>> spans;  // per block
  for (const BlockCell& c : build_block_cells(wall, two, {}, false, 2)) {
    const double y = polygon_centroid(c.polygon).y;
    auto [it, fresh] = spans.try_emplace({c.building_count, c.height_m}, y, y);
    it->second.first = std::min(it->second.first, y);
    it->second.second = std::max(it->second.second, y);
  }
  EXPECT_EQ(spans.size(), 3u);  // west to 8 km; east and west to 10 km; west above
  for (const auto& [block, span] : spans)
    EXPECT_LT(span.second - span.first, kBlockMaxSpanM)
        << block.first << " buildings from " << span.first << " to " << span.second << " m";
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
