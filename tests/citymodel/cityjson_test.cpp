// CityJSON import on tiny files written here: versions and CRS spellings, geometry types,
// holes, parts, LoD choice and the error paths by their messages.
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

const char* kTransform =
    R"("transform": {"scale": [0.001, 0.001, 0.001], "translate": [85000, 447500, 0]})";

std::string header(const std::string& version, const std::string& crs_member) {
  return R"("version": ")" + version + R"(", )" + crs_member + ", " + kTransform;
}

// The header most tests use: RD New by its short name.
std::string rd_header(const std::string& version = "2.0") {
  return header(version, R"("metadata": {"referenceSystem": "EPSG:28992"})");
}

struct Imported {
  Result<std::vector<Building>> buildings;
  ImportReport report;
};

Imported import_text(const std::string& json, const bake::CityModelOptions& options = {}) {
  TempDir dir;
  const std::string path = dir.write("model.city.json", json);
  LocalFrame frame(delft_origin());
  Imported out{Error{}, {}};
  out.buildings = bake::import_cityjson(path, frame, out.report, options);
  return out;
}

// Where the box's SW corner lands in the test frame (from the 2.0 file, the reference).
glm::dvec2 reference_corner() {
  static const glm::dvec2 corner = [] {
    Imported r = import_text(box_cityjson(header(
        "2.0",
        R"("metadata": {"referenceSystem": "https://www.opengis.net/def/crs/EPSG/0/28992"})")));
    glm::dvec2 c(1e300);
    for (const glm::dvec2& p : r.buildings.value()[0].parts[0].footprint.outer) c = glm::min(c, p);
    return c;
  }();
  return corner;
}

struct CrsCase {
  const char* name;
  std::string version;
  std::string crs_member;
};

class CityJsonCrsSpelling : public ::testing::TestWithParam<CrsCase> {};

TEST_P(CityJsonCrsSpelling, GivesTheSameBox) {
  const CrsCase& c = GetParam();
  Imported r = import_text(box_cityjson(header(c.version, c.crs_member)));
  ASSERT_TRUE(r.buildings.ok()) << r.buildings.error().message;
  ASSERT_EQ(r.buildings->size(), 1u);
  const Building& b = r.buildings.value()[0];
  EXPECT_EQ(b.source_id, "cityjson:box");
  EXPECT_EQ(b.name, "Box");
  EXPECT_EQ(b.height_source, bake::HeightSource::model);
  ASSERT_EQ(b.parts.size(), 1u);
  // RD New's scale factor near Delft is 0.99991..0.99992, so 100 m^2 shrinks a little.
  EXPECT_NEAR(footprint_area_m2(b), 100.0, 0.05);
  EXPECT_NEAR(b.parts[0].height_m, 10.0, kCurvatureSlack_m);
  EXPECT_NEAR(b.parts[0].min_height_m, 0.0, 1e-9);
  EXPECT_EQ(b.surfaces.size(), 12u);
  EXPECT_NEAR(surface_area_m2(b), 600.0, 0.1);
  glm::dvec2 corner(1e300);
  for (const glm::dvec2& p : b.parts[0].footprint.outer) corner = glm::min(corner, p);
  EXPECT_NEAR(glm::distance(corner, reference_corner()), 0.0, 1e-3);
  // Near the frame origin (Delft centre), a few hundred metres away at most.
  EXPECT_LT(glm::length(corner), 2000.0);
}

INSTANTIATE_TEST_SUITE_P(
    Versions, CityJsonCrsSpelling,
    ::testing::Values(
        CrsCase{
            "v2_0_url", "2.0",
            R"("metadata": {"referenceSystem": "https://www.opengis.net/def/crs/EPSG/0/28992"})"},
        CrsCase{
            "v1_1_url_compound", "1.1",
            R"("metadata": {"referenceSystem": "https://www.opengis.net/def/crs/EPSG/0/7415"})"},
        CrsCase{"v1_0_urn", "1.0",
                R"("metadata": {"referenceSystem": "urn:ogc:def:crs:EPSG::7415"})"},
        CrsCase{"v0_8_epsg_number", "0.8", R"("metadata": {"crs": {"epsg": 28992}})"},
        CrsCase{"v0_6_top_level_crs", "0.6", R"("CRS": "EPSG:28992")"}),
    [](const ::testing::TestParamInfo<CrsCase>& p) { return std::string(p.param.name); });

TEST(CityJson, WindingIsNormalisedAndSurfacesFaceOutward) {
  Imported r = import_text(box_cityjson(rd_header()));
  ASSERT_TRUE(r.buildings.ok());
  const Building& b = r.buildings.value()[0];
  // Outward normals: every triangle's normal points away from the box centre.
  glm::dvec3 centre(0.0);
  for (const bake::Triangle& t : b.surfaces) centre += (t.a + t.b + t.c) / 3.0;
  centre /= static_cast<double>(b.surfaces.size());
  for (const bake::Triangle& t : b.surfaces) {
    const glm::dvec3 n = glm::cross(t.b - t.a, t.c - t.a);
    EXPECT_GT(glm::dot(n, (t.a + t.b + t.c) / 3.0 - centre), 0.0);
  }
  EXPECT_EQ(b.tags.at("base_z_m").substr(0, 4), "-0.0") << "ground z near 0 m NAP minus curvature";
}

TEST(CityJson, HolesAreKeptInFacesAndFootprints) {
  // A 10 x 10 flat MultiSurface ground face with a 4 x 4 courtyard, and its roof with the hole.
  const std::string vertices =
      "[[0,0,0],[10000,0,0],[10000,10000,0],[0,10000,0],"
      "[3000,3000,0],[3000,7000,0],[7000,7000,0],[7000,3000,0],"
      "[0,0,5000],[10000,0,5000],[10000,10000,5000],[0,10000,5000],"
      "[3000,3000,5000],[3000,7000,5000],[7000,7000,5000],[7000,3000,5000]]";
  const std::string objects = R"({"court": {"type": "Building", "geometry": [{
    "type": "MultiSurface", "lod": 2,
    "boundaries": [[[0,3,2,1],[4,7,6,5]], [[8,9,10,11],[12,13,14,15]]],
    "semantics": {"surfaces": [{"type": "GroundSurface"}, {"type": "RoofSurface"}], "values": [0, 1]}}]}})";
  Imported r = import_text(box_cityjson(rd_header(), objects, vertices));
  ASSERT_TRUE(r.buildings.ok()) << r.buildings.error().message;
  const Building& b = r.buildings.value()[0];
  ASSERT_EQ(b.parts.size(), 1u);
  ASSERT_EQ(b.parts[0].footprint.holes.size(), 1u);
  EXPECT_NEAR(footprint_area_m2(b), 84.0, 0.05);
  EXPECT_NEAR(surface_area_m2(b), 2 * 84.0, 0.1);
  EXPECT_NEAR(b.parts[0].height_m, 5.0, kCurvatureSlack_m);
}

