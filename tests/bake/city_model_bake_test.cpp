// City models through the whole bake: Delft's CityJSON alone (no OSM) bakes into a pack whose
// feature table holds its 160 buildings with their surfaces drawn; raised to a real altitude,
// its flat ground (no DEM) is put under its buildings, not at 0 m.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include <berann/scene/scene_pack.hpp>
#include "bake/bake_pipeline.hpp"
#include "bake_test_support.hpp"
#include "citymodel/delft_variants.hpp"
#include "support/temp_dir.hpp"
#include "support/test_data.hpp"

namespace berann::bake {
namespace {

TEST(CityModelBake, DelftCityJsonAloneBakesItsBuildings) {
  BERANN_REQUIRE_DATA(delft, "citymodel/delft.city.json");
  BakeInputs in;
  in.city_model_paths = {delft};
  in.preset_paths = shipped_preset_paths(test::source_dir());
  in.out_dir = test::fresh_temp_dir("delft_pack");
  auto baked = bake(in);
  ASSERT_TRUE(baked.ok()) << baked.error().message;
  EXPECT_NEAR(baked->origin.lat_deg, 52.01, 0.02);
  EXPECT_NEAR(baked->origin.lon_deg, 4.36, 0.02);
  LoadReport report;
  auto scene = load_scene_pack(in.out_dir, report, {.source_ids = true});
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  EXPECT_EQ(report.tiles_failed, 0u);
  std::size_t from_cityjson = 0;
  for (const auto& f : scene->features) {
    if (scene->source_id(f).starts_with("cityjson:")) {
      ++from_cityjson;
      EXPECT_EQ(f.feature_class, FeatureClass::building);
      EXPECT_GT(f.height_m, 0.0) << scene->source_id(f);
    }
  }
  EXPECT_EQ(from_cityjson, 160u);
  std::size_t building_vertices = 0;
  for (const auto& t : scene->tiles) {
    if (t.layer != "G0") continue;
    for (const auto& v : t.mesh.vertices) {
      if (v.feature_class == static_cast<std::uint8_t>(FeatureClass::building)) ++building_vertices;
    }
  }
  EXPECT_GT(building_vertices, 160u * 12u);
}

// Each city model file replaces the buildings before it, OSM's or an earlier file's, whose
// centroid lies in its extent: 60 of Delft's buildings again replace those in their extent; a
// copy 1.5 km east replaces nothing; the same 60 once more replace the first copy's.
TEST(CityModelBake, ALaterFileReplacesTheBuildingsBeforeItInItsExtent) {
  BERANN_REQUIRE_DATA(delft, "citymodel/delft.city.json");
  test::TempDir dir("replacing_files");
  const nlohmann::json doc = test::read_delft(delft);
  const std::string again =
      dir.write("again.city.json", test::spread(doc, std::vector<glm::dvec2>(60)).dump());
  const std::string east =
      dir.write("east.city.json",
                test::spread(doc, std::vector<glm::dvec2>(60, glm::dvec2(1500.0, 0.0))).dump());
  const std::string once_more =
      dir.write("once_more.city.json", test::spread(doc, std::vector<glm::dvec2>(60)).dump());
  // The buildings baked and those replaced.
  const auto baked = [&](std::vector<std::string> files) -> std::pair<std::size_t, std::size_t> {
    BakeInputs in;
    in.city_model_paths = std::move(files);
    in.preset_paths = shipped_preset_paths(test::source_dir());
    in.no_loa = in.no_labels = in.no_tessellation = true;
    in.out_dir = dir.path("pack");
    auto r = bake(in);
    EXPECT_TRUE(r.ok()) << r.error().message;
    if (!r.ok()) return {};
    std::size_t buildings = 0;
    for (const auto& [cls, n] : r->features_per_class)
      if (cls == "building") buildings = n;
    return {buildings, r->report.get("osm_building_replaced_by_city_model")};
  };
  const auto [two, replaced] = baked({delft, again});
  EXPECT_GE(replaced, 60u);
  EXPECT_EQ(two, 160u - replaced + 60u);
  const auto [four, replaced_four] = baked({delft, again, east, once_more});
  EXPECT_EQ(replaced_four, replaced + 60u);
  EXPECT_EQ(four, two + 60u);
}

// Delft raised by 500 m (a Swiss or Bavarian town's altitude), baked without a DEM: the flat
// ground used to stay at 0 m, 500 m under the buildings, and the view showed nothing.
TEST(CityModelBake, FlatGroundStandsUnderACityModelAtItsRealAltitude) {
  BERANN_REQUIRE_DATA(delft, "citymodel/delft.city.json");
  test::TempDir dir("raised_delft");
  BakeInputs in;
  in.city_model_paths = {
      dir.write("raised.city.json", test::raised(test::read_delft(delft), 500.0).dump())};
  in.preset_paths = shipped_preset_paths(test::source_dir());
  in.out_dir = dir.path("pack");
  auto baked = bake(in);
  ASSERT_TRUE(baked.ok()) << baked.error().message;
  LoadReport report;
  auto scene = load_scene_pack(in.out_dir, report);
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  // Each building's lowest vertex, and the ground's heights.
  std::map<std::uint32_t, double> base_of;
  double ground_lo = 1e300, ground_hi = -1e300;
  for (const SceneTile& t : scene->tiles) {
    if (t.layer != kBaseLayer && t.layer != "G0") continue;
    for (const MeshVertex& v : t.mesh.vertices) {
      const double z = t.mesh.origin_enu.z + static_cast<double>(v.position.z);
      if (v.feature_class == static_cast<std::uint8_t>(FeatureClass::building)) {
        auto [it, fresh] = base_of.emplace(v.feature_id, z);
        if (!fresh) it->second = std::min(it->second, z);
      } else if (v.feature_class == static_cast<std::uint8_t>(FeatureClass::ground)) {
        ground_lo = std::min(ground_lo, z);
        ground_hi = std::max(ground_hi, z);
      }
    }
  }
  ASSERT_EQ(base_of.size(), 160u);
  std::vector<double> bases;
  for (const auto& [id, z] : base_of) bases.push_back(z);
  std::sort(bases.begin(), bases.end());
  const double p10 = bases[bases.size() / 10];
  EXPECT_GT(p10, 495.0) << "Delft's bases are near NAP 0 m; raised by 500 m";
  ASSERT_LT(ground_lo, 1e300) << "the pack has a flat ground";
  EXPECT_EQ(ground_lo, ground_hi) << "the ground is flat";
  // One metre under the 10th percentile of the bases (so it never z-fights a footprint).
  EXPECT_NEAR(ground_lo, p10 - 1.0, 0.05);
  EXPECT_GT(scene->bounds_enu.min.z, 490.0);
}

TEST(CityModelBake, NothingToBakeIsAnError) {
  BakeInputs in;
  in.out_dir = test::fresh_temp_dir("nothing_pack");
  auto baked = bake(in);
  ASSERT_FALSE(baked.ok());
  EXPECT_NE(baked.error().message.find("nothing to bake"), std::string::npos);
}

}  // namespace
}  // namespace berann::bake
