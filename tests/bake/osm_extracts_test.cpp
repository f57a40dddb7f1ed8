// OSM extracts by region (bake/osm/osm_extracts.hpp) on a hand-written file: what an extract
// holds (a relation whole with its far member, a park around the region, every coastline,
// the point landmarks inside), and that importing it with the region's filter gives what the
// whole file gives; the errors name the file. The tile jobs' byte-identical packs
// (bake_jobs_test.cpp) run them on the synthetic city and on Monaco.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include <berann/core/file_io.hpp>
#include "bake/osm/osm_extracts.hpp"
#include "bake/osm/osm_import.hpp"
#include "bake_test_support.hpp"
#include "support/test_data.hpp"

namespace berann::bake {
namespace {

class OsmExtracts : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::fresh_temp_dir("osm_extracts");
    // In the region [0, 200]^2: a street, a water multipolygon's first ring, a park's node
    // (landmark) and an untagged way; the park's outline runs around the region.
    line(1, {{50, 50}, {150, 50}}, "<tag k=\"highway\" v=\"residential\"/>");
    line(2, {{5000, 0}, {5100, 0}}, "<tag k=\"highway\" v=\"residential\"/>");
    line(3, {{9000, 0}, {9100, 0}}, "<tag k=\"natural\" v=\"coastline\"/>");
    ring(30, 20, 20, 40, 40, "");
    ring(31, 3000, 0, 3050, 50, "");  // the same multipolygon's second ring, far off
    ring(32, 7000, 0, 7050, 50, "");
    ring(40, -1000, -1000, 1000, 1000, "<tag k=\"leisure\" v=\"park\"/>");
    ring(50, 120, 120, 160, 160, "<tag k=\"building\" v=\"yes\"/>");
    ring(51, 125, 125, 140, 140, "<tag k=\"building:part\" v=\"yes\"/>");  // replaces 50's outline
    line(60, {{0, 180}, {190, 180}}, "<tag k=\"waterway\" v=\"stream\"/>");
    line(70, {{10, 150}, {60, 150}}, "");  // (ways in the order of their ids, as libosmium wants)
    // A street with one node of the file (the other is missing): rejected by both imports.
    xml_.way_text("<way id=\"80\"><nd ref=\"999999\"/><nd ref=\"" +
                  std::to_string(node(30, 100, "")) +
                  "\"/><tag k=\"highway\" v=\"residential\"/></way>\n");
    point(100, 100, "<tag k=\"tourism\" v=\"attraction\"/><tag k=\"name\" v=\"In\"/>");
    point(4000, 4000, "<tag k=\"tourism\" v=\"attraction\"/><tag k=\"name\" v=\"Out\"/>");
    xml_.relation_text(
        "<relation id=\"500\"><member type=\"way\" ref=\"30\" role=\"outer\"/>"
        "<member type=\"way\" ref=\"31\" role=\"outer\"/><tag k=\"type\" v=\"multipolygon\"/>"
        "<tag k=\"natural\" v=\"water\"/></relation>\n"
        "<relation id=\"501\"><member type=\"way\" ref=\"32\" role=\"outer\"/>"
        "<tag k=\"type\" v=\"multipolygon\"/><tag k=\"landuse\" v=\"grass\"/></relation>\n");
    path_ = dir_ + "/in.osm";
    ASSERT_TRUE(write_text_file(path_, xml_.text()).ok());
    ImportReport report;
    OsmImportOptions record;
    record.record_relations = true;
    auto whole = import_osm(path_, frame_, report, record);
    ASSERT_TRUE(whole.ok()) << whole.error().message;
    reach_ = std::move(whole->relations);
  }

  static Region rect(double x0, double y0, double x1, double y1) {
    Region r;
    r.parts.push_back(Bounds2{{x0, y0}, {x1, y1}});
    return r;
  }
  int node(double x, double y, const std::string& tags) { return xml_.node(x, y, tags); }
  void point(double x, double y, const std::string& tags) { node(x, y, tags); }
  void line(int id, const std::vector<std::pair<double, double>>& points, const std::string& tags) {
    xml_.line(id, points, tags);
  }
  void ring(int id, double x0, double y0, double x1, double y1, const std::string& tags) {
    xml_.ring(id, x0, y0, x1, y1, tags);
  }

