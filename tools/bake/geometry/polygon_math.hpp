// Small planar helpers on the bake model's rings and polygons (ENU metres): signed area,
// centroid, point-in-polygon, winding normalisation, ring densification. Pure functions, no
// allocation beyond their results. Not a geometry library: triangulation is CGAL's
// (triangulate.hpp), clipping and offsetting Clipper's (corridor.hpp).
#pragma once

#include <cstdint>
#include <unordered_map>
#include <vector>

#include <glm/vec2.hpp>

#include "bake/model.hpp"

namespace berann::bake {

// Shoelace area: positive for counter-clockwise rings.
double signed_area(const Ring& ring);
// Outer area minus holes (absolute values), m^2.
double polygon_area(const Polygon& polygon);
// Area-weighted centroid of the outer ring minus holes; the vertex mean for degenerate rings.
glm::dvec2 polygon_centroid(const Polygon& polygon);
// Even-odd test against the outer ring and holes.
bool point_in_polygon(const Polygon& polygon, const glm::dvec2& p);
bool point_in_ring(const Ring& ring, const glm::dvec2& p);
// Drops the closing duplicate and consecutive duplicates (< 1 mm), makes the outer ring
// counter-clockwise and holes clockwise. Returns false when the outer ring is left with fewer
// than three points or no area.
bool normalize_polygon(Polygon& polygon);
// Splits every edge longer than max_edge_m into equal pieces no longer than max_edge_m
// (max_edge_m <= 0: unchanged). Closed rings include the closing edge; polylines do not.
Ring densify_ring(const Ring& ring, double max_edge_m);
std::vector<glm::dvec2> densify_polyline(const std::vector<glm::dvec2>& line, double max_edge_m);
// Axis-aligned bounds of a set of points.
struct Bounds2 {
  glm::dvec2 min{1e300};
  glm::dvec2 max{-1e300};
  void add(const glm::dvec2& p);
  bool empty() const { return min.x > max.x; }
  bool overlaps(const Bounds2& other) const;
};
Bounds2 ring_bounds(const Ring& ring);  // a ring's, or a line's
// The outer rings of a building's parts.
Bounds2 footprint_bounds(const Building& b);
// A union of rectangles (a tile job's cells: bake_jobs.hpp; a route corridor's segments:
// corridor.hpp); none: nothing.
struct Region {
  std::vector<Bounds2> parts;
  bool overlaps(const Bounds2& b) const;
  Region grown(double m) const;  // each rectangle grown by m on every side (not indexed)
  // For many parts (a long route's segments): a grid of cell_m squares listing the parts
  // over each, so that overlaps() tests those near b only.
  void index(double cell_m);

 private:
  double cell_m_ = 0.0;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells_;
  std::vector<std::uint32_t> endless_;  // parts too large for the grid: always tested
};
double polyline_length(const std::vector<glm::dvec2>& line);

}  // namespace berann::bake
