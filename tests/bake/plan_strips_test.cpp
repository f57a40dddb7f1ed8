// The plan by strips (bake/jobs/plan_strips.hpp): the plan's folder (its table, each job's
// keys, cells, sea and extract, plan.json) is the one the import at once gives, byte for byte,
// on the synthetic city with its DEM, on OSM with city models replacing its buildings (the flat
// ground under their bases), and on Monaco with the sea; the jobs of such a plan merge into
// the single bake's pack; a strip height out of range is refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <string>

#include <berann/core/file_io.hpp>
#include "bake/citymodel/city_model_import.hpp"
#include "bake/jobs/bake_jobs.hpp"
#include "bake/scene/scene_builder.hpp"
#include "bake/synth/synth_city.hpp"
#include "bake_test_support.hpp"
#include "citymodel/delft_variants.hpp"
#include "support/test_data.hpp"

namespace berann::bake {
namespace {

// Plans `in` into `dir`/whole (at once) and `dir`/strips (strips of strip_m, or with
// strip_objects of about that many objects each) and checks that the two folders hold the
// same files, byte for byte; returns the plan by strips.
Result<BakePlan> expect_strips_plan_the_same(const BakeInputs& in, std::size_t jobs, double strip_m,
                                             const std::string& dir,
                                             std::size_t strip_objects = 0) {
  const std::string name = std::filesystem::path(dir).filename().string();
  auto whole = plan_bake(in, jobs, dir + "/whole", 0.0);
  if (!whole.ok()) return whole.error();
  auto strips = plan_bake(in, jobs, dir + "/strips", strip_m, strip_objects);
  if (!strips.ok()) return strips.error();
  EXPECT_EQ(whole->strips, 0u);
  EXPECT_EQ(strips->features, whole->features);
  test::expect_same_pack(dir + "/whole", dir + "/strips", name);
  EXPECT_FALSE(std::filesystem::exists(dir + "/strips/strips")) << "the strips' files are left";
  return strips;
}

// The synthetic city of about `buildings` written into a fresh folder, and its bake's inputs.
Result<BakeInputs> synth_inputs(const std::string& name, std::size_t buildings) {
  SynthOptions synth;
  synth.target_buildings = buildings;
  auto files = write_synth_city(test::fresh_temp_dir(name), synth);
  if (!files.ok()) return files.error();
  BakeInputs in = synth_city_bake_inputs(*files);
  in.preset_paths = shipped_preset_paths(test::source_dir());
  return in;
}

TEST(PlanStrips, MergedJobsOfAPlanByStripsAreTheSingleBake) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "the strips' code runs in the tests below; the jobs and the single bake, "
                  "at a sanitizer's pace, are the job tests' (BakeJobsPack)";
#endif
  auto synth = synth_inputs("strips_src", 400);
  ASSERT_TRUE(synth.ok()) << synth.error().message;
  BakeInputs in = *synth;
  in.threads = 1;
  in.halo_m = kMinImportHaloM;
  // Strips of 300 m over the city's 1.5 km: every street, block and park of some size
  // crosses a strip's border.
  const std::string plans = test::fresh_temp_dir("strips_synth");
  auto plan = expect_strips_plan_the_same(in, 3, 300.0, plans);
  ASSERT_TRUE(plan.ok()) << plan.error().message;
  EXPECT_GE(plan->strips, 4u);
  const std::string dir = plans + "/strips";
  for (std::size_t k = 0; k < 3; ++k) {
    auto r = run_bake_job(dir, k);
    ASSERT_TRUE(r.ok()) << r.error().message;
  }
  const std::string merged = test::fresh_temp_dir("strips_merged");
  auto m = merge_bake_jobs(dir, merged, false);
  ASSERT_TRUE(m.ok()) << m.error().message;
  in.out_dir = test::fresh_temp_dir("strips_single");
  auto single = bake(in);
  ASSERT_TRUE(single.ok()) << single.error().message;
  test::expect_same_pack(in.out_dir, merged, "the jobs of a plan by strips");
}

// OSM around Delft: a grid of streets with a long primary street across it, buildings in
// every block, a park and a river across many strips, a landmark; the Delft city model and a
// copy of 60 of its buildings 1.5 km east replace the OSM buildings in their extents, and
// their bases (some 0-40 m) set the flat ground's height.
TEST(PlanStrips, OsmWithCityModelsGivesTheTableOfTheImportAtOnce) {
  BERANN_REQUIRE_DATA(delft, "citymodel/delft.city.json");
  const std::string dir = test::fresh_temp_dir("strips_delft_src");
  const nlohmann::json doc = test::read_delft(delft);
  const std::string east = dir + "/east.city.json";
  ASSERT_TRUE(
      write_text_file(east, test::spread(doc, std::vector<glm::dvec2>(60, {1500.0, 0.0})).dump())
          .ok());
  auto extent = city_model_extent(delft);
  ASSERT_TRUE(extent.ok()) << extent.error().message;
  GeoPoint centre = extent->center();
  centre.alt_m = 0.0;
  test::OsmXml xml{LocalFrame(centre)};
  const auto tag = [](const char* k, const std::string& v) {
    return "<tag k=\"" + std::string(k) + "\" v=\"" + v + "\"/>";
  };
  int way = 1;
  for (int i = 0; i <= 10; ++i) {
    const double y = -600.0 + 120.0 * i;
    xml.line(way++, {{-700.0, y}, {2300.0, y}},
             tag("highway", "residential") + tag("name", "Dwarsstraat " + std::to_string(i)));
  }
  for (int i = 0; i <= 20; ++i) {
    const double x = -700.0 + 150.0 * i;
    xml.line(way++, {{x, -600.0}, {x, 600.0}}, tag("highway", i % 5 == 0 ? "tertiary" : "service"));
  }
  xml.line(way++, {{-700.0, -600.0}, {800.0, 0.0}, {2300.0, 600.0}},
           tag("highway", "primary") + tag("name", "Lange Weg"));
  for (double x = -680.0; x < 2280.0; x += 75.0)
    for (double y = -580.0; y < 580.0; y += 60.0)
      xml.ring(way++, x + 10.0, y + 10.0, x + 40.0, y + 35.0,
               tag("building", "yes") + tag("height", std::to_string(6 + int(x + y) % 20)));
  xml.ring(way++, -640.0, -560.0, -420.0, 560.0, tag("leisure", "park") + tag("name", "Park"));
  xml.line(way++, {{2000.0, -650.0}, {1980.0, 0.0}, {2010.0, 650.0}},
           tag("waterway", "river") + tag("name", "Schie"));
  xml.node(300.0, 250.0, tag("tourism", "attraction") + tag("name", "Toren"));
  const std::string osm = dir + "/delft.osm";
  ASSERT_TRUE(write_text_file(osm, xml.text()).ok());
  BakeInputs in;
  in.osm_path = osm;
  in.city_model_paths = {delft, east};
  in.preset_paths = shipped_preset_paths(test::source_dir());
  in.no_labels = true;
  in.tile_size_m = 100.0;
  in.halo_m = kMinImportHaloM;
  auto plan = expect_strips_plan_the_same(in, 4, 200.0, test::fresh_temp_dir("strips_delft"));
  ASSERT_TRUE(plan.ok()) << plan.error().message;
  EXPECT_GE(plan->strips, 6u);
  EXPECT_NE(plan->terms.flat.z_m, 0.0) << "the city models' bases";
}

TEST(PlanStrips, MonacoWithTheSeaAndTheDemGivesTheTableOfTheImportAtOnce) {
  BERANN_REQUIRE_DATA(osm, "osm/monaco_2016-03-05.osm.pbf");
  BERANN_REQUIRE_DATA(dem, "dem/N43E007.hgt.zip");
  BakeInputs in;
  in.osm_path = osm;
  in.dem_path = dem;
  in.preset_paths = shipped_preset_paths(test::source_dir());
  in.no_labels = true;
  in.origin = GeoPoint{43.735, 7.42, 0.0};
  in.extent_m = 1200.0;
  auto plan = expect_strips_plan_the_same(in, 3, 500.0, test::fresh_temp_dir("strips_monaco"));
  ASSERT_TRUE(plan.ok()) << plan.error().message;
  EXPECT_GE(plan->strips, 4u);
}

// The assembly itself, on a hand-made model split into two regions whose items interleave in
// the lists' order: a kind first seen in the second region, named streets (their labels), a
// landmark building and point, a waterway, areas large and small, and the block cells; the
// table is build_scene's of the whole model, row by row.
TEST(PlanStrips, RowsOfRegionsAssembleIntoTheTableOfTheWholeModel) {
  CityModel whole;
  std::uint64_t next = 1;
  const auto ordinal = [&next] { return Ordinal{next++, 0, 0, 0}; };
  for (const double y : {100.0, 700.0, 150.0, 650.0}) {
    Building b = test::box_building("b" + std::to_string(int(y)), 0.0, y, 30.0, y + 20.0, 12.0);
    b.ordinal = ordinal();
    b.tags["building"] = y == 700.0 ? "church" : "house";
    b.landmark = y == 700.0;
    whole.buildings.push_back(b);
  }
  for (const double y : {50.0, 600.0, 80.0}) {
    Street st = test::street("Weg " + std::to_string(int(y)), {-100.0, y}, {200.0, y + 300.0});
    st.ordinal = ordinal();
    whole.streets.push_back(st);
  }
  Area park;
  park.source_id = "park", park.kind = "park", park.ordinal = ordinal();
  park.polygon.outer = test::rectangle(-400.0, 620.0, 400.0, 1400.0);  // wider than a tile
  Area pond = park;
  pond.source_id = "pond", pond.kind = "pond", pond.feature_class = FeatureClass::water;
  pond.ordinal = Ordinal{0, 7, 0, 0};  // before the park
  pond.polygon.outer = test::rectangle(50.0, 20.0, 80.0, 40.0);
  whole.areas = {pond, park};
  Waterway river;
  river.source_id = "river", river.name = "Beek", river.ordinal = ordinal();
  river.centerline = {{300.0, 0.0}, {310.0, 900.0}};
  whole.waterways.push_back(river);
  Landmark tower;
  tower.source_id = "tower", tower.kind = "tower", tower.ordinal = ordinal();
  tower.position = {150.0, 750.0};
  whole.landmarks.push_back(tower);

  SceneBuildOptions options;
  options.tile_size_m = 500.0;
  options.max_edge_m = 7.0;
  options.flat_ground = flat_ground_of(whole);
  const BlockCellSets cells = compute_block_cells(whole);
  options.block_cells = &cells;
  options.owns = [](int, int) { return false; };
  ImportReport report;
  auto expected = build_scene(whole, options, report);
  ASSERT_TRUE(expected.ok()) << expected.error().message;

  // The regions: below and above y = 500, by the bottom of each item's extent.
  std::array<CityModel, 2> regions;
  const auto split = [&](const auto& items, auto CityModel::*list) {
    for (const auto& item : items)
      (regions[feature_extent(item).min.y < 500.0 ? 0 : 1].*list).push_back(item);
  };
  split(whole.buildings, &CityModel::buildings);
  split(whole.streets, &CityModel::streets);
  split(whole.areas, &CityModel::areas);
  split(whole.waterways, &CityModel::waterways);
  split(whole.landmarks, &CityModel::landmarks);
  std::vector<FeatureRows> rows;
  std::size_t count = 0;
  for (CityModel& r : regions) {
    auto built = build_feature_rows(std::move(r), options, report);
    ASSERT_TRUE(built.ok()) << built.error().message;
    count += built->rows.features.size() - 1;
    rows.push_back(std::move(built).value());
  }
  ASSERT_FALSE(rows[0].lists[3].empty() || rows[1].lists[3].empty());
  std::vector<std::array<std::size_t, FeatureRows::kLists>> at(2);
  std::vector<NextFeatureItem> next_item;
  for (std::size_t r = 0; r < 2; ++r)
    next_item.push_back([&, r](std::size_t list, FeatureItem& item) -> Result<bool> {
      const auto& items = rows[r].lists[list];
      if (at[r][list] == items.size()) return false;
      const FeatureRows::Item& i = items[at[r][list]++];
      item.ordinal = i.ordinal;
      item.rows.clear();
      for (std::uint32_t id = i.first; id < i.end; ++id)
        item.rows.push_back(feature_row(rows[r].rows, id));
      return true;
    });
  auto table = assemble_feature_table(next_item, count, options, report);
  ASSERT_TRUE(table.ok()) << table.error().message;
  const BakedScene& a = *expected;
  const BakedScene& b = *table;
  ASSERT_EQ(b.features.size(), a.features.size());
  EXPECT_GT(a.features.size(), 14u) << "the ground, 11 items and some block cells";
  for (std::size_t i = 1; i < a.features.size(); ++i) {
    const SceneFeature &f = a.features[i], &g = b.features[i];
    EXPECT_EQ(g.id, f.id);
    EXPECT_EQ(g.feature_class, f.feature_class) << i;
    EXPECT_EQ(g.kind_index, f.kind_index) << i;
    EXPECT_EQ(b.text->kind(g.kind_index), a.text->kind(f.kind_index)) << i;
    EXPECT_EQ(b.text->view(g.name_text), a.text->view(f.name_text)) << i;
    EXPECT_EQ(b.source_id(g), a.source_id(f)) << i;
    EXPECT_EQ(g.centroid_enu, f.centroid_enu) << i;
    EXPECT_EQ(g.height_m, f.height_m) << i;
    EXPECT_EQ(g.area_m2, f.area_m2) << i;
    EXPECT_EQ(g.landmark, f.landmark) << i;
    EXPECT_EQ(b.feature_bounds[i].min, a.feature_bounds[i].min) << i;
    EXPECT_EQ(b.feature_bounds[i].max, a.feature_bounds[i].max) << i;
    EXPECT_EQ(b.feature_shapes[i], a.feature_shapes[i]) << i;
  }
  ASSERT_EQ(b.labels.size(), a.labels.size());
  for (std::size_t i = 0; i < a.labels.size(); ++i) {
    EXPECT_EQ(b.labels[i].text, a.labels[i].text);
    EXPECT_EQ(b.labels[i].feature_id, a.labels[i].feature_id);
    EXPECT_EQ(b.labels[i].polyline_enu, a.labels[i].polyline_enu);
  }
  ASSERT_EQ(b.loas.size(), a.loas.size());
  for (std::size_t i = 0; i < a.loas.size(); ++i) EXPECT_EQ(b.loas[i].name, a.loas[i].name);
  EXPECT_GE(a.labels.size(), 3u);
}

// Strips cut by the objects they hold (the default from a 64 MiB input on, here asked for):
// of about 30 of the small synthetic city's buildings, streets and areas each, as tall as
// they need, the plan at once's folder; a height and a count at once are refused.
TEST(PlanStrips, StripsCutByTheirObjectsGiveThePlanAtOnce) {
  auto in = synth_inputs("strips_counted_src", 100);
  ASSERT_TRUE(in.ok()) << in.error().message;
  auto counted = expect_strips_plan_the_same(*in, 2, kPlanStripsAuto,
                                             test::fresh_temp_dir("strips_counted"), 30);
  ASSERT_TRUE(counted.ok()) << counted.error().message;
  EXPECT_GE(counted->strips, 4u) << counted->strips;
  EXPECT_EQ(counted->strip_objects, 30u);
  EXPECT_EQ(counted->strip_m, 0.0);
  EXPECT_FALSE(plan_bake(*in, 2, test::fresh_temp_dir("strips_both"), 200.0, 30).ok())
      << "a height and a count";
}

TEST(PlanStrips, AStripHeightOutOfRangeIsRefused) {
  auto in = synth_inputs("strips_bad_src", 100);
  ASSERT_TRUE(in.ok()) << in.error().message;
  for (const double bad : {50.0, -5.0, 1e9}) {
    auto plan = plan_bake(*in, 2, test::fresh_temp_dir("strips_bad"), bad);
    ASSERT_FALSE(plan.ok()) << bad;
    EXPECT_NE(plan.error().message.find("--strip-m"), std::string::npos) << plan.error().message;
  }
}

// The rows of the strips are merged in the order of the objects' ids (ordinals, model.hpp),
// which an editor's unsaved negative ids do not follow (libosmium itself refuses ways out of
// order, not these): such a file is refused, naming the first such object, and its plan
// folder holds no strip files; at once it is baked as it comes.
TEST(PlanStrips, AnInputWithIdsBelowOneIsRefusedNamingTheObject) {
  const LocalFrame frame(GeoPoint{52.0, 4.36, 0.0});
  test::OsmXml xml(frame);
  xml.line(-3, {{0.0, 0.0}, {500.0, 0.0}}, "<tag k=\"highway\" v=\"residential\"/>");
  xml.line(9, {{0.0, 300.0}, {500.0, 300.0}}, "<tag k=\"highway\" v=\"residential\"/>");
  const std::string dir = test::fresh_temp_dir("strips_unsorted");
  ASSERT_TRUE(write_text_file(dir + "/in.osm", xml.text()).ok());
  BakeInputs in;
  in.osm_path = dir + "/in.osm";
  in.preset_paths = shipped_preset_paths(test::source_dir());
  auto plan = plan_bake(in, 2, dir + "/plan", 100.0);
  ASSERT_FALSE(plan.ok());
  EXPECT_NE(plan.error().message.find("way/-3 (an id below 1)"), std::string::npos)
      << plan.error().message;
  EXPECT_FALSE(std::filesystem::exists(dir + "/plan/strips"));
  EXPECT_TRUE(plan_bake(in, 2, dir + "/at_once", 0.0).ok());
}

// A building 3 km tall whose parts replace its outline at both ends: each strip's import holds
// the parts within its halo (1 km with --halo-m 100), so the strip owning the building would
// build it of its bottom part and the top strip of its top part, twice and wrong: refused,
// naming the building and the halo. With a halo that reaches the parts, the plan by strips is
// the plan at once. Refused too: a part reaching the top strip's halo, the strip owning the
// building holding only it; and a part at the top alone, the owner holding the bare outline.
TEST(PlanStrips, ABuildingBeyondTheStripsHaloIsRefusedNamingIt) {
  const LocalFrame frame(GeoPoint{52.0, 4.36, 0.0});
  enum class Parts { both_ends, long_bottom, top_only };
  const auto inputs = [&](const std::string& name, Parts parts) {
    test::OsmXml xml(frame);
    xml.line(1, {{-200.0, -100.0}, {-200.0, 3100.0}}, "<tag k=\"highway\" v=\"residential\"/>");
    const std::string part = "<tag k=\"building:part\" v=\"yes\"/><tag k=\"height\" v=\"9\"/>";
    xml.ring(100, 0, 0, 20, 3000, "<tag k=\"building\" v=\"yes\"/>");
    if (parts == Parts::both_ends) {
      xml.ring(101, 0, 0, 20, 100, part);
      xml.ring(102, 0, 2900, 20, 3000, part);
    } else if (parts == Parts::long_bottom) {  // reaching the top strip's halo, the top beyond
      xml.ring(101, 0, 0, 20, 2000, part);
      xml.ring(102, 0, 2900, 20, 3000, part);
    } else {  // the top's alone: the strip owning the outline holds no part of it
      xml.ring(102, 0, 2900, 20, 3000, part);
    }
    for (int k = 0; k < 7; ++k)
      xml.ring(200 + k, 100, 500.0 * k, 110, 500.0 * k + 10, "<tag k=\"building\" v=\"yes\"/>");
    const std::string dir = test::fresh_temp_dir(name);
    EXPECT_TRUE(write_text_file(dir + "/in.osm", xml.text()).ok());
    BakeInputs in;
    in.osm_path = dir + "/in.osm";
    in.preset_paths = shipped_preset_paths(test::source_dir());
    in.no_labels = true;
    in.halo_m = 100.0;
    return std::pair{in, dir};
  };
  {
    const auto [in, dir] = inputs("strips_long_building", Parts::both_ends);
    auto plan = plan_bake(in, 2, dir + "/plan", 500.0);
    ASSERT_FALSE(plan.ok());
    const std::string& why = plan.error().message;
    EXPECT_NE(why.find("building osm:way/100 reaches farther than a strip's halo (1000 m)"),
              std::string::npos)
        << why;
    EXPECT_NE(why.find("each build it"), std::string::npos) << why;
    EXPECT_NE(why.find("--halo-m"), std::string::npos) << why;
    EXPECT_FALSE(std::filesystem::exists(dir + "/plan/strips"));
    BakeInputs wide = in;
    wide.halo_m = 3000.0;
    auto same = expect_strips_plan_the_same(wide, 2, 500.0, dir + "/wide");
    ASSERT_TRUE(same.ok()) << same.error().message;
    EXPECT_GE(same->strips, 6u);
  }
  {
    const auto [in, dir] = inputs("strips_long_part", Parts::long_bottom);
    auto plan = plan_bake(in, 2, dir + "/plan", 500.0);
    ASSERT_FALSE(plan.ok());
    EXPECT_NE(plan.error().message.find("strip 0 builds it of 1 part, strip"), std::string::npos)
        << plan.error().message;
  }
  // The strip owning the outline builds it bare, the top strip of its part: refused too.
  const auto [in, dir] = inputs("strips_top_part", Parts::top_only);
  auto plan = plan_bake(in, 2, dir + "/plan", 500.0);
  ASSERT_FALSE(plan.ok());
  EXPECT_NE(plan.error().message.find("building osm:way/100 reaches farther"), std::string::npos)
      << plan.error().message;
}

}  // namespace
}  // namespace berann::bake
