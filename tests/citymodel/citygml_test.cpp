// CityGML import on tiny files written here: the box of city_model_fixtures in CityGML 1.0 and
// 2.0 agrees with its CityJSON twin; broken files are errors naming the file.
#include <gtest/gtest.h>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "bake/citymodel/city_model_import.hpp"
#include "citymodel/city_model_fixtures.hpp"
#include "support/temp_dir.hpp"

namespace berann::test {
namespace {

using bake::Building;
using bake::ImportReport;

class CityGmlBox : public ::testing::TestWithParam<const char*> {};

TEST_P(CityGmlBox, MatchesTheCityJsonBox) {
  TempDir dir;
  const std::string gml = dir.write("box.gml", box_citygml(GetParam()));
  const std::string json = dir.write(
      "box.city.json", box_cityjson(
                           R"("version": "2.0", "metadata": {"referenceSystem": "EPSG:28992"},
         "transform": {"scale": [0.001, 0.001, 0.001], "translate": [85000, 447500, 0]})"));
  LocalFrame frame(delft_origin());
  ImportReport gml_report, json_report;
  auto from_gml = bake::import_citygml(gml, frame, gml_report);
  auto from_json = bake::import_cityjson(json, frame, json_report);
  ASSERT_TRUE(from_gml.ok()) << from_gml.error().message;
  ASSERT_TRUE(from_json.ok()) << from_json.error().message;
  ASSERT_EQ(from_gml->size(), 1u);
  const Building& b = from_gml.value()[0];
  EXPECT_EQ(b.source_id, "citygml:box");
  ASSERT_EQ(b.parts.size(), 1u) << "the GroundSurface is the footprint";
  EXPECT_EQ(b.surfaces.size(), 12u);
  EXPECT_NEAR(footprint_area_m2(b), footprint_area_m2(from_json.value()[0]), 1e-6);
  EXPECT_NEAR(glm::distance(footprint_centroid(b), footprint_centroid(from_json.value()[0])), 0.0,
              1e-6);
  EXPECT_NEAR(b.parts[0].height_m, 10.0, kCurvatureSlack_m);
  EXPECT_NEAR(surface_area_m2(b), 600.0, 0.1);
  EXPECT_EQ(gml_report.get("building"), 1u);
}

INSTANTIATE_TEST_SUITE_P(Versions, CityGmlBox, ::testing::Values("1.0", "2.0"));

TEST(CityGml, TheHighestLodIsUsed) {
  // The box's LoD2 surfaces plus an LoD1 roof 5 m higher: only the LoD2 faces are kept.
  std::string text = box_citygml("2.0");
  const std::string lod1_roof =
      "<bldg:lod1MultiSurface><gml:MultiSurface><gml:surfaceMember><gml:Polygon><gml:exterior>"
      "<gml:LinearRing><gml:posList srsDimension=\"3\">85000 447500 15 85010 447500 15 "
      "85010 447510 15 85000 447510 15 85000 447500 15</gml:posList></gml:LinearRing>"
      "</gml:exterior></gml:Polygon></gml:surfaceMember></gml:MultiSurface>"
      "</bldg:lod1MultiSurface>";
  const std::string building = R"(<bldg:Building gml:id="box">)";
  text.insert(text.find(building) + building.size(), lod1_roof);
  TempDir dir;
  LocalFrame frame(delft_origin());
  ImportReport report;
  auto buildings = bake::import_citygml(dir.write("lods.gml", text), frame, report);
  ASSERT_TRUE(buildings.ok()) << buildings.error().message;
  EXPECT_EQ(buildings.value()[0].surfaces.size(), 12u);
  EXPECT_NEAR(buildings.value()[0].parts[0].height_m, 10.0, kCurvatureSlack_m);
}

TEST(CityGml, ExtentComesFromTheEnvelope) {
  TempDir dir;
  const std::string gml = dir.write("box.gml", box_citygml("2.0"));
  auto extent = bake::city_model_extent(gml);
  ASSERT_TRUE(extent.ok()) << extent.error().message;
  EXPECT_EQ(extent->crs, "EPSG:28992");
  EXPECT_NEAR(extent->max_lat_deg - extent->min_lat_deg, 0.00009, 0.00002);
  EXPECT_NEAR(extent->center().lon_deg, 4.36, 0.1);
}

TEST(CityGml, ExtentWithoutEnvelopeComesFromTheGeometry) {
  TempDir dir;
  const bake::CityModelOptions rd{"EPSG:28992", ""};
  auto declared = bake::city_model_extent(dir.write("env.gml", box_citygml("2.0")));
  auto measured =
      bake::city_model_extent(dir.write("bare.gml", box_citygml("2.0", false, false)), rd);
  ASSERT_TRUE(declared.ok()) << declared.error().message;
  ASSERT_TRUE(measured.ok()) << measured.error().message;
  EXPECT_NEAR(measured->min_lat_deg, declared->min_lat_deg, 1e-9);
  EXPECT_NEAR(measured->max_lon_deg, declared->max_lon_deg, 1e-9);
  EXPECT_NEAR(measured->max_alt_m, 10.0, 1e-9);
}

TEST(CityGml, ExtentWithoutModelEnvelopeIsNotTheFirstBuildingsBox) {
  // Two boxes 100 m apart, no CityModel/boundedBy; the first box has its own gml:Envelope
  // (its box, not the file's), which also carries the file's only srsName.
  std::string text = box_citygml("2.0", true, false);
  const std::string open = "<core:cityObjectMember>";
  const std::string close = "</core:cityObjectMember>";
  const std::size_t at = text.find(open);
  std::string second = text.substr(at, text.find(close) + close.size() - at);
  second.replace(second.find("gml:id=\"box\""), 12, "gml:id=\"far\"");
  for (const auto& [from, to] :
       {std::pair{"85000.000 ", "85100.000 "}, std::pair{"85010.000 ", "85110.000 "}})
    for (std::size_t p = second.find(from); p != std::string::npos; p = second.find(from, p + 10))
      second.replace(p, 10, to);
  text.insert(text.find(close) + close.size(), second);
  const std::string building = R"(<bldg:Building gml:id="box">)";
  text.insert(text.find(building) + building.size(),
              R"(<gml:boundedBy><gml:Envelope srsName="urn:ogc:def:crs:EPSG::28992">)"
              "<gml:lowerCorner>85000 447500 0</gml:lowerCorner>"
              "<gml:upperCorner>85010 447510 10</gml:upperCorner></gml:Envelope></gml:boundedBy>");
  TempDir dir;
  const std::string path = dir.write("two.gml", text);
  auto extent = bake::city_model_extent(path);
  ASSERT_TRUE(extent.ok()) << extent.error().message;
  EXPECT_EQ(extent->crs, "EPSG:28992") << "the object's srsName when the model has none";
  // 110 m east-west at 52 deg N: 110 / (111,320 m cos 52 deg) = 0.00160 deg.
  EXPECT_NEAR(extent->max_lon_deg - extent->min_lon_deg, 0.00160, 0.00002);
  EXPECT_NEAR(extent->max_lat_deg - extent->min_lat_deg, 0.00009, 0.00002);

  LocalFrame frame(delft_origin());
  ImportReport report;
  auto buildings = bake::import_citygml(path, frame, report);
  ASSERT_TRUE(buildings.ok()) << buildings.error().message;
  ASSERT_EQ(buildings->size(), 2u);
  EXPECT_NEAR(
      footprint_centroid(buildings.value()[1]).x - footprint_centroid(buildings.value()[0]).x,
      100.0, 0.1);
}

TEST(CityGml, NoSrsNeedsTheFallback) {
  TempDir dir;
  const std::string gml = dir.write("nosrs.gml", box_citygml("2.0", false));
  LocalFrame frame(delft_origin());
  ImportReport report;
  auto missing = bake::import_citygml(gml, frame, report);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().message,
            gml +
                ": the file names no CRS; give it (berann-bake "
                "--citymodel-crs EPSG:28992, CityModelOptions::crs_if_missing)");
  auto filled = bake::import_citygml(gml, frame, report, bake::CityModelOptions{"EPSG:28992", ""});
  ASSERT_TRUE(filled.ok()) << filled.error().message;
  EXPECT_EQ(filled->size(), 1u);
}

struct BadGml {
  const char* name;
  std::string text;
  std::string expected;
};

class CityGmlError : public ::testing::TestWithParam<BadGml> {};

TEST_P(CityGmlError, NamesFileAndWhat) {
  TempDir dir;
  const std::string path = dir.write("bad.gml", GetParam().text);
  LocalFrame frame(delft_origin());
  ImportReport report;
  auto result = bake::import_citygml(path, frame, report);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.error().message.find(path + ": " + GetParam().expected), 0u)
      << result.error().message;
}

INSTANTIATE_TEST_SUITE_P(
    BadFiles, CityGmlError,
    ::testing::Values(BadGml{"truncated", box_citygml("2.0").substr(0, 700),
                             "not a valid CityGML file"},
                      BadGml{"not_xml", "this is not xml at all", "not a valid CityGML file"},
                      // Found by the citygml fuzzer (Xerces leaked on it).
                      BadGml{"xml_version_0",
                             [] {
                               std::string text = box_citygml("2.0");
                               return text.replace(text.find("version=\"1.0\""), 13,
                                                   "version=\"0.0\"");
                             }(),
                             "not a valid CityGML file: line 1: XML version \"0.0\", expected "
                             "1.0 or 1.1"},
                      BadGml{"unknown_srs",
                             [] {
                               std::string text = box_citygml("2.0");
                               return text.replace(text.find("EPSG::28992"), 11, "EPSG::999999");
                             }(),
                             "unknown CRS 'urn:ogc:def:crs:EPSG::999999'"}),
    [](const ::testing::TestParamInfo<BadGml>& p) { return std::string(p.param.name); });

TEST(CityModel, FormatIsSniffedFromContent) {
  TempDir dir;
  LocalFrame frame(delft_origin());
  ImportReport report;
  const std::string gml = dir.write("model.dat", box_citygml("2.0"));
  auto a = bake::import_city_model(gml, frame, report);
  ASSERT_TRUE(a.ok()) << a.error().message;
  EXPECT_EQ(a.value()[0].source_id, "citygml:box");
  const std::string junk = dir.write("junk.dat", "PK\x03\x04 zip bytes");
  auto b = bake::import_city_model(junk, frame, report);
  ASSERT_FALSE(b.ok());
  EXPECT_EQ(b.error().message, junk + ": neither CityJSON (a JSON object) nor CityGML (XML)");
}

}  // namespace
}  // namespace berann::test
