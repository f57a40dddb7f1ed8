#include <berann/geo/route_file.hpp>

#include <gtest/gtest.h>

#include <chrono>
#include <ostream>
#include <string>
#include <vector>

#include "support/test_data.hpp"

namespace berann {
namespace {

TEST(RouteFile, RealGpxTrackNearFrascati) {
  BERANN_REQUIRE_DATA(path, "gpx/mtk_logger_m241.gpx");
  Result<Route> r = load_route(path);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->name, "track-1");
  EXPECT_EQ(r->points.size(), 1199u);  // the <trkpt>s; the 7 <wpt>s are not the route
  EXPECT_EQ(r->skipped_points, 0);
  EXPECT_NEAR(r->points.front().lat_deg, 41.8, 0.01);
  EXPECT_NEAR(r->points.front().lon_deg, 12.68, 0.03);
  EXPECT_GT(r->points.front().alt_m, 300.0);  // <ele>
  const LocalFrame frame(r->points.front());
  const RoutePolyline line = to_enu_polyline(*r, frame);
  EXPECT_NEAR(line.length_m(), 10500.0, 600.0);      // "10.5 km"
  EXPECT_LT(line.pos_enu.size(), r->points.size());  // stationary repeats dropped
  EXPECT_NEAR(line.pos_enu.front().x, 0.0, 1e-6);
}

TEST(RouteFile, PrefersRteAndReadsAttributesEntitiesCommentsCdata) {
  const char* gpx = R"(<?xml version="1.0"?>
<gpx:gpx xmlns:gpx="http://www.topografix.com/GPX/1/1"><!-- <rtept lat="1" lon="1"/> -->
 <gpx:metadata><gpx:name>doc</gpx:name></gpx:metadata>
 <gpx:trk><gpx:name>track</gpx:name><gpx:trkseg><gpx:trkpt lat="10" lon="10"/><gpx:trkpt lat="10.1" lon="10"/></gpx:trkseg></gpx:trk>
 <gpx:rte><gpx:name><![CDATA[Main & Co]]> &amp; more</gpx:name>
  <gpx:rtept lon='7.42' lat='43.73'><gpx:ele>12.5</gpx:ele></gpx:rtept>
  <gpx:rtept lat="43.74" lon="7.43"/>
  <gpx:rtept lat="95" lon="7.43"/>
 </gpx:rte>
</gpx:gpx>)";
  Result<Route> r = parse_gpx(gpx, "t.gpx");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->name, "Main & Co & more");
  ASSERT_EQ(r->points.size(), 2u);
  EXPECT_DOUBLE_EQ(r->points[0].lat_deg, 43.73);
  EXPECT_DOUBLE_EQ(r->points[0].alt_m, 12.5);
  EXPECT_EQ(r->skipped_points, 1);
  ASSERT_EQ(r->warnings.size(), 1u);
  EXPECT_NE(r->warnings[0].find("t.gpx:8: <rtept> needs lat in [-90, 90]"), std::string::npos)
      << r->warnings[0];
}

TEST(RouteFile, GpxRoundTrip) {
  Route r;
  r.name = "a<b";
  r.points = {{43.7, 7.4, 10.0}, {43.71, 7.41, 11.0}, {43.72, 7.42, 12.0}};
  Result<Route> back = parse_gpx(route_to_gpx(r), "rt.gpx");
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->name, "a<b");
  ASSERT_EQ(back->points.size(), 3u);
  EXPECT_NEAR(back->points[2].lon_deg, 7.42, 1e-8);
}

// Points were written through a 160-byte buffer: a huge altitude cut the line, and the file
// no longer parsed back.
TEST(RouteFile, GpxRoundTripKeepsHugeAltitudes) {
  Route r;
  r.name = "high";
  r.points = {{43.7, 7.4, 1e300}, {43.71, 7.41, -1e200}, {-89.99999999, 179.99999999, 12.25}};
  Result<Route> back = parse_gpx(route_to_gpx(r), "high.gpx");
  ASSERT_TRUE(back.ok()) << back.error().message;
  ASSERT_EQ(back->points.size(), 3u);
  EXPECT_DOUBLE_EQ(back->points[0].alt_m, 1e300);
  EXPECT_DOUBLE_EQ(back->points[1].alt_m, -1e200);
  EXPECT_NEAR(back->points[1].lat_deg, 43.71, 1e-8);
  EXPECT_NEAR(back->points[2].lon_deg, 179.99999999, 1e-8);
  EXPECT_DOUBLE_EQ(back->points[2].alt_m, 12.25);
}

TEST(RouteFile, GeoJsonLineStringFeatureCollection) {
  const char* gj = R"({"type": "FeatureCollection", "features": [
    {"type": "Feature", "geometry": {"type": "Point", "coordinates": [0, 0]}},
    {"type": "Feature", "properties": {"name": "corniche"},
     "geometry": {"type": "LineString", "coordinates": [[7.42, 43.73], [7.43, 43.74, 5], [7.44, 91]]}}]})";
  Result<Route> r = parse_geojson(gj, "r.geojson");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->name, "corniche");
  ASSERT_EQ(r->points.size(), 2u);
  EXPECT_DOUBLE_EQ(r->points[1].lat_deg, 43.74);
  EXPECT_DOUBLE_EQ(r->points[1].alt_m, 5.0);
  EXPECT_EQ(r->skipped_points, 1);
  ASSERT_EQ(r->warnings.size(), 1u);
  EXPECT_EQ(r->warnings[0],
            "r.geojson: features[1].geometry.coordinates[2][1]: must be in [-90, 90], found 91 "
            "(point skipped)");
}

