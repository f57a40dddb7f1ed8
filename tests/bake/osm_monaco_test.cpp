// Monaco 2023 through the OSM importer, checked against libosmium's own reading of the file:
// feature counts for the same tags, the height rule, footprint areas.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <random>

#include <osmium/handler.hpp>
#include <osmium/handler/node_locations_for_ways.hpp>
#include <osmium/index/map/flex_mem.hpp>
#include <osmium/io/any_input.hpp>
#include <osmium/visitor.hpp>

#include <berann/core/file_io.hpp>
#include "bake/geometry/corridor.hpp"
#include "bake/geometry/polygon_math.hpp"
#include "bake/osm/coastline.hpp"
#include "bake/osm/osm_extracts.hpp"
#include "bake/osm/osm_import.hpp"
#include "bake/osm/osm_tags.hpp"
#include "bake/scene/scene_builder.hpp"
#include "bake_test_support.hpp"
#include "support/test_data.hpp"

namespace berann::bake {
namespace {

constexpr const char* kMonaco = "osm/monaco_2023-11-21.osm.pbf";

bool has(const osmium::TagList& t, const char* key, const char* value = nullptr) {
  const char* v = t[key];
  if (v == nullptr) return false;
  return value == nullptr ? std::string_view(v) != "no" : std::string_view(v) == value;
}

// Counts written against the raw tags, independently of osm_tags.cpp.
struct RawCounts : osmium::handler::Handler {
  explicit RawCounts(const LocalFrame& f) : frame(f) {}
  const LocalFrame& frame;
  std::size_t buildings = 0, highways = 0, water = 0, green = 0;
  std::map<std::string, double> way_area_m2;      // closed building ways: "osm:way/ID"
  std::map<std::string, std::string> way_levels;  // building:levels where height is absent

  static bool is_water(const osmium::TagList& t) {
    return has(t, "natural", "water") || has(t, "waterway", "riverbank") ||
           has(t, "landuse", "reservoir") || has(t, "landuse", "basin") || has(t, "natural", "bay");
  }
  static bool is_green(const osmium::TagList& t) {
    for (const char* v : {"park", "garden", "golf_course", "pitch", "nature_reserve"}) {
      if (has(t, "leisure", v)) return true;
    }
    for (const char* v : {"grass", "forest", "meadow", "recreation_ground", "village_green",
                          "cemetery", "orchard"}) {
      if (has(t, "landuse", v)) return true;
    }
    for (const char* v : {"wood", "scrub", "grassland", "heath"}) {
      if (has(t, "natural", v)) return true;
    }
    return false;
  }
  void count_area(const osmium::TagList& t) {
    if (has(t, "building")) {
      ++buildings;
    } else if (!has(t, "building:part")) {
      if (is_water(t))
        ++water;
      else if (is_green(t))
        ++green;
    }
  }
  void way(const osmium::Way& w) {
    if (has(w.tags(), "highway")) ++highways;
    if (!w.is_closed() || w.nodes().size() < 4) return;
    count_area(w.tags());
    if (!has(w.tags(), "building")) return;
    Ring ring;
    for (const auto& n : w.nodes()) {
      const glm::dvec3 p = frame.to_enu({n.location().lat(), n.location().lon(), 0.0});
      ring.emplace_back(p.x, p.y);
    }
    ring.pop_back();  // the closing node
    const std::string id = "osm:way/" + std::to_string(w.id());
    way_area_m2[id] = std::abs(signed_area(ring));
    if (w.tags()["height"] == nullptr && w.tags()["building:levels"] != nullptr) {
      way_levels[id] = w.tags()["building:levels"];
    }
  }
  void relation(const osmium::Relation& r) {
    if (has(r.tags(), "type", "multipolygon")) count_area(r.tags());
  }
};

class Monaco : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = test::shared_data(kMonaco);
    if (!std::filesystem::exists(path_)) GTEST_SKIP() << "real data absent: " << path_;
    auto center = osm_extent_center(path_);
    ASSERT_TRUE(center.ok()) << center.error().message;
    frame_ = std::make_unique<LocalFrame>(*center);
    auto imported = import_osm(path_, *frame_, report_);
    ASSERT_TRUE(imported.ok()) << imported.error().message;
    imported_ = std::move(imported).value();
  }
  RawCounts raw() {
    RawCounts counts(*frame_);
    using Index = osmium::index::map::FlexMem<osmium::unsigned_object_id_type, osmium::Location>;
    Index index;
    osmium::handler::NodeLocationsForWays<Index> locations(index);
    osmium::io::Reader reader(path_);
    osmium::apply(reader, locations, counts);
    reader.close();
    return counts;
  }
  std::string path_;
  std::unique_ptr<LocalFrame> frame_;
  ImportReport report_;
  OsmImport imported_;
};