  // The import of `file` kept to `region`.
  CityModel imported(const std::string& file, const Region& region, bool on_ways,
                     std::size_t* coastlines) {
    ImportReport report;
    OsmImportOptions options;
    options.regions = {region};
    options.locations_on_ways = on_ways;
    auto r = import_osm(file, frame_, report, options);
    EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
    if (!r.ok()) return {};
    *coastlines = r->coastlines.size();
    return std::move(r->model);
  }

  LocalFrame frame_{GeoPoint{45.0, 7.0, 0.0}};
  test::OsmXml xml_{frame_};
  std::string dir_, path_;
  OsmRelationReach reach_;
};

TEST_F(OsmExtracts, AnExtractHoldsWhatItsRegionsImportKeeps) {
  std::vector<OsmExtract> extracts(2);
  extracts[0].region = rect(0, 0, 200, 200);
  extracts[0].path = dir_ + "/near.osm.pbf";
  extracts[1].region = rect(2990, -10, 3100, 100);  // around the multipolygon's far ring
  extracts[1].path = dir_ + "/far.osm.pbf";
  ASSERT_TRUE(write_osm_extracts(path_, frame_, reach_, extracts, {}).ok());
  // Near: the street, both rings of the water (a relation is written whole), the park, the
  // coastline, the building and its part, the stream, the street with a missing node; the
  // relation; the landmark inside. Not the far street, the grass multipolygon, the untagged
  // way or the landmark outside.
  EXPECT_EQ(extracts[0].ways, 9u);
  EXPECT_EQ(extracts[0].relations, 1u);
  EXPECT_EQ(extracts[0].nodes, 1u);
  // Far: the water's two rings and its relation, and the coastline.
  EXPECT_EQ(extracts[1].ways, 3u);
  EXPECT_EQ(extracts[1].relations, 1u);
  EXPECT_EQ(extracts[1].nodes, 0u);
  for (const OsmExtract& e : extracts) {
    std::size_t whole_coast = 0, extract_coast = 0;
    const CityModel whole = imported(path_, e.region, false, &whole_coast);
    const CityModel cut = imported(e.path, e.region, true, &extract_coast);
    EXPECT_EQ(extract_coast, whole_coast);
    ASSERT_EQ(cut.streets.size(), whole.streets.size()) << e.path;
    for (std::size_t i = 0; i < cut.streets.size(); ++i) {
      EXPECT_EQ(cut.streets[i].source_id, whole.streets[i].source_id);
      EXPECT_EQ(cut.streets[i].centerline, whole.streets[i].centerline);
    }
    ASSERT_EQ(cut.areas.size(), whole.areas.size()) << e.path;
    for (std::size_t i = 0; i < cut.areas.size(); ++i) {
      EXPECT_EQ(cut.areas[i].source_id, whole.areas[i].source_id);
      EXPECT_EQ(cut.areas[i].polygon.outer, whole.areas[i].polygon.outer);
    }
    ASSERT_EQ(cut.buildings.size(), whole.buildings.size()) << e.path;
    for (std::size_t i = 0; i < cut.buildings.size(); ++i) {
      EXPECT_EQ(cut.buildings[i].source_id, whole.buildings[i].source_id);
      ASSERT_EQ(cut.buildings[i].parts.size(), whole.buildings[i].parts.size());
      for (std::size_t k = 0; k < cut.buildings[i].parts.size(); ++k)
        EXPECT_EQ(cut.buildings[i].parts[k].footprint.outer,
                  whole.buildings[i].parts[k].footprint.outer);
    }
    ASSERT_EQ(cut.waterways.size(), whole.waterways.size()) << e.path;
    for (std::size_t i = 0; i < cut.waterways.size(); ++i)
      EXPECT_EQ(cut.waterways[i].centerline, whole.waterways[i].centerline);
    ASSERT_EQ(cut.landmarks.size(), whole.landmarks.size()) << e.path;
    for (std::size_t i = 0; i < cut.landmarks.size(); ++i)
      EXPECT_EQ(cut.landmarks[i].name, whole.landmarks[i].name);
  }
  std::size_t coast = 0;
  // Without the coastlines (the sea comes from the plan's sea.bin): the far one is left out.
  std::vector<OsmExtract> inland = {extracts[0]};
  inland[0].path = dir_ + "/inland.osm.pbf";
  ASSERT_TRUE(write_osm_extracts(path_, frame_, reach_, inland, {}, false).ok());
  EXPECT_EQ(inland[0].ways, extracts[0].ways - 1);
  imported(inland[0].path, inland[0].region, true, &coast);
  EXPECT_EQ(coast, 0u);
  const CityModel near = imported(extracts[0].path, extracts[0].region, true, &coast);
  EXPECT_EQ(near.streets.size(), 1u);  // the street with a missing node is not one
  EXPECT_EQ(near.areas.size(), 3u);    // the water's two rings and the park
  ASSERT_EQ(near.buildings.size(), 1u);
  EXPECT_EQ(near.buildings[0].parts.size(), 1u);  // the part, not the outline
  EXPECT_EQ(near.waterways.size(), 1u);
  EXPECT_EQ(near.landmarks.size(), 1u);
  EXPECT_EQ(coast, 1u);
}

