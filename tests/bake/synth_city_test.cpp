#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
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
    kinds.insert(std::string(f.kind));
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
  auto scene = load_scene_pack(in.out_dir, report);
  ASSERT_TRUE(scene.ok());
  std::size_t buildings = 0;
  for (const auto& f : scene->features) {
    if (f.feature_class != FeatureClass::building) continue;
    ++buildings;
    EXPECT_LE(std::abs(f.centroid_enu.x), 400.0) << f.source_id;
    EXPECT_LE(std::abs(f.centroid_enu.y), 400.0) << f.source_id;
  }
  EXPECT_GT(buildings, 100u);
  EXPECT_LT(buildings, files->buildings / 2);
}

}  // namespace
}  // namespace berann::bake