std::size_t with_prefix(const ImportReport& r, const std::string& prefix) {
  std::size_t n = 0;
  for (const auto& [key, count] : r.counts) {
    if (key.rfind(prefix, 0) == 0) n += count;
  }
  return n;
}

TEST_F(Monaco, FeatureCountsAgreeWithLibosmium) {
  const ImportReport& report = report_;
  const OsmImport* imported = &imported_;
  const RawCounts counts = raw();
  // Every raw object is either baked or counted as dropped with its reason.
  const std::size_t rejected_buildings = with_prefix(report, "rejected:building:");
  EXPECT_EQ(report.get("building") + rejected_buildings, counts.buildings);
  EXPECT_LE(rejected_buildings, counts.buildings / 100);
  EXPECT_EQ(report.get("street") + with_prefix(report, "skipped:highway:") +
                with_prefix(report, "rejected:highway:"),
            counts.highways);
  EXPECT_EQ(report.get("water") + with_prefix(report, "rejected:water:"), counts.water);
  EXPECT_EQ(report.get("green") + with_prefix(report, "rejected:green:"), counts.green);
  EXPECT_GT(counts.buildings, 1200u);
  EXPECT_GT(counts.highways, 2800u);
  // Streets and parts in the model match the report.
  EXPECT_EQ(imported->model.streets.size(), report.get("street") + report.get("railway"));
  EXPECT_EQ(imported->model.buildings.size(),
            report.get("building") + report.get("building_part:standalone"));
}

TEST_F(Monaco, HeightsFromLevelsWhereHeightIsAbsent) {
  const OsmImport* imported = &imported_;
  const RawCounts counts = raw();
  std::size_t checked = 0;
  for (const Building& b : imported->model.buildings) {
    const auto it = counts.way_levels.find(b.source_id);
    if (it == counts.way_levels.end() || b.tags.count("roof:levels") || b.tags.count("roof:height"))
      continue;
    if (b.tags.count("outline_replaced_by_parts")) continue;  // heights are the parts'
    const auto levels = osm::parse_length_m(it->second);
    if (!levels) continue;
    EXPECT_EQ(b.height_source, HeightSource::levels) << b.source_id;
    EXPECT_NEAR(b.parts[0].height_m, *levels * osm::kMetresPerLevel, 1e-9) << b.source_id;
    ++checked;
  }
  EXPECT_GT(checked, 100u);
}

TEST_F(Monaco, BakedFootprintAreaMatchesTheOsmPolygonWithinOnePercent) {
  ImportReport& report = report_;
  const OsmImport* imported = &imported_;
  SceneBuildOptions options;
  options.build_loas = false;
  options.max_edge_m = 17.0;
  auto scene = build_scene(imported->model, options, report);
  ASSERT_TRUE(scene.ok());
  const RawCounts counts = raw();
  std::map<std::string, const Building*> by_id;
  for (const Building& b : imported->model.buildings) by_id[b.source_id] = &b;
  std::size_t checked = 0;
  for (const SceneFeature& f : scene->features) {
    if (f.feature_class != FeatureClass::building) continue;
    const std::string source_id(scene->source_id(f));
    const auto raw_area = counts.way_area_m2.find(source_id);
    if (raw_area == counts.way_area_m2.end()) continue;  // multipolygon buildings
    const Building* b = by_id[source_id];
    if (b->tags.count("outline_replaced_by_parts")) continue;  // the parts' area, not the outline's
    EXPECT_NEAR(f.area_m2, raw_area->second, 0.01 * raw_area->second) << source_id;
    ++checked;
  }
  EXPECT_GT(checked, 1000u);
}

