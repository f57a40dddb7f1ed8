// Small hand-made inputs for the bake tests: rectangles, buildings, streets, a temp folder.
#pragma once

#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

#include <berann/core/file_io.hpp>
#include <berann/geo/local_frame.hpp>
#include "bake/model.hpp"
#include "bake/osm/osm_import.hpp"

namespace berann::test {

inline bake::Ring rectangle(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

inline bake::Building box_building(const std::string& id, double x0, double y0, double x1,
                                   double y1, double height_m) {
  bake::Building b;
  b.source_id = id;
  bake::BuildingPart part;
  part.footprint.outer = rectangle(x0, y0, x1, y1);
  part.height_m = height_m;
  b.parts.push_back(part);
  b.height_source = bake::HeightSource::tagged_height;
  return b;
}

inline bake::Street street(const std::string& id, glm::dvec2 a, glm::dvec2 b,
                           bake::StreetClass cls = bake::StreetClass::residential,
                           double width_m = 6.0) {
  bake::Street s;
  s.source_id = id;
  s.name = id;
  s.street_class = cls;
  s.centerline = {a, b};
  s.width_m = width_m;
  return s;
}

// A fresh folder under the system temp dir (per process, so parallel runs do not collide),
// removed first if it exists.
inline std::string fresh_temp_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("berann_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

// Every file under `dir` (its path relative to it) with its bytes.
inline std::map<std::string, std::vector<std::uint8_t>> files_under(const std::string& dir) {
  std::map<std::string, std::vector<std::uint8_t>> out;
  for (const auto& f : std::filesystem::recursive_directory_iterator(dir))
    if (f.is_regular_file())
      out[std::filesystem::relative(f.path(), dir).string()] = *read_binary_file(f.path().string());
  return out;
}

// The pack (or folder) in `got` is the one in `expected`: the same files, byte for byte
// (`what`: the case).
inline void expect_same_pack(const std::string& expected, const std::string& got,
                             const std::string& what) {
  const auto a = files_under(expected), b = files_under(got);
  ASSERT_EQ(b.size(), a.size()) << what;
  for (const auto& [name, bytes] : a) {
    const auto it = b.find(name);
    ASSERT_NE(it, b.end()) << what << ": " << name;
    EXPECT_TRUE(it->second == bytes) << what << ": " << name << " differs";
  }
}

// The whole import of `path` with its multipolygons recorded, what extracts are cut by;
// nullopt (the error printed) where it fails.
inline std::optional<bake::OsmImport> import_recording_relations(
    const std::string& path, const LocalFrame& frame, bake::ImportReport* report = nullptr) {
  bake::ImportReport own;
  bake::OsmImportOptions record;
  record.record_relations = true;
  auto whole = bake::import_osm(path, frame, report != nullptr ? *report : own, record);
  if (!whole.ok()) {
    std::fprintf(stderr, "%s\n", whole.error().message.c_str());
    return std::nullopt;
  }
  return std::move(whole).value();
}

// A hand-written OSM XML file in local metres: nodes, ways and relations added in the order
// of their ids (as libosmium wants), then text().
class OsmXml {
 public:
  explicit OsmXml(const LocalFrame& frame) : frame_(frame) {}
  int node(double x, double y, const std::string& tags = "") {
    const GeoPoint g = frame_.to_geo({x, y, 0.0});
    char text[160];
    std::snprintf(text, sizeof text, "<node id=\"%d\" lat=\"%.9f\" lon=\"%.9f\"", next_, g.lat_deg,
                  g.lon_deg);
    nodes_ += std::string(text) + (tags.empty() ? "/>\n" : ">" + tags + "</node>\n");
    return next_++;
  }
  void line(int id, const std::vector<std::pair<double, double>>& points, const std::string& tags) {
    std::string refs;
    for (const auto& [x, y] : points) refs += "<nd ref=\"" + std::to_string(node(x, y)) + "\"/>";
    ways_ += "<way id=\"" + std::to_string(id) + "\">" + refs + tags + "</way>\n";
  }
  // A closed way around the rectangle.
  void ring(int id, double x0, double y0, double x1, double y1, const std::string& tags) {
    std::string refs;
    int first = 0;
    for (const auto& [x, y] : {std::pair{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}) {
      const int n = node(x, y);
      if (first == 0) first = n;
      refs += "<nd ref=\"" + std::to_string(n) + "\"/>";
    }
    refs += "<nd ref=\"" + std::to_string(first) + "\"/>";
    ways_ += "<way id=\"" + std::to_string(id) + "\">" + refs + tags + "</way>\n";
  }
  void way_text(const std::string& text) { ways_ += text; }
  void relation_text(const std::string& text) { relations_ += text; }
  std::string text() const {
    return "<?xml version=\"1.0\"?>\n<osm version=\"0.6\">\n" + nodes_ + ways_ + relations_ +
           "</osm>\n";
  }

 private:
  LocalFrame frame_;
  std::string nodes_, ways_, relations_;
  int next_ = 1;
};

}  // namespace berann::test
