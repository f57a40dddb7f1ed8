// Tiny city models written by the tests: one 10 m x 10 m x 10 m box building in RD New
// (EPSG:28992) near Delft, as CityJSON of several versions and as CityGML, plus helpers to
// measure what the importers made of it.
#pragma once

#include <string>

#include <glm/vec2.hpp>

#include <berann/geo/local_frame.hpp>
#include "bake/model.hpp"

namespace berann::test {

// The box's SW ground corner in EPSG:28992 (Delft centre) and its WGS84 position, the
// LocalFrame origin the tests use.
inline constexpr double kBoxX = 85000.0;
inline constexpr double kBoxY = 447500.0;
inline GeoPoint delft_origin() {
  return GeoPoint{52.0116, 4.3571, 0.0};
}
// ENU z includes the earth's curvature: about 1 mm across the box at its ~1 km from the origin.
inline constexpr double kCurvatureSlack_m = 0.005;

// CityJSON document of the box: `header` is inserted after "type" (version, metadata,
// transform ...), `vertices`/`objects` replace the defaults when not empty.
std::string box_cityjson(const std::string& header, const std::string& objects = "",
                         const std::string& vertices = "");

// The box as CityGML (`version` "1.0" or "2.0") with semantic boundary surfaces, with or
// without the model's gml:Envelope and its srsName (the file's only one).
std::string box_citygml(const std::string& version, bool with_srs = true,
                        bool with_envelope = true);

double footprint_area_m2(const bake::Building& b);       // holes subtracted
glm::dvec2 footprint_centroid(const bake::Building& b);  // area-weighted
double surface_area_m2(const bake::Building& b);         // sum of the triangles

}  // namespace berann::test