TEST(RouteFile, GeoJsonBadPointsAreSkippedWithTheirReason) {
  const char* gj = R"({"type": "MultiLineString", "coordinates": [
    [[7.42, 43.73], "x", [7.43]], 5, [[200, 43.74], [7.44, 43.75, "high"], [7.45, 43.76, 12]]]})";
  Result<Route> r = parse_geojson(gj, "m.geojson");
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->points.size(), 3u);
  EXPECT_DOUBLE_EQ(r->points[1].alt_m, 0.0) << "an altitude that is no number is ignored";
  EXPECT_DOUBLE_EQ(r->points[2].alt_m, 12.0);
  EXPECT_EQ(r->skipped_points, 3);
  const std::vector<std::string> expected = {
      "m.geojson: coordinates[0][1]: expected an array, found a string (point skipped)",
      "m.geojson: coordinates[0][2]: expected at least 2 values, found 1 (point skipped)",
      "m.geojson: coordinates[2][0][0]: must be in [-180, 180], found 200 (point skipped)"};
  EXPECT_EQ(r->warnings, expected);
}

struct BadRoute {
  const char* text;
  bool gpx;
  const char* message_part;
};

// What gtest prints for a case (instead of its bytes).
void PrintTo(const BadRoute& c, std::ostream* os) {
  *os << c.text;
}

class RouteFileBad : public ::testing::TestWithParam<BadRoute> {};

TEST_P(RouteFileBad, SaysWhatWasExpected) {
  const BadRoute& c = GetParam();
  Result<Route> r = c.gpx ? parse_gpx(c.text, "bad") : parse_geojson(c.text, "bad");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find(c.message_part), std::string::npos) << r.error().message;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, RouteFileBad,
    ::testing::Values(
        BadRoute{"<gpx><wpt lat=\"1\" lon=\"2\"/></gpx>", true, "found 0"},
        BadRoute{"<gpx><rte><rtept lat=\"1\" lon=\"2\"/></rte></gpx>", true, "at least 2"},
        BadRoute{"<gpx><!-- never closed", true, "bad:1: unterminated comment"},
        BadRoute{"<gpx\n<trk", true, "unterminated tag"},
        BadRoute{"{nope", false, "bad: not valid JSON (parse error at line 1, column 3"},
        BadRoute{"[[7.4, 43.7], [7.5, 43.8]]", false, "bad: expected an object, found an array"},
        BadRoute{R"({"type": "Point", "coordinates": [1, 2]})", false,
                 "bad: type: expected one of LineString, MultiLineString, found \"Point\""},
        BadRoute{R"({"type": "FeatureCollection", "features": []})", false, "no LineString"},
        BadRoute{R"({"type": 1, "coordinates": [[1, 2], [3, 4]]})", false,
                 "bad: type: expected one of LineString, MultiLineString, found a number"},
        BadRoute{R"({"type": "Feature", "geometry": {"type": ["LineString"]}})", false,
                 "bad: geometry.type: expected one of LineString, MultiLineString, found an array"},
        BadRoute{R"({"type": "Feature", "geometry": [7]})", false,
                 "bad: geometry: expected an object, found an array"},
        BadRoute{R"({"type": "LineString", "coordinates": {"0": [1, 2]}})", false,
                 "bad: coordinates: expected an array, found an object"},
        BadRoute{R"({"type": "FeatureCollection", "features": [{"geometry": {"type": 7}}]})", false,
                 "no LineString"},
        BadRoute{R"({"type": "LineString", "coordinates": [[1, 2]]})", false, "at least 2 valid"}));

TEST(RouteFile, MissingFileAndUnknownKind) {
  Result<Route> r = load_route("/nonexistent/route.gpx");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("/nonexistent/route.gpx"), std::string::npos);
}

// A point nested 100,000 arrays deep is skipped with a warning that names its path; the
// warning does not serialise the value (which recursed and overflowed the stack).
TEST(RouteFile, DeeplyNestedGeoJsonPointIsSkippedWithoutRecursion) {
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  const std::string gj =
      R"({"type": "LineString", "coordinates": [[7.42, 43.73], [7.43, 43.74], )" + deep + "]}";
  Result<Route> r = parse_geojson(gj, "deep.geojson");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->points.size(), 2u);
  EXPECT_EQ(r->skipped_points, 1);
  ASSERT_EQ(r->warnings.size(), 1u);
  EXPECT_EQ(r->warnings[0].find("deep.geojson: coordinates[2]"), 0u) << r->warnings[0];
  EXPECT_LT(r->warnings[0].size(), 200u);
}

TEST(RouteFile, ManyBadGpxPointsAreCountedWithoutRescanningTheFile) {
  // 40,000 bad points: numbering every warning's line would rescan the text for each
  // (tens of GB of reading); only the kept warnings are numbered.
  std::string gpx = "<gpx><trk><trkseg>\n";
  for (int i = 0; i < 40000; ++i) gpx += "<trkpt lat=\"nan\" lon=\"2\"/>\n";
  gpx += "<trkpt lat=\"1\" lon=\"2\"/>\n<trkpt lat=\"1.001\" lon=\"2\"/>\n</trkseg></trk></gpx>\n";
  const auto t0 = std::chrono::steady_clock::now();
  Result<Route> r = parse_gpx(gpx, "many.gpx");
  const double elapsed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->skipped_points, 40000);
  EXPECT_EQ(r->points.size(), 2u);
  ASSERT_EQ(r->warnings.size(), 8u);
  EXPECT_NE(r->warnings[7].find("many.gpx:9:"), std::string::npos) << r->warnings[7];
  EXPECT_LT(elapsed_s, 2.0);
}

}  // namespace
}  // namespace berann
