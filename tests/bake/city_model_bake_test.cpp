// City models through the whole bake: Delft's CityJSON alone (no OSM) bakes into a pack whose
// feature table holds its 160 buildings with their surfaces drawn.
#include <gtest/gtest.h>

#include <berann/scene/scene_pack.hpp>
#include "bake/bake_pipeline.hpp"
#include "bake_test_support.hpp"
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
  auto scene = load_scene_pack(in.out_dir, report);
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  EXPECT_EQ(report.tiles_failed, 0u);
  std::size_t from_cityjson = 0;
  for (const auto& f : scene->features) {
    if (f.source_id.rfind("cityjson:", 0) == 0) {
      ++from_cityjson;
      EXPECT_EQ(f.feature_class, FeatureClass::building);
      EXPECT_GT(f.height_m, 0.0) << f.source_id;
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

TEST(CityModelBake, NothingToBakeIsAnError) {
  BakeInputs in;
  in.out_dir = test::fresh_temp_dir("nothing_pack");
  auto baked = bake(in);
  ASSERT_FALSE(baked.ok());
  EXPECT_NE(baked.error().message.find("nothing to bake"), std::string::npos);
}

}  // namespace
}  // namespace berann::bake