TEST(CityJson, GroundSemanticsDecideTheFootprint) {
  // A 10 x 10 ground face wound the wrong way (looking up) under a 12 x 12 overhanging roof:
  // with semantics the footprint is the ground (100 m^2), without them the faces looking up.
  const std::string vertices =
      "[[0,0,0],[10000,0,0],[10000,10000,0],[0,10000,0],"
      "[-1000,-1000,5000],[11000,-1000,5000],[11000,11000,5000],[-1000,11000,5000]]";
  const std::string geometry = R"("type": "MultiSurface", "lod": 2,
      "boundaries": [[[0,1,2,3]], [[4,5,6,7]]])";
  const std::string semantics =
      R"(, "semantics": {"surfaces": [{"type": "GroundSurface"}, {"type": "RoofSurface"}],
                         "values": [0, 1]})";
  for (const bool with_semantics : {true, false}) {
    const std::string objects = R"({"eaves": {"type": "Building", "geometry": [{)" + geometry +
                                (with_semantics ? semantics : "") + "}]}}";
    Imported r = import_text(box_cityjson(rd_header(), objects, vertices));
    ASSERT_TRUE(r.buildings.ok()) << r.buildings.error().message;
    EXPECT_NEAR(footprint_area_m2(r.buildings.value()[0]), with_semantics ? 100.0 : 144.0, 0.05)
        << (with_semantics ? "with" : "without") << " semantics";
  }
}

