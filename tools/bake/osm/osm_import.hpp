// OpenStreetMap import (.osm.pbf, .osm, .osm.bz2) through libosmium: buildings (and
// building:part replacing their building's outline), multipolygons with holes, streets and
// railways by class with widths and names, bridges/tunnels by layer, water areas and
// waterways, coastline ways, green spaces by kind with leaf type, point landmarks. Tag rules:
// osm_tags.hpp. Every dropped object is counted in the report with a warning naming the file
// and the object ("monaco.osm.pbf: way/123: ..."); a truncated or unreadable file is an error.
// Does not clip, triangulate or decide LoA (scene_builder.hpp does).
#pragma once

#include <string>
#include <vector>

#include <berann/core/result.hpp>
#include <berann/geo/local_frame.hpp>
#include "bake/import_report.hpp"
#include "bake/model.hpp"

namespace berann::bake {

struct OsmImport {
  CityModel model;
  std::vector<std::vector<glm::dvec2>> coastlines;  // natural=coastline ways, land on the left
};

Result<OsmImport> import_osm(const std::string& path, const LocalFrame& frame,
                             ImportReport& report);

// The centre of the file's header bounding box, or of its nodes where the header has none:
// the default scene origin when no route is given.
Result<GeoPoint> osm_extent_center(const std::string& path);

}  // namespace berann::bake
