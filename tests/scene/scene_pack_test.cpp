#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <string>

#include <glm/geometric.hpp>

#include <berann/core/file_io.hpp>
#include <berann/scene/scene_pack.hpp>
#include "../bake/bake_test_support.hpp"
#include "bake/pack/pack_writer.hpp"
#include "bake/scene/scene_builder.hpp"
#include "support/test_data.hpp"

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

// binary_index false: a version 1 pack (the tables in scene.json).
std::string write_pack(const BakedScene& scene, const std::string& name, double tolerance_m = 0.02,
                       bool binary_index = true) {
  const std::string dir = test::fresh_temp_dir(name);
  bake::PackOptions options;
  options.tolerance_m = tolerance_m;
  options.binary_index = binary_index;
  auto summary = bake::write_scene_pack(scene, {43.7, 7.4, 0.0}, GlyphAtlas{}, dir, options);
  BERANN_CHECK(summary.ok(), "pack writes");
  return dir;
}

TEST(ScenePack, RoundTripKeepsPositionsWithinTheQuantizationBoundAndIds) {
  const BakedScene baked = small_scene();
  const std::string dir = write_pack(baked, "roundtrip");
  LoadReport report;
  auto scene = load_scene_pack(dir, report, {.source_ids = true});
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  EXPECT_EQ(report.tiles_failed, 0u);
  ASSERT_EQ(scene->tiles.size(), baked.tiles.size());
  ASSERT_EQ(scene->source_ids.size(), baked.features.size());
  EXPECT_TRUE(load_scene_index(dir)->source_ids.empty());  // only where asked
  ASSERT_EQ(scene->features.size(), baked.features.size());
  for (std::size_t i = 1; i < baked.features.size(); ++i) {
    EXPECT_EQ(scene->features[i].id, i);
    EXPECT_EQ(scene->features[i].feature_class, baked.features[i].feature_class);
    EXPECT_EQ(scene->source_id(scene->features[i]), baked.source_id(baked.features[i]));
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
  // 65,536 kinds that are not "", before the pack's own: one more than a scene holds.
  std::string many_kinds = R"("kinds":[)";
  for (std::size_t k = 0; k < SceneText::kMaxKinds; ++k)
    many_kinds += "\"k" + std::to_string(k) + "\",";
  const Case cases[] = {
      {"kinds_too_many", R"("kinds":\[)", many_kinds,
       "features.kinds[65535]: more kinds than the scene holds (65536, \"\" included)"},
      {"json", R"(^\{)", "{{",
       "not valid JSON (parse error at line 1, column 2: syntax error while parsing object key - "
       "unexpected '{'; expected string literal)"},
      {"format", R"("format":"[^"]*")", R"("format":"other")",
       R"(format: expected "berann-scene-pack", found "other")"},
      {"version", R"("version":1)", R"("version":7)",
       "version: this runtime reads versions 1 and 2, the pack is version 7 (re-bake it)"},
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
  const std::string dir = write_pack(baked, "bad_json", 0.02, false);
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

// The binary index (version 2) and scene.json's tables (version 1) give the same Scene.
TEST(ScenePack, TheBinaryIndexReadsAsTheJsonTablesDo) {
  const BakedScene baked = small_scene();
  const std::string v2 = write_pack(baked, "index_v2");
  const std::string v1 = write_pack(baked, "index_v1", 0.02, false);
  EXPECT_TRUE(std::filesystem::exists(v2 + "/index.bin"));
  EXPECT_FALSE(std::filesystem::exists(v1 + "/index.bin"));
  auto a = load_scene_index(v2, {.source_ids = true});
  auto b = load_scene_index(v1, {.source_ids = true});
  ASSERT_TRUE(a.ok()) << a.error().message;
  ASSERT_TRUE(b.ok()) << b.error().message;
  EXPECT_EQ(a->format_version, 2);
  EXPECT_EQ(b->format_version, 1);
  ASSERT_EQ(a->features.size(), b->features.size());
  ASSERT_GT(a->features.size(), 4u);
  for (std::size_t i = 0; i < a->features.size(); ++i) {
    const SceneFeature &x = a->features[i], &y = b->features[i];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.feature_class, y.feature_class) << i;
    EXPECT_EQ(a->kind(x), b->kind(y)) << i;
    EXPECT_EQ(a->name(x), b->name(y)) << i;
    EXPECT_EQ(a->source_id(x), b->source_id(y)) << i;
    EXPECT_EQ(x.landmark, y.landmark) << i;
    EXPECT_EQ(x.height_m, y.height_m) << i;  // both centimetres, exactly
    EXPECT_EQ(x.area_m2, y.area_m2) << i;
    EXPECT_EQ(x.centroid_enu, y.centroid_enu) << i;
  }
  ASSERT_EQ(a->labels.size(), b->labels.size());
  ASSERT_FALSE(a->labels.empty());
  for (std::size_t i = 0; i < a->labels.size(); ++i) {
    EXPECT_EQ(a->labels[i].text, b->labels[i].text);
    EXPECT_EQ(a->labels[i].feature_id, b->labels[i].feature_id);
    EXPECT_EQ(a->labels[i].polyline_enu, b->labels[i].polyline_enu);
  }
  ASSERT_EQ(a->tiles.size(), b->tiles.size());
  for (std::size_t i = 0; i < a->tiles.size(); ++i) {
    const SceneTile &x = a->tiles[i], &y = b->tiles[i];
    EXPECT_EQ(x.file, y.file);
    EXPECT_EQ(x.layer, y.layer);
    EXPECT_EQ(x.bounds_enu.min, y.bounds_enu.min);
    EXPECT_EQ(x.bounds_enu.max, y.bounds_enu.max);
    EXPECT_EQ(x.mesh.origin_enu, y.mesh.origin_enu);
    EXPECT_EQ(x.position_bits, y.position_bits);
    EXPECT_EQ(x.position_error_m, y.position_error_m);
    EXPECT_EQ(x.bytes, y.bytes);
    EXPECT_EQ(x.vertices, y.vertices);
    EXPECT_EQ(x.triangles, y.triangles);
  }
  EXPECT_EQ(a->loas.size(), b->loas.size());
}

// A table read row by row (SceneLoadOptions::rows, the bake's merge) hands over every feature
// and label the kept load holds, in order, and keeps none; version 1's tables alike; a row's
// error ends the load as its own; the rows written back through a PackIndexStream are the
// index byte for byte, and leave no record file behind.
TEST(ScenePack, ATableReadRowByRowHandsOverWhatALoadKeeps) {
  const BakedScene baked = small_scene();
  for (const bool binary : {true, false}) {
    SCOPED_TRACE(binary ? "version 2" : "version 1");
    const std::string dir = write_pack(baked, binary ? "rows_v2" : "rows_v1", 0.02, binary);
    auto kept = load_scene_index(dir, {.source_ids = true});
    ASSERT_TRUE(kept.ok()) << kept.error().message;
    ASSERT_GT(kept->features.size(), 4u);
    ASSERT_FALSE(kept->labels.empty());
    const std::string again = test::fresh_temp_dir(binary ? "rows_v2_again" : "rows_v1_again");
    bake::PackIndexStream stream(again);
    std::size_t features = 0, labels = 0;
    SceneIndexRows rows;
    rows.feature = [&](const SceneFeature& f, std::string_view kind, std::string_view name,
                       std::string_view source) -> Status {
      ++features;
      const SceneFeature& k = kept->features.at(features);
      EXPECT_EQ(f.id, features);
      EXPECT_EQ(f.feature_class, k.feature_class) << f.id;
      EXPECT_EQ(kind, kept->kind(k)) << f.id;
      EXPECT_EQ(name, kept->name(k)) << f.id;
      EXPECT_EQ(source, kept->source_id(k)) << f.id;
      EXPECT_EQ(f.landmark, k.landmark) << f.id;
      EXPECT_EQ(f.height_m, k.height_m) << f.id;
      EXPECT_EQ(f.area_m2, k.area_m2) << f.id;
      EXPECT_EQ(f.centroid_enu, k.centroid_enu) << f.id;
      return stream.feature(f, kind, name, source);
    };
    rows.label = [&](const SceneLabel& l) -> Status {
      const SceneLabel& k = kept->labels.at(labels++);
      EXPECT_EQ(l.text, k.text);
      EXPECT_EQ(l.feature_id, k.feature_id);
      EXPECT_EQ(l.polyline_enu, k.polyline_enu);
      return stream.label(l);
    };
    auto streamed = load_scene_index(dir, {.source_ids = true, .rows = &rows});
    ASSERT_TRUE(streamed.ok()) << streamed.error().message;
    EXPECT_EQ(features + 1, kept->features.size());
    EXPECT_EQ(labels, kept->labels.size());
    EXPECT_EQ(streamed->features.size(), 1u);  // the "none" entry alone
    EXPECT_TRUE(streamed->labels.empty());
    EXPECT_EQ(streamed->tiles.size(), kept->tiles.size());
    EXPECT_EQ(streamed->loas.size(), kept->loas.size());
    for (const SceneTile& t : kept->tiles) ASSERT_TRUE(stream.tile(t, kept->loas).ok());
    EXPECT_EQ(stream.tiles(), kept->tiles.size());
    auto bytes = stream.finish();
    ASSERT_TRUE(bytes.ok()) << bytes.error().message;
    std::size_t files = 0;
    for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(again)) ++files;
    EXPECT_EQ(files, 1u) << "index.bin alone, no record file";
    if (binary) {
      const auto original = read_text_file(dir + "/index.bin");
      const auto rewritten = read_text_file(again + "/index.bin");
      ASSERT_TRUE(original.ok() && rewritten.ok());
      EXPECT_EQ(*bytes, original->size());
      EXPECT_TRUE(*original == *rewritten) << "the rows written back are the index";
      // The index of this scene as the writer before the stream wrote it (the pack_index
      // fuzz target's seed, written on 2026-12-17): the same bytes.
      const auto golden =
          read_text_file(test::source_dir() + "/tests/fuzz/regressions/pack_index/small_city.bin");
      ASSERT_TRUE(golden.ok()) << golden.error().message;
      EXPECT_TRUE(*golden == *original) << "the index written through the stream is the old one";
    }
    // A row's error ends the load, as it is.
    std::size_t seen = 0;
    SceneIndexRows failing;
    failing.feature = [&](const SceneFeature& f, std::string_view, std::string_view,
                          std::string_view) -> Status {
      ++seen;
      if (f.id == 3) return Error{"feature 3 refused"};
      return ok_status();
    };
    failing.label = [](const SceneLabel&) { return ok_status(); };
    auto refused = load_scene_index(dir, {.rows = &failing});
    ASSERT_FALSE(refused.ok());
    EXPECT_EQ(refused.error().message, "feature 3 refused");
    EXPECT_EQ(seen, 3u);
  }
  // A stream given up before it is finished leaves nothing behind.
  const std::string abandoned = test::fresh_temp_dir("rows_abandoned");
  {
    bake::PackIndexStream stream(abandoned);
    ASSERT_TRUE(stream.feature(baked.features[1], "", "a", "b").ok());
  }
  EXPECT_TRUE(std::filesystem::is_empty(abandoned));
  // A row the index cannot hold (a centroid 30,000 km out) is an error naming the folder and
  // the stream's from then on: no index.
  const std::string refused_dir = test::fresh_temp_dir("rows_refused");
  bake::PackIndexStream refused(refused_dir);
  SceneFeature far_out = baked.features[1];
  far_out.centroid_enu.x = 3e7f;
  const Status first = refused.feature(far_out, "", "a", "b");
  ASSERT_FALSE(first.ok());
  EXPECT_NE(first.error().message.find(refused_dir), std::string::npos) << first.error().message;
  EXPECT_NE(first.error().message.find("a centroid"), std::string::npos) << first.error().message;
  EXPECT_FALSE(refused.feature(baked.features[1], "", "a", "b").ok());
  EXPECT_FALSE(refused.finish().ok());
  EXPECT_FALSE(std::filesystem::exists(refused_dir + "/index.bin"));
  // So is a tile of no layer the pack has, naming the tile and its layer.
  const std::string no_layer_dir = test::fresh_temp_dir("rows_no_layer");
  bake::PackIndexStream no_layer(no_layer_dir);
  SceneTile odd;
  odd.file = "tiles/G7_0_0.drc";
  odd.layer = "G7";
  const Status layer = no_layer.tile(odd, {{"G0", ""}, {"G1", ""}});
  ASSERT_FALSE(layer.ok());
  EXPECT_NE(layer.error().message.find("layer G7 is not the base"), std::string::npos)
      << layer.error().message;
  EXPECT_FALSE(no_layer.finish().ok());
  EXPECT_FALSE(std::filesystem::exists(no_layer_dir + "/index.bin"));
}

// A damaged binary index is the Result's error, naming the file, the byte offset and the
// field; the header's checks, each table's counts and references, and what scene.json says
// of the file.
TEST(ScenePack, ADamagedBinaryIndexIsAnErrorNamingTheByteAndTheField) {
  const BakedScene baked = small_scene();
  const std::string dir = write_pack(baked, "bad_index");
  const std::string index_path = dir + "/index.bin";
  const std::string json_path = dir + "/scene.json";
  const std::string good = *read_text_file(index_path);
  const std::string good_json = *read_text_file(json_path);
  auto scene = load_scene_index(dir);
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  const std::size_t loas = scene->loas.size();
  const auto u32_at = [](std::string& bytes, std::size_t at, std::uint32_t v) {
    std::memcpy(bytes.data() + at, &v, 4);
  };
  const auto u32_of = [&good](std::size_t at) {
    std::uint32_t v = 0;
    std::memcpy(&v, good.data() + at, 4);
    return v;
  };
  // Past the header (12 bytes) and the two dictionaries: where the feature count is.
  std::size_t at = 12;
  std::size_t building = std::string::npos, building_class = 0;  // the class name "building"
  for (int dictionary = 0; dictionary < 2; ++dictionary) {
    const std::uint32_t n = u32_of(at);
    at += 4;
    for (std::uint32_t k = 0; k < n; ++k) {
      if (dictionary == 0 && good.compare(at + 4, u32_of(at), "building") == 0) {
        building = at + 4;
        building_class = k;
      }
      at += 4 + u32_of(at);
    }
  }
  const std::size_t features_at = at;
  const std::size_t tile_file = good.find("tiles/");
  const std::size_t label = good.rfind("Rue A");  // the label's text, after the street's name
  ASSERT_NE(building, std::string::npos);
  ASSERT_NE(tile_file, std::string::npos);
  ASSERT_NE(label, std::string::npos);
  struct Case {
    const char* name;
    std::function<void(std::string&)> edit;
    std::string message;  // after "<dir>/index.bin: "
  };
  const Case cases[] = {
      {"magic", [](std::string& b) { b[0] = 'X'; },
       "byte 0, the header: not a Berann pack index (no BERANNIX magic)"},
      {"version", [&](std::string& b) { u32_at(b, 8, 9); },
       "byte 8, version: this runtime reads index version 1, the index is version 9 (re-bake "
       "it)"},
      {"classes_count", [&](std::string& b) { u32_at(b, 12, 0xFFFFFFFFu); },
       "byte 12, classes: 4294967295 entries, at most 65536 are read"},
      {"class_name", [&](std::string& b) { b[building + 7] = 'X'; },
       "byte " + std::to_string(building - 4) + ", classes[" + std::to_string(building_class) +
           "]: \"buildinX\" is not a feature class"},
      {"feature_count", [&](std::string& b) { u32_at(b, features_at, 1000000); },
       "byte " + std::to_string(features_at) + ", features: 1000000 entries cannot fit in the " +
           std::to_string(good.size() - features_at - 4) + " bytes left"},
      {"feature_class", [&](std::string& b) { b[features_at + 4] = char(200); },
       "byte " + std::to_string(features_at + 4) + ", features[0].class: 200 is not in classes (" +
           std::to_string(u32_of(12)) + " entries)"},
      {"feature_flags", [&](std::string& b) { u32_at(b, features_at + 8, 6); },
       "byte " + std::to_string(features_at + 8) + ", features[0].flags: unknown flags 6"},
      {"tile_layer", [&](std::string& b) { u32_at(b, tile_file - 8, 9); },
       "byte " + std::to_string(tile_file - 8) +
           ", tiles[0].layer: 9 is neither 0 (the base layer), 4294967295 (the far ground) nor "
           "one of scene.json's " +
           std::to_string(loas) + " loas"},
      {"tile_escape", [&](std::string& b) { b.replace(tile_file, 6, "../../"); },
       "byte " + std::to_string(tile_file - 4) +
           ", tiles[0].file: must stay inside the pack "
           "folder"},
      {"label_feature", [&](std::string& b) { u32_at(b, label + 5, 9999); },
       "byte " + std::to_string(label + 5) + ", labels[0].feature: no such feature id 9999"},
      {"trailing", [](std::string& b) { b += "abc"; },
       "byte " + std::to_string(good.size()) + ", the end: 3 bytes after the last section"},
      {"cut", [](std::string& b) { b.resize(b.size() - 2); },
       "byte " + std::to_string(good.size() - 4) + ", labels.end: the file ends here (cut short)"},
  };
  for (const Case& c : cases) {
    std::string bytes = good;
    c.edit(bytes);
    ASSERT_TRUE(write_binary_file(index_path, bytes.data(), bytes.size()).ok());
    // scene.json gives the edited file's size: the index's own checks speak.
    const std::string json = std::regex_replace(good_json, std::regex(R"("bytes":\d+)"),
                                                "\"bytes\":" + std::to_string(bytes.size()));
    ASSERT_TRUE(write_text_file(json_path, json).ok());
    auto damaged = load_scene_index(dir);
    ASSERT_FALSE(damaged.ok()) << c.name;
    EXPECT_EQ(damaged.error().message, index_path + ": " + c.message) << c.name;
  }
  // scene.json's size check, the file's absence, and a name outside the pack.
  ASSERT_TRUE(write_binary_file(index_path, good.data(), good.size() - 1).ok());
  ASSERT_TRUE(write_text_file(json_path, good_json).ok());
  auto truncated = load_scene_index(dir);
  ASSERT_FALSE(truncated.ok());
  EXPECT_EQ(truncated.error().message,
            index_path + ": truncated or altered index: " + std::to_string(good.size() - 1) +
                " bytes, scene.json says " + std::to_string(good.size()));
  std::filesystem::remove(index_path);
  auto missing = load_scene_index(dir);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().message, index_path + ": cannot open (No such file or directory)");
  ASSERT_TRUE(write_text_file(json_path, std::regex_replace(good_json, std::regex("index\\.bin"),
                                                            "../index.bin"))
                  .ok());
  auto escape = load_scene_index(dir);
  ASSERT_FALSE(escape.ok());
  EXPECT_EQ(escape.error().message, json_path + ": index.file: must stay inside the pack folder");
}