TEST(CityJson, PartsBelongToTheirBuildingHoweverLinked) {
  // 1.x: "children" on the parent and "parents" on the part; 0.8: only "parent" on the part.
  const std::string solid =
      R"([{"type": "Solid", "lod": 1, "boundaries": [[[[0,3,2,1]], [[4,5,6,7]],
      [[0,1,5,4]], [[1,2,6,5]], [[2,3,7,6]], [[3,0,4,7]]]]}])";
  const std::string linked_both_ways = R"({"b": {"type": "Building", "children": ["p"]},
      "p": {"type": "BuildingPart", "parents": ["b"], "geometry": )" +
                                       solid + "}}";
  const std::string linked_by_parent = R"({"b": {"type": "Building"},
      "p": {"type": "BuildingPart", "parent": "b", "geometry": )" +
                                       solid + "}}";
  for (const std::string& objects : {linked_both_ways, linked_by_parent}) {
    Imported r = import_text(box_cityjson(rd_header("1.0"), objects));
    ASSERT_TRUE(r.buildings.ok()) << r.buildings.error().message;
    ASSERT_EQ(r.buildings->size(), 1u) << objects;
    EXPECT_EQ(r.buildings.value()[0].source_id, "cityjson:b");
    EXPECT_EQ(r.report.get("building_part"), 1u);
    EXPECT_EQ(r.report.get("building_part:orphan"), 0u);
    EXPECT_NEAR(footprint_area_m2(r.buildings.value()[0]), 100.0, 0.05);
  }
}

TEST(CityJson, TheHighestLodIsUsed) {
  // LoD1: the box; LoD2: only its roof, 5 m higher. The LoD2 geometry must win.
  const std::string vertices =
      "[[0,0,0],[10000,0,0],[10000,10000,0],[0,10000,0],"
      "[0,0,10000],[10000,0,10000],[10000,10000,10000],[0,10000,10000],"
      "[0,0,15000],[10000,0,15000],[10000,10000,15000],[0,10000,15000]]";
  const std::string objects = R"({"box": {"type": "Building", "geometry": [
    {"type": "Solid", "lod": "1", "boundaries": [[[[0,3,2,1]], [[4,5,6,7]], [[0,1,5,4]], [[1,2,6,5]], [[2,3,7,6]], [[3,0,4,7]]]]},
    {"type": "MultiSurface", "lod": "2.2", "boundaries": [[[8,9,10,11]]]}]}})";
  Imported r = import_text(box_cityjson(rd_header("1.1"), objects, vertices));
  ASSERT_TRUE(r.buildings.ok());
  const Building& b = r.buildings.value()[0];
  EXPECT_EQ(b.surfaces.size(), 2u);
  EXPECT_NEAR(footprint_area_m2(b), 100.0, 0.05) << "the roof, seen from above";
}

TEST(CityJson, MissingVertexIndexDropsTheFaceAndNamesIt) {
  // Two buildings; the second's roof names vertex 99 of 8.
  const std::string objects =
      R"({"good": {"type": "Building", "geometry": [{"type": "MultiSurface", "lod": 1,
      "boundaries": [[[0,3,2,1]]]}]},
    "bad": {"type": "Building", "geometry": [{"type": "MultiSurface", "lod": 1,
      "boundaries": [[[4,5,6,99]]]}]}})";
  TempDir dir;
  const std::string path = dir.write("broken.city.json", box_cityjson(rd_header(), objects));
  LocalFrame frame(delft_origin());
  ImportReport report;
  auto buildings = bake::import_cityjson(path, frame, report);
  ASSERT_TRUE(buildings.ok()) << "one bad face must not lose the good building";
  ASSERT_EQ(buildings->size(), 1u);
  EXPECT_EQ(buildings.value()[0].source_id, "cityjson:good");
  EXPECT_EQ(report.get("rejected:face:bad_vertex_index"), 1u);
  EXPECT_EQ(report.get("rejected:building:no_geometry"), 1u);
  ASSERT_GE(report.warnings.size(), 2u);
  EXPECT_EQ(report.warnings[0],
            path +
                ": CityObjects.bad.geometry[0].boundaries[0][0][3]: vertex index 99 out of "
                "range (the file has 8 vertices), face dropped");
  EXPECT_EQ(report.warnings[1].find(path + ": cityjson:bad: no usable faces"), 0u);
}

