// The real city models in ../shared/data/citymodel: Delft (CityJSON 2.0, EPSG:7415) and the
// Den Haag tile as CityJSON 0.8 and CityGML 1.0 (EPSG:28992), which must agree.
#include <gtest/gtest.h>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <fstream>
#include <map>

#include "bake/citymodel/city_model_import.hpp"
#include "bake/dem/zip_archive.hpp"
#include "citymodel/city_model_fixtures.hpp"
#include "support/temp_dir.hpp"
#include "support/test_data.hpp"

namespace berann::test {
namespace {

using bake::Building;
using bake::ImportReport;

TEST(Delft, CityJsonGives160Buildings) {
  BERANN_REQUIRE_DATA(path, "citymodel/delft.city.json");
  auto extent = bake::city_model_extent(path);
  ASSERT_TRUE(extent.ok()) << extent.error().message;
  EXPECT_EQ(extent->crs, "EPSG:7415");
  EXPECT_NEAR(extent->center().lat_deg, 52.0, 0.05);
  EXPECT_NEAR(extent->center().lon_deg, 4.36, 0.05);

  LocalFrame frame(extent->center());
  ImportReport report;
  auto buildings = bake::import_cityjson(path, frame, report);
  ASSERT_TRUE(buildings.ok()) << buildings.error().message;
  EXPECT_EQ(buildings->size(), 160u) << report.summary();
  EXPECT_EQ(report.get("skipped:Road"), 143u);
  EXPECT_EQ(report.get("skipped:PlantCover"), 126u);
  for (const Building& b : *buildings) {
    ASSERT_FALSE(b.parts.empty()) << b.source_id;
    EXPECT_GT(footprint_area_m2(b), 1.0) << b.source_id;
    EXPECT_FALSE(b.surfaces.empty()) << b.source_id;
    // The tile is about 520 m x 330 m around the frame origin.
    EXPECT_LT(glm::length(footprint_centroid(b)), 400.0) << b.source_id;
    for (const bake::BuildingPart& p : b.parts) {
      EXPECT_GE(p.height_m, 0.0);
      EXPECT_LT(p.height_m, 40.0);
    }
  }
}

// Unzips the Den Haag tile's two files into `dir` (never into the project); each is about
// 24 MB.
constexpr std::uint64_t kMaxEntryBytes = 64u << 20;
bool unzip_den_haag(const std::string& zip, const TempDir& dir, std::string& json, std::string& gml,
                    std::string& why) {
  for (const auto& [name, out] : {std::pair{std::string("DenHaag/DenHaag_01.json"), &json},
                                  std::pair{std::string("DenHaag/DenHaag_01.xml"), &gml}}) {
    auto bytes = bake::read_zip_entry(
        zip, [&](const std::string& e) { return e == name; }, name, kMaxEntryBytes);
    if (!bytes) {
      why = bytes.error().message;
      return false;
    }
    *out = dir.path(name.substr(name.find('/') + 1));
    std::ofstream(*out, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes->data()),
               static_cast<std::streamsize>(bytes->size()));
  }
  return true;
}

TEST(DenHaag, CityGmlAndCityJsonFootprintsAgree) {
  BERANN_REQUIRE_DATA(zip, "citymodel/DenHaag_01.zip");
  TempDir dir;
  std::string json, gml, why;
  ASSERT_TRUE(unzip_den_haag(zip, dir, json, gml, why)) << why;

  auto extent = bake::city_model_extent(gml);
  ASSERT_TRUE(extent.ok()) << extent.error().message;
  EXPECT_EQ(extent->crs, "EPSG:28992");
  EXPECT_NEAR(extent->center().lat_deg, 52.08, 0.05);
  LocalFrame frame(extent->center());

  // The CityJSON 0.8 file names no CRS: the README (and the GML twin) say EPSG:28992.
  ImportReport json_report, gml_report;
  auto from_json = bake::import_cityjson(json, frame, json_report);
  ASSERT_FALSE(from_json.ok());
  EXPECT_NE(from_json.error().message.find("names no CRS"), std::string::npos);
  from_json =
      bake::import_cityjson(json, frame, json_report, bake::CityModelOptions{"EPSG:28992", ""});
  ASSERT_TRUE(from_json.ok()) << from_json.error().message;
  auto from_gml = bake::import_citygml(gml, frame, gml_report);
  ASSERT_TRUE(from_gml.ok()) << from_gml.error().message;

  EXPECT_EQ(from_json->size(), 844u) << json_report.summary();
  EXPECT_EQ(from_gml->size(), 844u) << gml_report.summary();
  EXPECT_EQ(json_report.get("building_part"), 1653u);
  EXPECT_EQ(gml_report.get("building_part"), 1653u);
  EXPECT_EQ(json_report.get("skipped:TINRelief"), 1u);

  std::map<std::string, const Building*> by_id;
  for (const Building& b : *from_json) by_id[b.source_id.substr(sizeof("cityjson:") - 1)] = &b;
  std::size_t matched = 0;
  double worst_m = 0.0;
  for (const Building& g : *from_gml) {
    const auto it = by_id.find(g.source_id.substr(sizeof("citygml:") - 1));
    if (it == by_id.end()) {
      ADD_FAILURE() << g.source_id << " has no CityJSON twin";
      continue;
    }
    ++matched;
    const double d = glm::distance(footprint_centroid(g), footprint_centroid(*it->second));
    worst_m = std::max(worst_m, d);
    EXPECT_LT(d, 0.5) << g.source_id;
    EXPECT_NEAR(footprint_area_m2(g), footprint_area_m2(*it->second), 0.01 * footprint_area_m2(g))
        << g.source_id;
  }
  EXPECT_EQ(matched, 844u);
  RecordProperty("worst_centroid_distance_m", std::to_string(worst_m));
}

}  // namespace
}  // namespace berann::test
