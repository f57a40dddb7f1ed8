#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <set>

#include <berann/core/file_io.hpp>
#include <berann/scene/scene_pack.hpp>
#include "bake/bake_pipeline.hpp"
#include "bake/synth/synth_city.hpp"
#include "bake_test_support.hpp"
#include "support/test_data.hpp"

namespace berann::bake {
namespace {

TEST(SynthCity, SameOptionsSameBytes) {
  const std::string a = test::fresh_temp_dir("synth_a");
  const std::string b = test::fresh_temp_dir("synth_b");
  auto fa = write_synth_city(a);
  auto fb = write_synth_city(b);
  ASSERT_TRUE(fa.ok() && fb.ok());
  for (const char* name : {"/city.osm", "/route.gpx", "/N43E006.hgt"}) {
    EXPECT_EQ(*read_binary_file(a + name), *read_binary_file(b + name)) << name;
  }
  EXPECT_GE(fa->buildings, 2000u);
  EXPECT_LE(fa->buildings, 4000u);
  EXPECT_EQ(std::filesystem::file_size(fa->dem_path), 1201u * 1201u * 2u);
  SynthOptions other;
  other.seed = 2;
  auto fc = write_synth_city(test::fresh_temp_dir("synth_c"), other);
  ASSERT_TRUE(fc.ok());
  EXPECT_NE(*read_binary_file(fa->osm_path), *read_binary_file(fc->osm_path));
}

// The default scene end to end: synthetic sources -> berann-bake's pipeline -> pack -> loader.
TEST(SynthCity, BakesIntoAPackWithEveryKindOfFeature) {
  const std::string src = test::fresh_temp_dir("synth_src");
  auto files = write_synth_city(src);
  ASSERT_TRUE(files.ok());
  BakeInputs in;
  in.osm_path = files->osm_path;
  in.route_path = files->route_path;
  in.corridor_m = 2000.0;
  in.preset_paths = shipped_preset_paths(test::source_dir());
  in.out_dir = test::fresh_temp_dir("synth_pack");
  auto baked = bake(in);
  ASSERT_TRUE(baked.ok()) << baked.error().message;
  EXPECT_GT(baked->tessellation.adaptive_vertices, baked->tessellation.base_vertices);
  EXPECT_LT(baked->tessellation.adaptive_vertices, baked->tessellation.uniform_per_shape_vertices);
  EXPECT_LT(baked->tessellation.uniform_per_shape_vertices,
            baked->tessellation.uniform_vertices(baked->uniform_pieces));

  LoadReport report;
  auto scene = load_scene_pack(in.out_dir, report);
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  EXPECT_EQ(report.tiles_failed, 0u);
  std::map<FeatureClass, int> per_class;
  std::set<std::string> kinds;
  for (const auto& f : scene->features) {
    ++per_class[f.feature_class];
    kinds.insert(std::string(scene->kind(f)));
  }
  EXPECT_EQ(
      per_class[FeatureClass::building],
      static_cast<int>(files->buildings) +
          static_cast<int>(baked->report.get("loa:G1:cells") + baked->report.get("loa:G2:cells")));
  EXPECT_GT(per_class[FeatureClass::street], 40);
  EXPECT_GE(per_class[FeatureClass::water], 3);  // river area, river line, pond
  EXPECT_GE(per_class[FeatureClass::green], 3);  // park, wood, grass
  EXPECT_GE(per_class[FeatureClass::landmark], 1);
  EXPECT_TRUE(kinds.count("primary:bridge")) << "the arterial crosses the river on a bridge";
  EXPECT_TRUE(kinds.count("place_of_worship"));
  EXPECT_TRUE(kinds.count("wood:broadleaved")) << "green kinds carry their leaf type";
  std::set<std::string> layers;
  for (const auto& t : scene->tiles) layers.insert(t.layer);
  EXPECT_EQ(layers, (std::set<std::string>{"base", "G0", "G1", "G2"}));
  EXPECT_FALSE(scene->labels.empty());
  EXPECT_FALSE(scene->atlas.glyphs.empty());
}

// Without a route, --extent-m keeps a square around the origin (the OSM extent's centre).
TEST(SynthCity, ExtentKeepsASquareAroundTheOrigin) {
  auto files = write_synth_city(test::fresh_temp_dir("synth_extent_src"));
  ASSERT_TRUE(files.ok());
  BakeInputs in;
  in.osm_path = files->osm_path;
  in.extent_m = 400.0;
  in.no_loa = true;
  in.no_labels = true;
  in.preset_paths = shipped_preset_paths(test::source_dir());
  in.out_dir = test::fresh_temp_dir("synth_extent_pack");
  auto baked = bake(in);
  ASSERT_TRUE(baked.ok()) << baked.error().message;
  EXPECT_GT(baked->report.get("corridor:dropped:building"), 1000u);
  LoadReport report;
  auto scene = load_scene_pack(in.out_dir, report, {.source_ids = true});  // for messages
  ASSERT_TRUE(scene.ok());
  std::size_t buildings = 0;
  for (const auto& f : scene->features) {
    if (f.feature_class != FeatureClass::building) continue;
    ++buildings;
    EXPECT_LE(std::abs(f.centroid_enu.x), 400.0) << scene->source_id(f);
    EXPECT_LE(std::abs(f.centroid_enu.y), 400.0) << scene->source_id(f);
  }
  EXPECT_GT(buildings, 100u);
  EXPECT_LT(buildings, files->buildings / 2);
}

// With a DEM the pack carries the far ground: every base cell again as "base_far", its terrain
// on every third fine grid point (within G1's edge budget, drawn from where G1 may start),
// the cell covering the same ground as its fine tile, with a skirt along its border.
TEST(SynthCity, FarGroundIsTheTerrainOnEveryThirdGridPointOverTheSameCells) {
  auto files = write_synth_city(test::fresh_temp_dir("synth_far_src"));
  ASSERT_TRUE(files.ok());
  BakeInputs in;
  in.osm_path = files->osm_path;
  in.dem_path = files->dem_path;
  in.extent_m = 600.0;
  in.no_labels = true;
  in.preset_paths = shipped_preset_paths(test::source_dir());
  in.out_dir = test::fresh_temp_dir("synth_far_pack");
  auto baked = bake(in);
  ASSERT_TRUE(baked.ok()) << baked.error().message;
  const auto g1 = std::find_if(baked->budget.loa_edges.begin(), baked->budget.loa_edges.end(),
                               [](const auto& e) { return e.loa == "G1"; });
  ASSERT_NE(g1, baked->budget.loa_edges.end());
  EXPECT_EQ(baked->far_base.drawn_from_m, g1->nearest_m);
  const double fine_m = baked->far_base.terrain_spacing_m / 3.0;
  EXPECT_LE(fine_m, baked->budget.max_edge_m);
  EXPECT_GT(fine_m, 0.95 * baked->budget.max_edge_m);
  EXPECT_LE(baked->far_base.terrain_spacing_m, g1->max_edge_m);
  EXPECT_GT(baked->far_base.skirt_m, 0.0);

  LoadReport report;
  auto scene = load_scene_pack(in.out_dir, report);
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  EXPECT_EQ(scene->far_base_from_m, g1->nearest_m);
  // Per cell: the terrain's ground area (skirts are vertical: none) and triangles.
  struct Cell {
    double area[2] = {0.0, 0.0};
    std::size_t triangles[2] = {0, 0};
  };
  std::map<std::pair<long, long>, Cell> cells;
  std::map<std::pair<long, long>, float> fine_points;  // grid point (5 cm) -> height
  const auto key = [](glm::dvec3 p) {
    return std::pair{std::lround(p.x * 20), std::lround(p.y * 20)};
  };
  for (const SceneTile& t : scene->tiles) {
    if (!is_base_layer(t.layer)) continue;
    const int far = t.layer == kFarBaseLayer;
    Cell& c = cells[{std::lround(t.mesh.origin_enu.x), std::lround(t.mesh.origin_enu.y)}];
    for (std::size_t i = 0; i + 2 < t.mesh.indices.size(); i += 3) {
      const MeshVertex* v[3];
      for (int k = 0; k < 3; ++k) v[k] = &t.mesh.vertices[t.mesh.indices[i + k]];
      if (v[0]->feature_class != std::uint8_t(FeatureClass::terrain)) continue;
      const glm::dvec3 a(v[1]->position - v[0]->position), b(v[2]->position - v[0]->position);
      c.area[far] += 0.5 * (a.x * b.y - a.y * b.x);
      ++c.triangles[far];
    }
    if (!far)
      for (const MeshVertex& v : t.mesh.vertices)
        if (v.feature_class == std::uint8_t(FeatureClass::terrain))
          fine_points[key(t.mesh.origin_enu + glm::dvec3(v.position))] = v.position.z;
  }
  std::size_t interior = 0;
  for (const auto& [at, c] : cells) {
    EXPECT_GT(c.triangles[1], 0u) << at.first << ", " << at.second;
    EXPECT_LT(c.triangles[1], c.triangles[0]) << at.first << ", " << at.second;
    // The cells inside the grid (not its outer edge, where the fine points past the last
    // whole far cell are the fine tile's alone) cover the same ground: the same triangles
    // along the tile borders, whole far ones inside.
    const bool inner = std::abs(at.first + 250.0) < 300.0 && std::abs(at.second + 250.0) < 300.0;
    if (!inner) continue;
    ++interior;
    EXPECT_NEAR(c.area[1], c.area[0], 1e-4 * c.area[0]) << at.first << ", " << at.second;
    EXPECT_LT(c.triangles[1], c.triangles[0] / 3) << at.first << ", " << at.second;
  }
  EXPECT_GT(interior, 0u);
  // Every far grid point is a fine one (its skirt's foot below it).
  std::size_t far_points = 0, exact = 0;
  for (const SceneTile& t : scene->tiles) {
    if (t.layer != kFarBaseLayer) continue;
    const double tolerance = 2.0 * t.position_error_m + 1e-3;
    for (const MeshVertex& v : t.mesh.vertices) {
      if (v.feature_class != std::uint8_t(FeatureClass::terrain)) continue;
      // The fine point within the quantization of both tiles (the buckets around it).
      const auto [kx, ky] = key(t.mesh.origin_enu + glm::dvec3(v.position));
      std::optional<float> fine;
      for (long dx = -1; dx <= 1 && !fine; ++dx)
        for (long dy = -1; dy <= 1 && !fine; ++dy)
          if (const auto it = fine_points.find({kx + dx, ky + dy}); it != fine_points.end())
            fine = it->second;
      ASSERT_TRUE(fine.has_value()) << v.position.x << ", " << v.position.y;
      // On the far mesh (its own points at the fine heights, the points between them on its
      // triangles, within the skirt of the fine ones), or the skirt's foot below that.
      const double dz = double(*fine) - double(v.position.z);
      EXPECT_LE(std::abs(dz), 2.0 * baked->far_base.skirt_m + tolerance);
      exact += std::abs(dz) < tolerance;
      ++far_points;
    }
  }
  EXPECT_GT(far_points, 100u);
  EXPECT_GT(exact, far_points / 4) << "the far grid's own points keep the fine heights";
  // --no-far-base: the pack as before.
  in.no_far_base = true;
  in.out_dir = test::fresh_temp_dir("synth_no_far_pack");
  ASSERT_TRUE(bake(in).ok());
  auto plain = load_scene_index(in.out_dir);
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(plain->far_base_from_m, 0.0);
  for (const SceneTile& t : plain->tiles) EXPECT_NE(t.layer, kFarBaseLayer);
}

}  // namespace
}  // namespace berann::bake

namespace berann::bake {
namespace {

// A target beyond what the generator holds in memory is refused with the limit named, before
// anything is written.
TEST(SynthCity, MoreBuildingsThanItHoldsIsAClearError) {
  SynthOptions options;
  options.target_buildings = kMaxSynthBuildings + 1;
  const std::string dir = test::fresh_temp_dir("synth_too_many") + "/out";
  auto files = write_synth_city(dir, options);
  ASSERT_FALSE(files.ok());
  EXPECT_NE(files.error().message.find("is more than a synthetic city holds (2000000"),
            std::string::npos)
      << files.error().message;
  EXPECT_FALSE(std::filesystem::exists(dir));
}

}  // namespace
}  // namespace berann::bake