TEST(CityJson, MalformedBoundariesAreWarnedAboutByTheirPath) {
  // One good face among a surface that is a number, indices that are a string, negative, a
  // fraction, and an empty surface; an id that is no identifier is quoted in the path.
  const std::string objects = R"({"NL.Pand.1": {"type": "Building", "geometry": [
    {"type": "MultiSurface", "lod": 1,
     "boundaries": [[[0,3,2,1]], 7, [["4",5,6,7]], [[4,5,6,-1]], [[4,5,6,7.5]], []]}]}})";
  TempDir dir;
  const std::string path = dir.write("boundaries.city.json", box_cityjson(rd_header(), objects));
  LocalFrame frame(delft_origin());
  ImportReport report;
  auto buildings = bake::import_cityjson(path, frame, report);
  ASSERT_TRUE(buildings.ok()) << buildings.error().message;
  ASSERT_EQ(buildings->size(), 1u);
  EXPECT_EQ(report.get("rejected:geometry:malformed"), 2u);
  EXPECT_EQ(report.get("rejected:face:bad_vertex_index"), 3u);
  const std::string at = path + R"(: CityObjects["NL.Pand.1"].geometry[0].boundaries)";
  const std::vector<std::string> expected = {
      at + "[1]: expected an array, found a number",
      at + "[2][0][0]: expected an integer, found a string, face dropped",
      at + "[3][0][3]: vertex index -1 out of range (the file has 8 vertices), face dropped",
      at + "[4][0][3]: expected an integer, found 7.5, face dropped",
      at + "[5]: expected at least 1 value, found 0"};
  ASSERT_GE(report.warnings.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(report.warnings[i], expected[i]);
}

struct ErrorCase {
  const char* name;
  std::string text;
  bake::CityModelOptions options;
  std::string expected;  // a part of the message after "<path>: "
};

class CityJsonError : public ::testing::TestWithParam<ErrorCase> {};

TEST_P(CityJsonError, NamesFileAndWhat) {
  const ErrorCase& c = GetParam();
  TempDir dir;
  const std::string path = dir.write("bad.city.json", c.text);
  LocalFrame frame(delft_origin());
  ImportReport report;
  auto result = bake::import_cityjson(path, frame, report, c.options);
  ASSERT_FALSE(result.ok());
  const std::string& message = result.error().message;
  EXPECT_EQ(message.find(path + ": "), 0u) << message;
  EXPECT_NE(message.find(c.expected), std::string::npos) << message;
}