// The coastline crosses the extract: the port is sea, the palace on its rock is not.
TEST_F(Monaco, SeaWhereTheCoastlineCrossesTheExtract) {
  ImportReport& report = report_;
  const OsmImport* imported = &imported_;
  ASSERT_FALSE(imported->coastlines.empty());
  Bounds2 extent;
  for (const Street& s : imported->model.streets) {
    for (const auto& p : s.centerline) extent.add(p);
  }
  const auto sea = sea_polygons(imported->coastlines, extent, report);
  ASSERT_FALSE(sea.empty());
  auto in_sea = [&](double lat, double lon) {
    const glm::dvec3 p = frame_->to_enu({lat, lon, 0.0});
    for (const Polygon& poly : sea) {
      if (point_in_polygon(poly, {p.x, p.y})) return true;
    }
    return false;
  };
  EXPECT_TRUE(in_sea(43.73500, 7.42400)) << "Port Hercule";
  EXPECT_TRUE(in_sea(43.7300, 7.4350)) << "open sea south-east of the port";
  EXPECT_FALSE(in_sea(43.73146, 7.42010)) << "Prince's Palace";
  EXPECT_FALSE(in_sea(43.7396, 7.4275)) << "Monte Carlo, inland";
}

// A coast in many ways in any order joins into its rings: an island of 20,000 ways shuffled,
// and a mainland coast across the extent in 3,000 more, both in one list. The sea is the
// extent less the island and the land south of the coast, to the square metre.
TEST(Coastline, ThousandsOfWaysInAnyOrderJoinIntoTheCoast) {
  constexpr int kIslandWays = 20000, kCoastWays = 3000, kSteps = 4;
  std::vector<std::vector<glm::dvec2>> ways;
  Ring island;
  for (int w = 0; w < kIslandWays; ++w) {  // counter-clockwise: land on the left
    std::vector<glm::dvec2> way;
    for (int k = 0; k <= kSteps; ++k) {
      const double a = 2.0 * M_PI * double(w * kSteps + k) / double(kIslandWays * kSteps);
      way.push_back({1000.0 * std::cos(a), 1000.0 * std::sin(a)});
    }
    if (w + 1 == kIslandWays) way.back() = ways.front().front();  // closed exactly
    island.insert(island.end(), way.begin(), way.end() - 1);
    ways.push_back(std::move(way));
  }
  for (int w = 0; w < kCoastWays; ++w)  // east to west at y = -3000: land (south) on the left
    ways.push_back({{6000.0 - 4.0 * w, -3000.0}, {6000.0 - 4.0 * (w + 1), -3000.0}});
  std::mt19937 shuffle(7);
  std::shuffle(ways.begin(), ways.end(), shuffle);
  ImportReport report;
  const Bounds2 extent{{-5000.0, -5000.0}, {5000.0, 5000.0}};
  const std::vector<Polygon> sea = sea_polygons(ways, extent, report);
  double area = 0.0;
  for (const Polygon& p : sea) area += polygon_area(p);
  EXPECT_NEAR(area, 10000.0 * 8000.0 - signed_area(island), 1.0);
}

