/// @file
/// Routes from files: GPX 1.0/1.1 (`<rte>/<rtept>` preferred, else every `<trk>/<trkseg>/<trkpt>`)
/// and GeoJSON (LineString, MultiLineString, a Feature or the first line of a
/// FeatureCollection) into WGS84 points with a name, and from there into an ENU polyline with
/// cumulative distances. The GPX reader is a small hand-written XML scanner (elements,
/// attributes, comments, CDATA, the five entities); it is not a validating XML parser.
/// Bad points are skipped and counted, never fatal.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <glm/vec2.hpp>

#include <berann/core/result.hpp>
#include <berann/geo/local_frame.hpp>

namespace berann {

struct Route {
  std::string name;              ///< `<rte>`/`<trk>`/`<metadata>` name or GeoJSON properties.name
  std::vector<GeoPoint> points;  ///< WGS84, in travel order; alt_m 0 where the file has none
  int skipped_points = 0;        ///< points with missing or out-of-range coordinates
  std::vector<std::string> warnings;  ///< the first few reasons, with file:line
};

/// By extension (.gpx, .geojson, .json), else by the first non-blank character.
Result<Route> load_route(const std::string& path);
Result<Route> parse_gpx(std::string_view text, const std::string& name_for_errors);
Result<Route> parse_geojson(std::string_view text, const std::string& name_for_errors);
/// A GPX 1.1 document with the route as one `<rte>`.
std::string route_to_gpx(const Route& route);

/// The route in a local ENU frame: points closer than min_spacing_m to the previous one are
/// dropped (a stationary logger repeats its position), s_m[i] is the distance along the route.
struct RoutePolyline {
  std::vector<glm::dvec2> pos_enu;
  std::vector<double> s_m;
  double length_m() const { return s_m.empty() ? 0.0 : s_m.back(); }
  /// The point `s` metres along the route, clamped to its ends (needs two points or more).
  glm::dvec2 point_at(double s) const;
};
RoutePolyline to_enu_polyline(const Route& route, const LocalFrame& frame,
                              double min_spacing_m = 0.5);

}  // namespace berann
