// Small hand-made inputs for the bake tests: rectangles, buildings, streets, a temp folder.
#pragma once

#include <filesystem>
#include <string>

#include <unistd.h>

#include "bake/model.hpp"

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

}  // namespace berann::test