INSTANTIATE_TEST_SUITE_P(
    BadFiles, CityJsonError,
    ::testing::Values(
        ErrorCase{
            "truncated_json",
            R"({"type": "CityJSON", "version": "2.0", "CityObjects": {)",
            {},
            "not valid JSON (parse error at line 1, column 56: syntax error while parsing object "
            "key - unexpected end of input; expected string literal)"},
        ErrorCase{"not_cityjson", R"({"type": "FeatureCollection"})", {}, "not CityJSON"},
        ErrorCase{"future_version",
                  box_cityjson(R"("version": "3.1")"),
                  {},
                  R"(version: CityJSON "3.1" is not supported (expected "0.6" .. "2.0"))"},
        ErrorCase{"version_a_number",
                  box_cityjson(R"("version": 2.0)"),
                  {},
                  "version: expected a string, found a number"},
        ErrorCase{"no_city_objects",
                  R"({"type": "CityJSON", "version": "2.0", "vertices": []})",
                  {},
                  "CityObjects: missing"},
        ErrorCase{
            "unknown_crs",
            box_cityjson(header(
                "2.0",
                R"("metadata": {"referenceSystem": "https://www.opengis.net/def/crs/EPSG/0/999999"})")),
            {},
            "unknown CRS 'https://www.opengis.net/def/crs/EPSG/0/999999'"},
        ErrorCase{"gibberish_crs",
                  box_cityjson(header("2.0", R"("metadata": {"referenceSystem": "my own grid"})")),
                  {},
                  "unknown CRS 'my own grid': expected an EPSG code (EPSG:7415)"},
        // Found by the cityjson fuzzer: PROJ searched its database for this name for 9 s.
        ErrorCase{
            "a_broken_url_is_no_name_to_search",
            box_cityjson(header(
                "2.0",
                R"("metadata": {"referenceSystem": "https://www.opengi{.net/def/crs/EPSG/0/step:7415"})")),
            {},
            "unknown CRS 'https://www.opengi{.net/def/crs/EPSG/0/step:7415': expected an "
            "EPSG code"},
        ErrorCase{"no_crs",
                  box_cityjson(header("2.0", R"("metadata": {})")),
                  {},
                  "the file names no CRS; give it (berann-bake --citymodel-crs"},
        ErrorCase{"unknown_fallback_crs", box_cityjson(header("2.0", R"("metadata": {})")),
                  bake::CityModelOptions{"EPSG:999999", ""}, "unknown CRS 'EPSG:999999'"},
        // Wrongly typed members are errors naming the JSON path, never nlohmann's type_error.
        ErrorCase{
            "type_not_a_string", R"({"type": 1})", {}, "type: expected a string, found a number"},
        ErrorCase{"scale_an_object",
                  box_cityjson(R"("version": "2.0", "metadata": {"referenceSystem": "EPSG:28992"},
                      "transform": {"scale": {"x": 1, "y": 1, "z": 1}, "translate": [0, 0, 0]})"),
                  {},
                  "transform.scale: expected an array, found an object"},
        ErrorCase{"translate_strings",
                  box_cityjson(R"("version": "2.0", "metadata": {"referenceSystem": "EPSG:28992"},
                      "transform": {"scale": [1, 1, 1], "translate": ["0", "0", "0"]})"),
                  {},
                  "transform.translate[0]: expected a number, found a string"},
        ErrorCase{"scale_of_two",
                  box_cityjson(R"("version": "2.0", "metadata": {"referenceSystem": "EPSG:28992"},
                      "transform": {"scale": [1, 1], "translate": [0, 0, 0]})"),
                  {},
                  "transform.scale: expected 3 values, found 2"},
        ErrorCase{"reference_system_an_array",
                  box_cityjson(header("2.0", R"("metadata": {"referenceSystem": [28992]})")),
                  {},
                  "metadata.referenceSystem: expected a CRS name or EPSG code, found an array"},
        ErrorCase{"epsg_a_fraction",
                  box_cityjson(header("0.8", R"("metadata": {"crs": {"epsg": 28992.5}})")),
                  {},
                  "metadata.crs.epsg: expected an integer, found 28992.5"},
        ErrorCase{"number_beyond_double",
                  box_cityjson(rd_header(), "", "[[1e999, 0, 0]]"),
                  {},
                  "not valid JSON (number overflow parsing '1e999')"}),
    [](const ::testing::TestParamInfo<ErrorCase>& p) { return std::string(p.param.name); });

TEST(CityJson, WronglyTypedObjectsAreSkippedAndTheGoodOnesKept) {
  // "good" is the box; around it an object that is a number, one whose type is a number, a
  // geometry whose type is an array and a semantic surface whose type is an object.
  const std::string objects = R"({
    "a_number": 5,
    "b_typed_5": {"type": 5},
    "good": {"type": "Building", "geometry": [
      {"type": ["Solid"], "boundaries": []},
      {"type": "Solid", "lod": 1,
       "boundaries": [[[[0,3,2,1]], [[4,5,6,7]], [[0,1,5,4]], [[1,2,6,5]], [[2,3,7,6]], [[3,0,4,7]]]],
       "semantics": {"surfaces": [{"type": {"kind": "GroundSurface"}}], "values": [[0]]}}]}})";
  TempDir dir;
  const std::string path = dir.write("typed.city.json", box_cityjson(rd_header(), objects));
  LocalFrame frame(delft_origin());
  ImportReport report;
  auto buildings = bake::import_cityjson(path, frame, report);
  ASSERT_TRUE(buildings.ok()) << buildings.error().message;
  ASSERT_EQ(buildings->size(), 1u);
  EXPECT_EQ(buildings.value()[0].source_id, "cityjson:good");
  EXPECT_NEAR(footprint_area_m2(buildings.value()[0]), 100.0, 0.05);
  EXPECT_EQ(report.get("rejected:object:malformed"), 2u);
  EXPECT_EQ(report.get("rejected:geometry:malformed"), 1u);
  EXPECT_EQ(report.get("rejected:semantics:malformed"), 1u);
  const std::vector<std::string> expected = {
      path + ": CityObjects.a_number: expected an object, found a number; object skipped",
      path + ": CityObjects.b_typed_5.type: expected a string, found a number; object skipped",
      path +
          ": CityObjects.good.geometry[0].type: expected a string, found an array; geometry "
          "skipped",
      path +
          ": CityObjects.good.geometry[1].semantics.surfaces[0].type: expected a string, found "
          "an object; its faces get no semantics"};
  ASSERT_GE(report.warnings.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(report.warnings[i], expected[i]);
}

TEST(CityJson, WronglyTypedExtentIsAnErrorNamingIt) {
  TempDir dir;
  const std::string path =
      dir.write("extent.city.json",
                box_cityjson(R"("version": "2.0", "metadata": {"referenceSystem": "EPSG:28992",
          "geographicalExtent": ["85000", "447500", "0", "85010", "447510", "10"]})"));
  auto extent = bake::city_model_extent(path);
  ASSERT_FALSE(extent.ok());
  EXPECT_EQ(extent.error().message,
            path + ": metadata.geographicalExtent[0]: expected a number, found a string");
}

TEST(CityJson, MissingFileIsAnErrorNamingIt) {
  LocalFrame frame(delft_origin());
  ImportReport report;
  auto result = bake::import_cityjson("/nonexistent/x.city.json", frame, report);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.error().message.find("cannot open /nonexistent/x.city.json"), 0u);
}

TEST(CityJson, CrsIfMissingAndOverride) {
  const std::string no_crs = box_cityjson(header("0.8", R"("metadata": {})"));
  Imported filled = import_text(no_crs, bake::CityModelOptions{"EPSG:28992", ""});
  ASSERT_TRUE(filled.buildings.ok());
  EXPECT_NEAR(
      glm::distance(filled.buildings.value()[0].parts[0].footprint.outer[0], reference_corner()),
      0.0, 20.0);
  // Overriding RD New with Belgian Lambert 72 moves the box far from Delft.
  Imported moved = import_text(box_cityjson(rd_header()), bake::CityModelOptions{"", "EPSG:31370"});
  ASSERT_TRUE(moved.buildings.ok());
  EXPECT_GT(glm::length(moved.buildings.value()[0].parts[0].footprint.outer[0]), 10000.0);
}

TEST(CityJson, ExtentIsInWgs84AroundTheBox) {
  TempDir dir;
  const std::string path = dir.write(
      "box.city.json",
      box_cityjson(header(
          "2.0",
          R"("metadata": {"referenceSystem": "https://www.opengis.net/def/crs/EPSG/0/7415"})")));
  auto extent = bake::city_model_extent(path);
  ASSERT_TRUE(extent.ok()) << extent.error().message;
  EXPECT_EQ(extent->crs, "EPSG:7415");
  // 10 m is about 0.00009 deg of latitude and 0.00015 deg of longitude here.
  EXPECT_NEAR(extent->max_lat_deg - extent->min_lat_deg, 0.00009, 0.00002);
  EXPECT_NEAR(extent->max_lon_deg - extent->min_lon_deg, 0.000146, 0.00002);
  EXPECT_NEAR(extent->center().lat_deg, 52.0, 0.1);
  EXPECT_NEAR(extent->center().lon_deg, 4.36, 0.1);
  EXPECT_NEAR(extent->max_alt_m, 10.0, 1e-9);
}

}  // namespace
}  // namespace berann::test