// The scene's text: kinds by a 16-bit index ("" is 0, each kind once), at most
// SceneText::kMaxKinds of them with "" (a pack with more is refused by its loader); names
// where add() put them.
TEST(SceneText, KindsOnceEachWithinSixteenBitsAndNamesWhereTheyWereAdded) {
  SceneText text;
  EXPECT_EQ(text.add_kind(""), std::optional<std::uint16_t>(0));
  const auto park = text.add_kind("park");
  ASSERT_TRUE(park);
  EXPECT_EQ(*park, 1);
  EXPECT_EQ(text.add_kind("park"), park);
  EXPECT_EQ(text.kind(*park), "park");
  for (std::size_t k = 2; k < SceneText::kMaxKinds; ++k)
    ASSERT_TRUE(text.add_kind("kind" + std::to_string(k))) << k;
  EXPECT_FALSE(text.add_kind("one too many"));
  EXPECT_EQ(text.add_kind("park"), park);  // a known kind still is found
  EXPECT_EQ(text.kind(std::uint16_t(SceneText::kMaxKinds - 1)),
            "kind" + std::to_string(SceneText::kMaxKinds - 1));
  const SceneString empty = text.add("");
  EXPECT_TRUE(empty.empty());
  const SceneString a = text.add("Rue Grimaldi"), b = text.add("Quai Antoine 1er");
  EXPECT_EQ(text.view(a), "Rue Grimaldi");
  EXPECT_EQ(text.view(b), "Quai Antoine 1er");
  EXPECT_EQ(text.bytes(), 12u + 16u);
}

}  // namespace
}  // namespace berann