TEST(OsmImport, TruncatedPbfIsAnErrorNamingTheFile) {
  BERANN_REQUIRE_DATA(path, kMonaco);
  const std::string dir = test::fresh_temp_dir("truncated_pbf");
  const std::string cut = dir + "/cut.osm.pbf";
  {
    std::ifstream in(path, std::ios::binary);
    std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    bytes.resize(bytes.size() / 2);
    std::ofstream(cut, std::ios::binary)
        .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  const LocalFrame frame({43.73, 7.42, 0.0});
  ImportReport report;
  auto imported = import_osm(cut, frame, report);
  ASSERT_FALSE(imported.ok());
  EXPECT_NE(imported.error().message.find("cut.osm.pbf"), std::string::npos)
      << imported.error().message;
  EXPECT_NE(imported.error().message.find("not a readable OSM file"), std::string::npos);
}

// The node locations kept in a mapped index file give the very model the in-memory index
// does: the same features with the same coordinates, in the same order.
TEST(OsmImport, NodeIndexOnFileGivesTheSameModel) {
  BERANN_REQUIRE_DATA(path, kMonaco);
  const LocalFrame frame({43.73, 7.42, 0.0});
  ImportReport memory_report, file_report;
  OsmImportOptions memory, file;
  memory.node_index = NodeIndex::memory;
  file.node_index = NodeIndex::file;
  file.node_index_dir = test::fresh_temp_dir("node_index");
  auto a = import_osm(path, frame, memory_report, memory);
  auto b = import_osm(path, frame, file_report, file);
  ASSERT_TRUE(a.ok()) << a.error().message;
  ASSERT_TRUE(b.ok()) << b.error().message;
  EXPECT_EQ(file_report.counts["osm_node_index:file"], 1u);
  EXPECT_EQ(memory_report.counts.count("osm_node_index:file"), 0u);
  const CityModel& ma = a->model;
  const CityModel& mb = b->model;
  ASSERT_GT(ma.buildings.size(), 1000u);
  ASSERT_EQ(ma.buildings.size(), mb.buildings.size());
  ASSERT_EQ(ma.streets.size(), mb.streets.size());
  ASSERT_EQ(ma.areas.size(), mb.areas.size());
  ASSERT_EQ(ma.waterways.size(), mb.waterways.size());
  ASSERT_EQ(ma.landmarks.size(), mb.landmarks.size());
  ASSERT_EQ(a->coastlines.size(), b->coastlines.size());
  for (std::size_t i = 0; i < ma.buildings.size(); ++i) {
    ASSERT_EQ(ma.buildings[i].source_id, mb.buildings[i].source_id);
    ASSERT_EQ(ma.buildings[i].parts.size(), mb.buildings[i].parts.size());
    for (std::size_t k = 0; k < ma.buildings[i].parts.size(); ++k)
      ASSERT_EQ(ma.buildings[i].parts[k].footprint.outer, mb.buildings[i].parts[k].footprint.outer)
          << ma.buildings[i].source_id;
  }
  for (std::size_t i = 0; i < ma.streets.size(); ++i)
    ASSERT_EQ(ma.streets[i].centerline, mb.streets[i].centerline) << ma.streets[i].source_id;
  // Nothing is left in the folder: the index file is unlinked once open.
  EXPECT_TRUE(std::filesystem::is_empty(file.node_index_dir));
}

TEST(OsmImport, NodeIndexInAMissingFolderIsAnErrorNamingIt) {
  BERANN_REQUIRE_DATA(path, kMonaco);
  OsmImportOptions options;
  options.node_index = NodeIndex::file;
  options.node_index_dir = "/nonexistent/berann-index";
  ImportReport report;
  auto imported = import_osm(path, LocalFrame({43.73, 7.42, 0.0}), report, options);
  ASSERT_FALSE(imported.ok());
  EXPECT_NE(imported.error().message.find("/nonexistent/berann-index"), std::string::npos)
      << imported.error().message;
  EXPECT_FALSE(parse_node_index("disk").ok());
  EXPECT_NE(parse_node_index("disk").error().message.find("\"disk\""), std::string::npos);
  EXPECT_EQ(*parse_node_index("file"), NodeIndex::file);
}

// building:part: each part to the first building (in the file's order) whose footprint holds
// its centroid, found through the buildings' grid whatever their size; parts without one
// stand alone, and a part does not take another part (stacked parts of an outline-less tower
// stay buildings of their own).
TEST(OsmImport, BuildingPartsGoToTheFirstBuildingHoldingThem) {
  const std::string dir = test::fresh_temp_dir("osm_parts");
  const LocalFrame frame(GeoPoint{45.0, 7.0, 0.0});
  test::OsmXml xml(frame);
  const std::string building = "<tag k=\"building\" v=\"yes\"/>";
  const std::string part = "<tag k=\"building:part\" v=\"yes\"/><tag k=\"height\" v=\"30\"/>";
  xml.ring(10, 0, 0, 100, 100, building);
  xml.ring(11, 50, 0, 150, 100, building);         // overlaps 10
  xml.ring(12, -900, -900, -200, -200, building);  // many grid cells
  xml.ring(13, -9000, 3000, 0, 4000, building);    // too many: tried for every part
  xml.ring(20, 60, 10, 90, 40, part);              // in 10 and 11: to 10
  xml.ring(21, 110, 10, 140, 40, part);            // in 11 only
  xml.ring(22, 1000, 0, 1020, 20, part);           // no building: stands alone
  xml.ring(23, 1005, 5, 1015, 15, part);           // in 22, a part: stands alone
  xml.ring(24, -310, -310, -290, -290, part);      // far from 12's corner, in 12
  xml.ring(25, -4010, 3490, -3990, 3510, part);    // in 13
  ASSERT_TRUE(write_text_file(dir + "/parts.osm", xml.text()).ok());
  ImportReport report;
  auto imported = import_osm(dir + "/parts.osm", frame, report);
  ASSERT_TRUE(imported.ok()) << imported.error().message;
  const std::vector<Building>& b = imported->model.buildings;
  ASSERT_EQ(b.size(), 6u);
  const auto centroid_x = [](const Building& one) {
    return polygon_centroid(one.parts.front().footprint).x;
  };
  EXPECT_EQ(b[0].source_id, "osm:way/10");
  ASSERT_EQ(b[0].parts.size(), 1u);
  EXPECT_NEAR(centroid_x(b[0]), 75.0, 0.05);  // part 20's
  EXPECT_EQ(b[0].parts[0].height_m, 30.0);
  EXPECT_EQ(b[0].tags.at("outline_replaced_by_parts"), "yes");
  ASSERT_EQ(b[1].parts.size(), 1u);
  EXPECT_NEAR(centroid_x(b[1]), 125.0, 0.05);
  ASSERT_EQ(b[2].parts.size(), 1u);
  EXPECT_NEAR(centroid_x(b[2]), -300.0, 0.05);
  ASSERT_EQ(b[3].parts.size(), 1u);
  EXPECT_NEAR(centroid_x(b[3]), -4000.0, 0.05);
  EXPECT_EQ(b[4].source_id, "osm:way/22");
  EXPECT_EQ(b[5].source_id, "osm:way/23");
  EXPECT_EQ(report.counts.at("building_part:attached"), 4u);
  EXPECT_EQ(report.counts.at("building_part:standalone"), 2u);
}

// Each list of `model` strictly in ordinal order; each feature's source id by its ordinal
// into `ids` (where given, the same as recorded there).
template <typename T>
void expect_ordered(const std::vector<T>& items, const char* what,
                    std::map<std::pair<std::string, Ordinal>, std::string>* ids, bool record) {
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) {
      EXPECT_LT(items[i - 1].ordinal, items[i].ordinal)
          << what << " " << items[i - 1].source_id << " before " << items[i].source_id;
    }
    const std::pair<std::string, Ordinal> key{what, items[i].ordinal};
    if (record) {
      (*ids)[key] = items[i].source_id;
    } else if (ids != nullptr) {
      const auto it = ids->find(key);
      ASSERT_NE(it, ids->end()) << what << " " << items[i].source_id;
      EXPECT_EQ(it->second, items[i].source_id);
    }
  }
}
void expect_in_ordinal_order(const CityModel& m,
                             std::map<std::pair<std::string, Ordinal>, std::string>* ids,
                             bool record) {
  expect_ordered(m.buildings, "building", ids, record);
  expect_ordered(m.streets, "street", ids, record);
  expect_ordered(m.areas, "area", ids, record);
  expect_ordered(m.waterways, "waterway", ids, record);
  expect_ordered(m.landmarks, "landmark", ids, record);
}