TEST_F(OsmExtracts, EveryFilterMustBeReachedAndManyExtractsTakeMorePasses) {
  OsmImportOptions corridor;
  corridor.regions = {rect(8000, -500, 8500, 500)};  // reaches nothing but the coast's side
  std::vector<OsmExtract> extracts(kExtractsPerPass + 1);
  for (std::size_t k = 0; k < extracts.size(); ++k) {
    extracts[k].region = rect(0, 0, 200, 200);
    extracts[k].path = dir_ + "/e" + std::to_string(k) + ".osm.pbf";
  }
  ASSERT_TRUE(write_osm_extracts(path_, frame_, reach_, extracts, corridor).ok());
  for (std::size_t k = 0; k < extracts.size(); ++k) {
    const OsmExtract& e = extracts[k];
    EXPECT_EQ(e.ways, 1u) << e.path;  // the coastline alone: every extract has all of them
    EXPECT_EQ(e.relations, 0u);
    EXPECT_EQ(e.nodes, 0u);
    EXPECT_EQ(e.pass, k < kExtractsPerPass ? 0u : 1u) << e.path;
  }
  // The second pass looks the locations up in the first's index: the same extract.
  std::vector<OsmExtract> near(kExtractsPerPass + 1);
  for (std::size_t k = 0; k < near.size(); ++k) {
    near[k].region = rect(0, 0, 200, 200);
    near[k].path = dir_ + "/n" + std::to_string(k) + ".osm.pbf";
  }
  ASSERT_TRUE(write_osm_extracts(path_, frame_, reach_, near, {}).ok());
  EXPECT_EQ(near.back().pass, 1u);
  EXPECT_EQ(near.back().ways, near.front().ways);
  auto first = read_binary_file(near.front().path), last = read_binary_file(near.back().path);
  ASSERT_TRUE(first.ok() && last.ok());
  EXPECT_TRUE(*first == *last) << "the passes wrote different extracts";
}

TEST_F(OsmExtracts, ErrorsNameTheFile) {
  std::vector<OsmExtract> extracts(1);
  extracts[0].region = rect(0, 0, 200, 200);
  extracts[0].path = dir_ + "/no_such_dir/e.osm.pbf";
  Status s = write_osm_extracts(path_, frame_, reach_, extracts, {});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("no_such_dir/e.osm.pbf: cannot be written"), std::string::npos)
      << s.error().message;
  extracts[0].path = dir_ + "/e.osm.pbf";
  ASSERT_TRUE(write_text_file(dir_ + "/bad.osm", "<?xml version=\"1.0\"?>\n<osm><node id=").ok());
  s = write_osm_extracts(dir_ + "/bad.osm", frame_, reach_, extracts, {});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("bad.osm: not a readable OSM file"), std::string::npos)
      << s.error().message;
  s = write_osm_extracts(dir_ + "/none.osm", frame_, reach_, extracts, {});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("none.osm: no such file"), std::string::npos);
}

}  // namespace
}  // namespace berann::bake
