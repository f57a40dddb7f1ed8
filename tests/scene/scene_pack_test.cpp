#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>

#include <glm/geometric.hpp>

#include <berann/core/file_io.hpp>
#include <berann/scene/scene_pack.hpp>
#include "../bake/bake_test_support.hpp"
#include "bake/pack/pack_writer.hpp"
#include "bake/scene/scene_builder.hpp"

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

// scene.json problems are the Result's error, naming the file and the JSON path; values that
// do not fit their field (a float where an index belongs, a string for a size) included.
TEST(ScenePack, InvalidSceneJsonIsAnErrorNamingTheField) {
  struct Case {
    const char* name;
    const char* pattern;  // ECMAScript regex; its first match in scene.json is replaced
    std::string to;
    const char* message;  // exactly, after "<dir>/scene.json: "
  };
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  // A glyph atlas of `width` pixels with `glyphs`, before the first member.
  const auto atlas = [](const char* width, const char* glyphs) {
    return std::string(R"({"glyph_atlas":{"image":"a.png","width":)") + width +
           R"(,"height":64,"pixel_size":16,"spread_px":8,"glyphs":)" + glyphs + "},";
  };
  const Case cases[] = {
      {"json", R"(^\{)", "{{",
       "not valid JSON (parse error at line 1, column 2: syntax error while parsing object key - "
       "unexpected '{'; expected string literal)"},
      {"format", R"("format":"[^"]*")", R"("format":"other")",
       R"(format: expected "berann-scene-pack", found "other")"},
      {"version", R"("version":1)", R"("version":7)",
       "version: this runtime reads version 1, the pack is version 7 (re-bake it)"},
      {"version_fraction", R"("version":1)", R"("version":2.5)",
       "version: expected an integer, found 2.5"},
      {"bounds", R"("bounds_enu":\{"max":\[[^,]+)", R"("bounds_enu":{"max":[-1e9)",
       "bounds_enu: min is above max"},
      {"tolerance_deep", R"("tolerance_m":[^,}]+)", R"("tolerance_m":)" + deep,
       "tolerance_m: expected a number, found an array"},
      {"class_name", R"("classes":\[")", R"("classes":["volcano",")",
       "features.classes[0]: expected one of none, ground, building, street, water, green, "
       "terrain, landmark, railway, route, marker, route_travelled, vehicle, found \"volcano\""},
      {"class_name_deep", R"("classes":\[)", R"("classes":[)" + deep + ",",
       "features.classes[0]: expected one of none, ground, building, street, water, green, "
       "terrain, landmark, railway, route, marker, route_travelled, vehicle, found an array"},
      {"count", R"("count":(\d+))", R"("count":1$1)", nullptr},
      {"count_fraction", R"("count":\d+)", R"("count":2.5)",
       "features.count: expected an integer, found 2.5"},
      {"class_index_huge", R"("class":\[\d+)", R"("class":[1e30)",
       "features.class[0]: must be in [0, 18446744073709551615], found 1e+30"},
      {"class_index_fraction", R"("class":\[\d+)", R"("class":[1.5)",
       "features.class[0]: expected an integer, found 1.5"},
      {"class_index_unknown", R"("class":\[\d+)", R"("class":[77)",
       "features.class[0]: no such entry in features.classes"},
      {"kind_index_string", R"("kind":\[\d+)", R"("kind":["park")",
       "features.kind[0]: expected an integer, found a string"},
      {"landmark_two", R"("landmark":\[\d+)", R"("landmark":[2)",
       "features.landmark[0]: must be in [0, 1], found 2"},
      {"label", R"("feature":\d+)", R"("feature":9999)",
       "labels[0].feature: no such feature id 9999"},
      {"label_negative", R"("feature":\d+)", R"("feature":-1)",
       "labels[0].feature: must be in [0, 4294967295], found -1"},
      {"glyph_string", R"(^\{)", atlas("64", R"([[65,0,0,8,"wide",0,0,8]])"),
       "glyph_atlas.glyphs[0][4]: expected an integer, found a string"},
      {"glyph_short", R"(^\{)", atlas("64", "[[65,0,0]]"),
       "glyph_atlas.glyphs[0]: expected 8 values, found 3"},
      {"glyph_codepoint", R"(^\{)", atlas("64", "[[1e30,0,0,8,8,0,0,8]]"),
       "glyph_atlas.glyphs[0][0]: must be in [0, 1114111], found 1e+30"},
      {"atlas_width", R"(^\{)", atlas("1e30", "[]"),
       "glyph_atlas.width: must be in [0, 65536], found 1e+30"},
      {"tile_bytes_string", R"("bytes":\d+)", R"("bytes":"big")",
       "tiles[0].bytes: expected an integer, found a string"},
      {"tile_bytes_negative", R"("bytes":\d+)", R"("bytes":-1)",
       "tiles[0].bytes: must be in [0, 18446744073709551615], found -1"},
      {"position_bits", R"("position_bits":\d+)", R"("position_bits":99)",
       "tiles[0].position_bits: must be in [1, 30], found 99"},
      {"tile_escape", R"("file":")", R"("file":"../)",
       "tiles[0].file: must stay inside the pack folder"},
  };
  const BakedScene baked = small_scene();
  const std::string dir = write_pack(baked, "bad_json");
  const std::string json = *read_text_file(dir + "/scene.json");
  for (const Case& c : cases) {
    const std::regex pattern(c.pattern);
    ASSERT_TRUE(std::regex_search(json, pattern)) << c.name;
    const std::string edited =
        std::regex_replace(json, pattern, c.to, std::regex_constants::format_first_only);
    ASSERT_TRUE(write_text_file(dir + "/scene.json", edited).ok());
    LoadReport report;
    auto scene = load_scene_pack(dir, report);
    ASSERT_FALSE(scene.ok()) << c.name;
    const std::string prefix = dir + "/scene.json: ";
    if (c.message == nullptr) {  // count: every column is now shorter than features.count
      EXPECT_EQ(scene.error().message.find(prefix + "features.class: expected 1"), 0u)
          << scene.error().message;
      EXPECT_NE(scene.error().message.find(" values, found "), std::string::npos);
    } else {
      EXPECT_EQ(scene.error().message, prefix + c.message) << c.name;
    }
  }
  LoadReport report;
  auto missing = load_scene_pack(dir + "/nothing_here", report);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("nothing_here/scene.json"), std::string::npos);
}

}  // namespace
}  // namespace berann