// The import's lists follow the ordinal (model.hpp), whole and in each region's extract, and
// a feature has the same ordinal in both: what lets regions imported apart merge into the
// whole import's order. Monaco's multipolygons come in at their last member way, its building
// parts standing alone after the buildings; the corridor's pieces follow each other.
void expect_ordinals_of(const std::string& path, std::size_t min_from_relations) {
  const std::string dir = test::fresh_temp_dir("osm_ordinals");
  const LocalFrame frame(GeoPoint{43.735, 7.42, 0.0});
  ImportReport report;
  auto whole = test::import_recording_relations(path, frame, &report);
  ASSERT_TRUE(whole);
  std::map<std::pair<std::string, Ordinal>, std::string> ids;
  expect_in_ordinal_order(whole->model, &ids, true);
  std::size_t from_relations = 0, standalone = 0;
  const auto from_relation = [](const Ordinal& o) {
    return o.minor != std::numeric_limits<std::uint64_t>::max();
  };
  for (const Area& a : whole->model.areas) from_relations += from_relation(a.ordinal);
  for (const Building& b : whole->model.buildings) {
    from_relations += from_relation(b.ordinal);
    standalone += (b.ordinal.major >> 56) == 1;
  }
  EXPECT_GE(from_relations, min_from_relations);
  EXPECT_EQ(standalone, report.get("building_part:standalone"));
  // Three regions across the city, each from its extract.
  std::vector<OsmExtract> extracts(3);
  for (int k = 0; k < 3; ++k) {
    extracts[k].region.parts.push_back(
        Bounds2{{-1500.0 + 1000.0 * k, -1500.0}, {-500.0 + 1000.0 * k, 1500.0}});
    extracts[k].path = dir + "/" + std::to_string(k) + ".osm.pbf";
  }
  ASSERT_TRUE(write_osm_extracts(path, frame, whole->relations, extracts, {}).ok());
  for (const OsmExtract& e : extracts) {
    SCOPED_TRACE(e.path);
    ImportReport part_report;
    OsmImportOptions options;
    options.regions = {e.region};
    options.locations_on_ways = true;
    auto part = import_osm(e.path, frame, part_report, options);
    ASSERT_TRUE(part.ok()) << part.error().message;
    EXPECT_GT(part->model.buildings.size(), 50u);
    expect_in_ordinal_order(part->model, &ids, false);
  }
  // Through the corridor: its pieces of a street or an area follow each other.
  CityModel clipped = whole->model;
  clip_model(clipped, Corridor({{-800.0, -300.0}, {0.0, 200.0}, {900.0, -100.0}}, 60.0), report);
  std::size_t pieces = 0;
  for (const Street& s : clipped.streets) pieces += s.ordinal.piece > 0;
  EXPECT_GT(pieces, 0u);
  expect_in_ordinal_order(clipped, nullptr, false);
}
TEST(OsmImport, ListsFollowTheOrdinalWholeAndInEachRegion) {
  BERANN_REQUIRE_DATA(path_2016, "osm/monaco_2016-03-05.osm.pbf");
  BERANN_REQUIRE_DATA(path_2023, kMonaco);
  {
    SCOPED_TRACE(path_2016);
    expect_ordinals_of(path_2016, 4);
  }
  SCOPED_TRACE(path_2023);
  expect_ordinals_of(path_2023, 4);
}

