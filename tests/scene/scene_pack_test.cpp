#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include <glm/geometric.hpp>

#include "../bake/bake_test_support.hpp"
#include "bake/pack/pack_writer.hpp"
#include "bake/scene/scene_builder.hpp"
#include "core/file_io.hpp"
#include "scene/scene_pack.hpp"

namespace berann {
namespace {

using bake::BakedScene;

// A small city: buildings in two tiles, a street, a park.
BakedScene small_scene() {
  bake::CityModel model;
  model.buildings.push_back(test::box_building("osm:way/1", 0, 0, 20, 15, 12));
  model.buildings.push_back(test::box_building("osm:way/2", 30, 0, 50, 40, 30));
  model.buildings.push_back(test::box_building("osm:way/3", 610, 420, 640, 450, 8));
  model.buildings[1].landmark = true;
  model.streets.push_back(test::street("Rue A", {-10, -10}, {700, -10}));
  bake::Area park;
  park.source_id = "osm:way/9";
  park.kind = "park";
  park.polygon.outer = test::rectangle(100, 100, 300, 250);
  model.areas.push_back(park);
  bake::SceneBuildOptions options;
  options.max_edge_m = 15.0;
  bake::ImportReport report;
  auto scene = bake::build_scene(model, options, report);
  BERANN_CHECK(scene.ok(), "small scene builds");
  return std::move(scene).value();
}

std::string write_pack(const BakedScene& scene, const std::string& name,
                       double tolerance_m = 0.02) {
  const std::string dir = test::fresh_temp_dir(name);
  bake::PackOptions options;
  options.tolerance_m = tolerance_m;
  auto summary = bake::write_scene_pack(scene, {43.7, 7.4, 0.0}, GlyphAtlas{}, dir, options);
  BERANN_CHECK(summary.ok(), "pack writes");
  return dir;
}

TEST(ScenePack, RoundTripKeepsPositionsWithinTheQuantizationBoundAndIds) {
  const BakedScene baked = small_scene();
  const std::string dir = write_pack(baked, "roundtrip");
  LoadReport report;
  auto scene = load_scene_pack(dir, report);
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  EXPECT_EQ(report.tiles_failed, 0u);
  ASSERT_EQ(scene->tiles.size(), baked.tiles.size());
  ASSERT_EQ(scene->features.size(), baked.features.size());
  for (std::size_t i = 1; i < baked.features.size(); ++i) {
    EXPECT_EQ(scene->features[i].id, i);
    EXPECT_EQ(scene->features[i].feature_class, baked.features[i].feature_class);
    EXPECT_EQ(scene->features[i].source_id, baked.features[i].source_id);
    EXPECT_EQ(scene->features[i].landmark, baked.features[i].landmark);
  }
  // Draco may reorder vertices: match each decoded vertex to the nearest original vertex of
  // the same feature and tile; the distance must stay within the tile's quantization bound.
  for (std::size_t t = 0; t < baked.tiles.size(); ++t) {
    const Mesh& original = baked.tiles[t].mesh;
    const SceneTile& tile = scene->tiles[t];
    ASSERT_TRUE(tile.loaded) << tile.file;
    EXPECT_EQ(tile.layer, baked.tiles[t].layer);
    EXPECT_EQ(tile.mesh.indices.size(), original.indices.size());
    EXPECT_GT(tile.position_error_m, 0.0);
    EXPECT_LE(tile.position_error_m, 0.01);
    std::map<std::uint32_t, std::vector<glm::vec3>> by_feature;
    for (const auto& v : original.vertices) by_feature[v.feature_id].push_back(v.position);
    std::set<std::uint32_t> decoded_ids;
    for (const auto& v : tile.mesh.vertices) {
      decoded_ids.insert(v.feature_id);
      double best = 1e300;
      for (const auto& p : by_feature[v.feature_id]) {
        best = std::min(best, static_cast<double>(glm::length(p - v.position)));
      }
      ASSERT_LE(best, std::sqrt(3.0) * tile.position_error_m + 1e-5) << tile.file;
      EXPECT_EQ(v.feature_class,
                static_cast<std::uint8_t>(scene->features[v.feature_id].feature_class));
    }
    // The class parameter: height above the base on buildings, -1 / +1 across streets.
    ASSERT_EQ(tile.class_params.size(), tile.mesh.vertices.size()) << tile.file;
    for (std::size_t i = 0; i < tile.mesh.vertices.size(); ++i) {
      const auto& v = tile.mesh.vertices[i];
      const float param = tile.class_params[i];
      if (v.feature_class == static_cast<std::uint8_t>(FeatureClass::building)) {
        const float height = static_cast<float>(scene->features[v.feature_id].height_m);
        EXPECT_GE(param, -1e-4f);
        EXPECT_LE(param, height + 0.05f);
        // 10-bit quantization over the tile's range (up to 30 m here).
        EXPECT_NEAR(param, v.position.z, 0.05f) << "buildings stand at z = 0 here";
      } else if (v.feature_class == static_cast<std::uint8_t>(FeatureClass::street)) {
        EXPECT_EQ(std::abs(param), 1.0f);
      }
    }
    std::set<std::uint32_t> original_ids;
    for (const auto& [id, points] : by_feature) original_ids.insert(id);
    EXPECT_EQ(decoded_ids, original_ids);
  }
  EXPECT_EQ(scene->loas.size(), 3u);
}

TEST(ScenePack, QuantizationBitsFollowTheTolerance) {
  EXPECT_EQ(bake::position_bits_for(500.0, 0.02), 15);  // 500 / 32767 = 0.0153 m
  EXPECT_EQ(bake::position_bits_for(500.0, 1.0), 9);
  EXPECT_LE(bake::position_error_m(500.0, 15), 0.01);
  EXPECT_LT(bake::position_bits_for(500.0, 0.1), bake::position_bits_for(500.0, 0.01));
}

// A broken tile is an error naming its file; the other tiles still load.
TEST(ScenePack, BrokenTilesAreReportedAndTheRestLoads) {
  struct Case {
    const char* name;
    void (*damage)(const std::string& path);
    const char* message;
  };
  const Case cases[] = {
      {"missing", [](const std::string& p) { std::filesystem::remove(p); }, "cannot open"},
      {"truncated",
       [](const std::string& p) {
         std::filesystem::resize_file(p, std::filesystem::file_size(p) / 2);
       },
       "truncated or altered tile"},
      {"garbage",
       [](const std::string& p) {
         std::vector<char> junk(std::filesystem::file_size(p), '\x5a');
         std::ofstream(p, std::ios::binary)
             .write(junk.data(), static_cast<std::streamsize>(junk.size()));
       },
       "not a valid Draco mesh"},
  };
  const BakedScene baked = small_scene();
  for (const Case& c : cases) {
    const std::string dir = write_pack(baked, std::string("broken_") + c.name);
    LoadReport first;
    auto intact = load_scene_pack(dir, first);
    ASSERT_TRUE(intact.ok());
    const std::string victim = intact->tiles[0].file;
    c.damage(dir + "/" + victim);
    LoadReport report;
    auto scene = load_scene_pack(dir, report);
    ASSERT_TRUE(scene.ok()) << c.name << ": " << scene.error().message;
    EXPECT_EQ(report.tiles_failed, 1u) << c.name;
    EXPECT_EQ(report.tiles_loaded, baked.tiles.size() - 1) << c.name;
    ASSERT_EQ(report.errors.size(), 1u);
    EXPECT_NE(report.errors[0].find(victim), std::string::npos) << report.errors[0];
    EXPECT_NE(report.errors[0].find(c.message), std::string::npos)
        << c.name << ": " << report.errors[0];
    EXPECT_FALSE(scene->tiles[0].loaded);
    EXPECT_TRUE(scene->tiles[1].loaded);
  }
}

// scene.json problems are the Result's error, naming the file and the field.
TEST(ScenePack, InvalidSceneJsonIsAnErrorNamingTheField) {
  struct Case {
    const char* name;
    const char* from;
    const char* to;
    const char* message;
  };
  const Case cases[] = {
      {"version", "\"version\":1", "\"version\":7",
       "scene.json: version: this runtime reads version 1"},
      {"bounds", "\"bounds_enu\":{\"max\":[", "\"bounds_enu\":{\"max\":[-1e9,",
       "bounds_enu: min is above max"},
      {"class", "\"classes\":[\"", "\"classes\":[\"volcano\",\"",
       "features.classes[0]: unknown feature class \"volcano\""},
      {"count", "\"count\":", "\"count\":1", "values, expected"},
      {"label", "\"feature\":", "\"feature\":9999", "labels[0].feature: no such feature id 9999"},
      {"json", "{", "{{", "scene.json: not valid JSON"},
  };
  const BakedScene baked = small_scene();
  const std::string dir = write_pack(baked, "bad_json");
  const std::string json = *read_text_file(dir + "/scene.json");
  for (const Case& c : cases) {
    std::string edited = json;
    const auto at = edited.find(c.from);
    ASSERT_NE(at, std::string::npos) << c.name;
    edited.replace(at, std::string(c.from).size(), c.to);
    if (std::string(c.name) == "bounds") {
      // drop the now four-element max array's last number to keep three
      const auto close = edited.find(']', at);
      const auto comma = edited.rfind(',', close);
      edited.erase(comma, close - comma);
    }
    ASSERT_TRUE(write_text_file(dir + "/scene.json", edited).ok());
    LoadReport report;
    auto scene = load_scene_pack(dir, report);
    ASSERT_FALSE(scene.ok()) << c.name;
    EXPECT_NE(scene.error().message.find(c.message), std::string::npos)
        << c.name << ": " << scene.error().message;
  }
  LoadReport report;
  auto missing = load_scene_pack(dir + "/nothing_here", report);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("nothing_here/scene.json"), std::string::npos);
}

}  // namespace
}  // namespace berann
