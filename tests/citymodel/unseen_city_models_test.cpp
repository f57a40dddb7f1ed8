// City models as a new user brings them, made at test time from Delft's CityJSON: moved to
// Tokyo and written in geographic CRSs (EPSG:6697 as Japan's PLATEAU writes it, 4979, 4326)
// with either axis order, as CityGML and CityJSON, which must import to the same buildings as
// the original; and the formats the importers do not read (CityGML 3.0, CityJSON Lines),
// which must be refused with a message saying so.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include <glm/geometric.hpp>

#include "bake/citymodel/city_model_import.hpp"
#include "citymodel/city_model_fixtures.hpp"
#include "citymodel/delft_variants.hpp"
#include "support/temp_dir.hpp"
#include "support/test_data.hpp"

namespace berann::test {
namespace {

using bake::Building;
using bake::ImportReport;

const GeoPoint kTokyo{35.6812, 139.7671, 0.0};  // Tokyo station
constexpr double kRaise_m = 40.0;

struct Variant {
  const char* name;
  bool gml;
  const char* srs;
  AxisOrder order;
  bool against_authority;  // the order is not the CRS's own (found from the coordinates)
};

void PrintTo(const Variant& v, std::ostream* os) {
  *os << v.name;
}

class MovedDelft : public ::testing::TestWithParam<Variant> {};

// The moved model imports to the original's buildings: the same footprints at the same ENU
// offsets from the frame origin, 40 m higher.
TEST_P(MovedDelft, ImportsToTheOriginalBuildings) {
  const Variant& v = GetParam();
  BERANN_REQUIRE_DATA(path, "citymodel/delft.city.json");
  const nlohmann::json delft = read_delft(path);
  TempDir dir("moved_delft");
  const Move move{kTokyo, kRaise_m};
  const std::string file =
      v.gml ? dir.write("tokyo.gml", moved_citygml(delft, move, v.srs, v.order))
            : dir.write("tokyo.city.json", moved_cityjson(delft, move, v.srs, v.order));

  auto extent = bake::city_model_extent(file);
  ASSERT_TRUE(extent.ok()) << extent.error().message;
  EXPECT_NEAR(extent->center().lat_deg, kTokyo.lat_deg, 0.01);
  EXPECT_NEAR(extent->center().lon_deg, kTokyo.lon_deg, 0.01);

  const LocalFrame delft_frame(delft_origin()), tokyo_frame(kTokyo);
  ImportReport original_report, report;
  auto original = bake::import_cityjson(path, delft_frame, original_report);
  ASSERT_TRUE(original.ok()) << original.error().message;
  auto moved = bake::import_city_model(file, tokyo_frame, report);
  ASSERT_TRUE(moved.ok()) << moved.error().message;
  ASSERT_EQ(moved->size(), 160u) << report.summary();
  EXPECT_EQ(report.get("crs:axis_order_from_data"), v.against_authority ? 1u : 0u)
      << report.summary();

  std::map<std::string, const Building*> by_id;
  for (const Building& b : *original) by_id[b.source_id.substr(b.source_id.find(':') + 1)] = &b;
  double worst_m = 0.0;
  for (const Building& b : *moved) {
    const auto it = by_id.find(b.source_id.substr(b.source_id.find(':') + 1));
    ASSERT_NE(it, by_id.end()) << b.source_id;
    const Building& o = *it->second;
    const double d = glm::distance(footprint_centroid(b), footprint_centroid(o));
    worst_m = std::max(worst_m, d);
    EXPECT_LT(d, 0.05) << b.source_id;
    EXPECT_NEAR(footprint_area_m2(b), footprint_area_m2(o), 0.005 * footprint_area_m2(o))
        << b.source_id;
    ASSERT_FALSE(b.parts.empty());
    EXPECT_NEAR(b.parts[0].height_m, o.parts[0].height_m, 0.05) << b.source_id;
    EXPECT_NEAR(std::stod(b.tags.at("base_z_m")), std::stod(o.tags.at("base_z_m")) + kRaise_m, 0.05)
        << b.source_id;
  }
  RecordProperty("worst_centroid_distance_m", std::to_string(worst_m));
}

INSTANTIATE_TEST_SUITE_P(
    Crs, MovedDelft,
    ::testing::Values(
        // PLATEAU: JGD2011 + JGD2011 height, latitude first.
        Variant{"gml_6697", true, "http://www.opengis.net/def/crs/EPSG/0/6697", AxisOrder::lat_lon,
                false},
        Variant{"gml_6697_lon_first", true, "http://www.opengis.net/def/crs/EPSG/0/6697",
                AxisOrder::lon_lat, true},
        Variant{"gml_4979", true, "urn:ogc:def:crs:EPSG::4979", AxisOrder::lat_lon, false},
        Variant{"gml_4326", true, "EPSG:4326", AxisOrder::lat_lon, false},
        Variant{"json_4979_lon_first", false, "https://www.opengis.net/def/crs/EPSG/0/4979",
                AxisOrder::lon_lat, true},
        Variant{"json_6697", false, "https://www.opengis.net/def/crs/EPSG/0/6697",
                AxisOrder::lat_lon, false}));

// Where the coordinates cannot tell (Delft: 52 N, 4 E, both within +-90), the CRS's own order
// holds, and an explicit axis order overrides it.
TEST(MovedDelft, AmbiguousCoordinatesFollowTheCrsOrAnExplicitOrder) {
  BERANN_REQUIRE_DATA(path, "citymodel/delft.city.json");
  const nlohmann::json delft = read_delft(path);
  TempDir dir("delft_4979");
  const std::string srs = "http://www.opengis.net/def/crs/EPSG/0/4979";
  const Move stay{delft_origin(), 0.0};
  const std::string lat_first =
      dir.write("lat.gml", moved_citygml(delft, stay, srs, AxisOrder::lat_lon));
  const std::string lon_first =
      dir.write("lon.gml", moved_citygml(delft, stay, srs, AxisOrder::lon_lat));
  auto extent = bake::city_model_extent(lat_first);
  ASSERT_TRUE(extent.ok()) << extent.error().message;
  EXPECT_NEAR(extent->center().lat_deg, 52.01, 0.01);
  bake::CityModelOptions options;
  options.axis_order = "lon,lat";
  extent = bake::city_model_extent(lon_first, options);
  ASSERT_TRUE(extent.ok()) << extent.error().message;
  EXPECT_NEAR(extent->center().lat_deg, 52.01, 0.01);
  EXPECT_NEAR(extent->center().lon_deg, 4.36, 0.01);
  // Read in the CRS's order, the longitude-first file lands in the Indian Ocean (4 N, 52 E).
  extent = bake::city_model_extent(lon_first);
  ASSERT_TRUE(extent.ok()) << extent.error().message;
  EXPECT_NEAR(extent->center().lat_deg, 4.36, 0.01);
  options.axis_order = "north,east";
  extent = bake::city_model_extent(lon_first, options);
  ASSERT_FALSE(extent.ok());
  EXPECT_EQ(extent.error().message,
            lon_first + ": axis order 'north,east': expected \"lat,lon\" or \"lon,lat\"");
}

TEST(CityModelFormats, CityGml3IsRefusedWithAClearMessage) {
  TempDir dir("citygml3");
  std::string gml = box_citygml("2.0");
  for (std::size_t at = 0; (at = gml.find("citygml/2.0", at)) != std::string::npos;)
    gml.replace(at, 11, "citygml/3.0");
  const std::string path = dir.write("v3.gml", gml);
  const std::string expected =
      path +
      ": CityGML 3.0 (http://www.opengis.net/citygml/3.0) is not supported: Berann reads "
      "CityGML 1.0 and 2.0 and CityJSON; convert the model to CityGML 2.0 or CityJSON first";
  const LocalFrame frame(delft_origin());
  ImportReport report;
  auto buildings = bake::import_city_model(path, frame, report);
  ASSERT_FALSE(buildings.ok());
  EXPECT_EQ(buildings.error().message, expected);
  auto extent = bake::city_model_extent(path);
  ASSERT_FALSE(extent.ok());
  EXPECT_EQ(extent.error().message, expected);
}

TEST(CityModelFormats, CityJsonLinesAreRefusedWithAClearMessage) {
  TempDir dir("cityjsonseq");
  const std::string seq =
      R"({"type":"CityJSON","version":"2.0","transform":{"scale":[0.001,0.001,0.001],)"
      R"("translate":[85000,447500,0]},"metadata":{"referenceSystem":)"
      R"("https://www.opengis.net/def/crs/EPSG/0/7415"},"CityObjects":{},"vertices":[]})"
      "\n"
      R"({"type":"CityJSONFeature","id":"a","CityObjects":{"a":{"type":"Building"}},"vertices":[]})"
      "\n";
  const std::string path = dir.write("tile.city.jsonl", seq);
  const LocalFrame frame(delft_origin());
  ImportReport report;
  auto buildings = bake::import_city_model(path, frame, report);
  ASSERT_FALSE(buildings.ok());
  EXPECT_EQ(buildings.error().message,
            path +
                ": CityJSON Lines (CityJSONSeq: a \"CityJSON\" header line, then one "
                "\"CityJSONFeature\" a line) is not supported; collect it into one CityJSON file "
                "first (cjseq collect)");
  // Two CityJSON objects that are not a sequence stay a plain JSON error.
  const std::string twice = dir.write("twice.json", box_cityjson(R"("version": "2.0")") + "\n" +
                                                        box_cityjson(R"("version": "2.0")"));
  buildings = bake::import_city_model(twice, frame, report);
  ASSERT_FALSE(buildings.ok());
  EXPECT_NE(buildings.error().message.find("not valid JSON"), std::string::npos)
      << buildings.error().message;
}

}  // namespace
}  // namespace berann::test
