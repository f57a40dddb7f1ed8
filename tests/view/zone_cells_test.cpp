// Relevance over the stylization zones: buildings of the first LoA map to the cell of each
// coarser LoA whose roof holds their centroid; a relevant building or cell opens its cells
// (hidden, their buildings shown in every zone); uncovered buildings are always shown;
// landmarks are never overridden; tiles holding overridden features are flagged.
#include <gtest/gtest.h>

#include <vector>

#include <berann/view/zone_cells.hpp>

namespace berann {
namespace {

// A flat square roof (two up-facing triangles) of side `size` at (x, y) for feature `id`.
void add_roof(Mesh& m, std::uint32_t id, float x, float y, float size) {
  const auto first = static_cast<std::uint32_t>(m.vertices.size());
  for (int k = 0; k < 4; ++k) {
    MeshVertex v;
    v.position = {x + ((k & 1) ? size : 0.0f), y + ((k & 2) ? size : 0.0f), 10.0f};
    v.normal = {0.0f, 0.0f, 1.0f};
    v.feature_id = id;
    v.feature_class = static_cast<std::uint8_t>(FeatureClass::building);
    m.vertices.push_back(v);
  }
  for (std::uint32_t i : {0u, 1u, 3u, 0u, 3u, 2u}) m.indices.push_back(first + i);
}

struct Fixture {
  Scene scene;
  std::vector<int> tile_loa = {0, 1};
  Fixture() {
    scene.bounds_enu = {{-50, -50, 0}, {250, 250, 50}};
    scene.features.resize(6);
    for (std::uint32_t i = 0; i < 6; ++i) {
      scene.features[i].id = i;
      scene.features[i].feature_class = i == 0 ? FeatureClass::none : FeatureClass::building;
    }
    scene.features[5].landmark = true;
    const glm::dvec2 centre[6] = {{0, 0}, {15, 15}, {65, 65}, {50, 50}, {205, 205}, {35, 80}};
    for (int i = 1; i < 6; ++i) scene.features[i].centroid_enu = glm::vec3(centre[i], 0.0);
    SceneTile g0, g1;
    g0.layer = "G0";
    g1.layer = "G1";
    g0.loaded = g1.loaded = true;
    add_roof(g0.mesh, 1, 10, 10, 10);
    add_roof(g0.mesh, 2, 60, 60, 10);
    add_roof(g0.mesh, 4, 200, 200, 10);
    add_roof(g0.mesh, 5, 30, 75, 10);
    add_roof(g1.mesh, 3, 0, 0, 100);  // the block holding buildings 1 and 2
    add_roof(g1.mesh, 5, 30, 75, 10);
    scene.tiles = {g0, g1};
  }
};

TEST(ZoneCells, BuildingsMapToTheCellHoldingTheirCentroid) {
  Fixture f;
  ZoneCells cells;
  cells.build(f.scene, f.tile_loa, 2);
  EXPECT_EQ(cells.cell_of(1, 1), 3u);
  EXPECT_EQ(cells.cell_of(1, 2), 3u);
  EXPECT_EQ(cells.cell_of(1, 4), 0u);  // outside every cell
  EXPECT_EQ(cells.cell_of(1, 5), 0u);  // a landmark: kept as it is in every LoA
  EXPECT_EQ(cells.uncovered(), 1u);
}

TEST(ZoneCells, RelevanceOpensCellsAndFlagsTheirTiles) {
  Fixture f;
  ZoneCells cells;
  cells.build(f.scene, f.tile_loa, 2);
  std::vector<FeatureAppearance> app(6);
  std::vector<FeatureStyle> styles(6);
  std::vector<std::uint8_t> forced(2, 7);
  cells.apply(app, 0.9f, styles, forced);  // nothing relevant: only the uncovered one shown
  EXPECT_EQ(styles[1].zone, ZoneOverride::none);
  EXPECT_EQ(styles[3].zone, ZoneOverride::none);
  EXPECT_EQ(styles[4].zone, ZoneOverride::shown);
  EXPECT_EQ(styles[5].zone, ZoneOverride::none);
  EXPECT_EQ(forced, (std::vector<std::uint8_t>{1, 0}));

  app[2].relevance = 0.95f;  // one building by the route opens its block
  app[5].relevance = 1.0f;   // landmarks are never overridden
  cells.apply(app, 0.9f, styles, forced);
  EXPECT_EQ(styles[1].zone, ZoneOverride::shown);
  EXPECT_EQ(styles[2].zone, ZoneOverride::shown);
  EXPECT_EQ(styles[3].zone, ZoneOverride::hidden);
  EXPECT_EQ(styles[5].zone, ZoneOverride::none);
  EXPECT_EQ(forced, (std::vector<std::uint8_t>{1, 1}));

  app[2].relevance = 0.0f;
  app[3].relevance = 0.9f;  // the cell itself relevant: the same
  cells.apply(app, 0.9f, styles, forced);
  EXPECT_EQ(styles[1].zone, ZoneOverride::shown);
  EXPECT_EQ(styles[3].zone, ZoneOverride::hidden);
  app[3].relevance = 0.5f;  // and closed again when it no longer is
  cells.apply(app, 0.9f, styles, forced);
  EXPECT_EQ(styles[1].zone, ZoneOverride::none);
  EXPECT_EQ(styles[3].zone, ZoneOverride::none);
}

// Short spans (a scene larger than the relevance values, or no style yet) change nothing
// beyond them and never read past them.
TEST(ZoneCells, ShortSpansAreSafe) {
  Fixture f;
  ZoneCells cells;
  cells.build(f.scene, f.tile_loa, 2);
  std::vector<FeatureStyle> styles(2);
  std::vector<std::uint8_t> forced(1, 0);
  cells.apply({}, 0.9f, styles, forced);
  EXPECT_EQ(styles[1].zone, ZoneOverride::none);
  ZoneCells empty;
  empty.build(Scene{}, {}, 0);
  empty.apply({}, 0.9f, styles, forced);
  EXPECT_EQ(empty.uncovered(), 0u);
}

}  // namespace
}  // namespace berann