// An import kept to no region at all (the plan's first pass) keeps no feature, yet gives the
// whole import's frame for the sea (every object it tested) and every coastline: what the
// plan takes from the whole input before it imports region by region.
// Two multipolygons completed by one way come in by that way's place among their members
// (libosmium's order), and their ordinals follow: relation 200's way 10 is its first member,
// relation 100's its third, so 200 comes first.
TEST(OsmImport, RelationsCompletedAtOneWayFollowItsPlaceAmongTheirMembers) {
  const std::string dir = test::fresh_temp_dir("osm_completion");
  const LocalFrame frame(GeoPoint{45.0, 7.0, 0.0});
  test::OsmXml xml(frame);
  xml.ring(1, 0, 0, 10, 10, "");
  xml.ring(2, 20, 0, 30, 10, "");
  xml.ring(3, 40, 0, 50, 10, "");
  xml.ring(10, 60, 0, 70, 10, "");
  const auto relation = [](int id, const std::vector<int>& ways) {
    std::string text = "<relation id=\"" + std::to_string(id) + "\">";
    for (const int w : ways)
      text += "<member type=\"way\" ref=\"" + std::to_string(w) + "\" role=\"outer\"/>";
    return text + "<tag k=\"type\" v=\"multipolygon\"/><tag k=\"natural\" v=\"water\"/>" +
           "</relation>\n";
  };
  xml.relation_text(relation(100, {1, 2, 10}) + relation(200, {10, 3}));
  ASSERT_TRUE(write_text_file(dir + "/two.osm", xml.text()).ok());
  ImportReport report;
  auto imported = import_osm(dir + "/two.osm", frame, report);
  ASSERT_TRUE(imported.ok()) << imported.error().message;
  const std::vector<Area>& areas = imported->model.areas;
  ASSERT_EQ(areas.size(), 5u);  // 3 rings of 100, 2 of 200
  EXPECT_EQ(areas.front().source_id, "osm:relation/200");
  EXPECT_EQ(areas.back().source_id, "osm:relation/100");
  expect_ordered(areas, "area", nullptr, false);
}

