// The bake's in-memory city model: what importers (OSM, CityGML, CityJSON, DEM) produce and
// the geometry stages (clip, triangulate, tessellate, LoA, pack) consume. Local ENU metres
// around the scene origin (berann::LocalFrame), +Z up. Offline only: never linked by the runtime.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <berann/scene/feature_class.hpp>

namespace berann::bake {

// Where a feature stands in the order one bake of the whole input gives (each list of the
// model is in ascending ordinal): what a bake of a region keeps of it, so that the features
// of regions imported apart merge into that order. `major` is the phase (top 8 bits: 0 OSM,
// 1 what follows the OSM objects of a list: standalone building parts, the sea; 2 the city
// model files) and the id the import completed the feature at (an OSM node or way: a
// multipolygon relation completes at its last member way; a city model building's file in
// the 24 bits above its place in that file's 32); `minor` the relation it
// was assembled from, after the completing way's place among its members (a way's own area:
// the largest, after the relations that way completes); `polygon` which of its outer rings
// (an area per ring); `piece` which piece of it the corridor left. The OSM ids are taken as
// positive, as published extracts have them (an editor's unsaved negative ids come first
// in libosmium's order, not in the ordinals').
struct Ordinal {
  std::uint64_t major = 0;
  std::uint64_t minor = 0;
  std::uint32_t polygon = 0;
  std::uint32_t piece = 0;
  auto operator<=>(const Ordinal&) const = default;
};
inline constexpr std::uint64_t ordinal_phase(std::uint64_t phase) {
  return phase << 56;
}

// A closed ring without the closing duplicate point. Outer rings counter-clockwise, holes
// clockwise (importers normalise winding).
using Ring = std::vector<glm::dvec2>;

struct Polygon {
  Ring outer;
  std::vector<Ring> holes;
};

// One extruded prism: footprint from base_z_m + min_height_m up to base_z_m + height_m.
struct BuildingPart {
  Polygon footprint;
  double min_height_m = 0.0;
  double height_m = 0.0;
  std::string roof_shape;  // OSM roof:shape where tagged ("flat", "gabled", ...); "" = flat
};

// A triangulated 3D surface (LoD2 city models): triangles in ENU, counter-clockwise seen from
// outside.
struct Triangle {
  glm::dvec3 a, b, c;
};

// How a building height was obtained (the rule is documented in the README).
enum class HeightSource : std::uint8_t { tagged_height, levels, model, default_value };

struct Building {
  Ordinal ordinal;
  std::string source_id;  // "osm:way/123", "cityjson:NL.IMBAG.Pand.0503...", "citygml:..."
  std::string name;
  std::vector<BuildingPart> parts;  // always set: footprint(s) with heights
  // Where building:part areas replaced the outline (OSM): the outline's ENU y span (lowest,
  // highest), how far the building reaches across the plan's strips; unset where the parts are
  // the outline.
  std::optional<std::pair<double, double>> outline_y;
  std::vector<Triangle> surfaces;  // set for LoD2 models; empty = extrude the parts
  HeightSource height_source = HeightSource::default_value;
  bool landmark = false;
  std::map<std::string, std::string> tags;  // the source's attributes worth keeping
};

// Street classes by importance (drives width, colour and the G2 major-street network).
enum class StreetClass : std::uint8_t {
  motorway,
  trunk,
  primary,
  secondary,
  tertiary,
  residential,
  service,
  pedestrian,
  path,
  rail
};

struct Street {
  Ordinal ordinal;
  std::string source_id;
  std::string name;
  StreetClass street_class = StreetClass::residential;
  std::vector<glm::dvec2> centerline;
  double width_m = 6.0;
  int layer = 0;  // OSM layer: bridges > 0, tunnels < 0
  bool bridge = false;
  bool tunnel = false;
};

struct Area {  // water, green spaces, landuse
  Ordinal ordinal;
  std::string source_id;
  std::string name;
  FeatureClass feature_class = FeatureClass::green;
  std::string kind;       // "park", "grass", "wood", "forest", "water", "river", "sea", ...
  std::string leaf_type;  // "broadleaved", "needleleaved", "mixed", "" if untagged
  Polygon polygon;
};

struct Waterway {  // rivers and streams as lines (their areas are Areas)
  Ordinal ordinal;
  std::string source_id;
  std::string name;
  std::vector<glm::dvec2> centerline;
  double width_m = 8.0;
};

struct Landmark {  // a point landmark without its own building (a tower, an attraction)
  Ordinal ordinal;
  std::string source_id;
  std::string name;
  std::string kind;
  glm::dvec2 position{0.0};
  double height_m = 20.0;
};

// A regular height grid in ENU: sample (i, j) at origin + (i * spacing_x, j * spacing_y).
struct TerrainGrid {
  glm::dvec2 origin{0.0};
  double spacing_x_m = 0.0;
  double spacing_y_m = 0.0;
  int columns = 0;
  int rows = 0;
  std::vector<float> heights_m;  // rows * columns, row-major, no voids left
  bool empty() const { return columns == 0 || rows == 0; }
};

struct CityModel {
  std::vector<Building> buildings;
  std::vector<Street> streets;
  std::vector<Area> areas;
  std::vector<Waterway> waterways;
  std::vector<Landmark> landmarks;
  TerrainGrid terrain;
};

}  // namespace berann::bake