TEST(OsmImport, AnImportKeptToNoRegionGivesTheFrameAndTheCoastlines) {
  BERANN_REQUIRE_DATA(path, "osm/monaco_2016-03-05.osm.pbf");
  const LocalFrame frame(GeoPoint{43.735, 7.42, 0.0});
  ImportReport report;
  auto whole = import_osm(path, frame, report);
  ASSERT_TRUE(whole.ok()) << whole.error().message;
  OsmImportOptions nowhere;
  nowhere.regions.emplace_back();
  nowhere.regions.back().parts.push_back(Bounds2{glm::dvec2(1e9), glm::dvec2(1e9 + 1.0)});
  ImportReport survey_report;
  auto survey = import_osm(path, frame, survey_report, nowhere);
  ASSERT_TRUE(survey.ok()) << survey.error().message;
  const CityModel& m = survey->model;
  EXPECT_TRUE(m.buildings.empty() && m.streets.empty() && m.areas.empty() && m.waterways.empty() &&
              m.landmarks.empty());
  EXPECT_EQ(survey->considered_bounds.min, whole->considered_bounds.min);
  EXPECT_EQ(survey->considered_bounds.max, whole->considered_bounds.max);
  EXPECT_EQ(survey->coastlines, whole->coastlines);
  EXPECT_GT(survey->coastlines.size(), 20u);
  // The frame holds what the whole import kept.
  Bounds2 kept;
  for (const Building& b : whole->model.buildings) {
    const Bounds2 f = footprint_bounds(b);
    kept.add(f.min), kept.add(f.max);
  }
  for (const Street& s : whole->model.streets)
    for (const glm::dvec2& p : s.centerline) kept.add(p);
  EXPECT_LE(whole->considered_bounds.min.x, kept.min.x);
  EXPECT_LE(whole->considered_bounds.min.y, kept.min.y);
  EXPECT_GE(whole->considered_bounds.max.x, kept.max.x);
  EXPECT_GE(whole->considered_bounds.max.y, kept.max.y);
}

TEST(OsmImport, MissingFileIsAnErrorNamingIt) {
  const LocalFrame frame({43.73, 7.42, 0.0});
  ImportReport report;
  auto imported = import_osm("/nonexistent/x.osm.pbf", frame, report);
  ASSERT_FALSE(imported.ok());
  EXPECT_EQ(imported.error().message, "/nonexistent/x.osm.pbf: no such file");
}

}  // namespace
}  // namespace berann::bake
