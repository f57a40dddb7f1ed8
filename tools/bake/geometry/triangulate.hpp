// Triangulation of polygons with holes: CGAL's constrained Delaunay triangulation (rings
// inserted as constraints, faces kept by nesting depth, so holes and even self-touching rings
// come out right), optionally refined for the bend: ring edges split to max_edge_m and Steiner
// points on a max_edge_m grid inside, so no triangle edge is much longer than max_edge_m.
// Why CGAL (and not earcut, Boost.Geometry or Clipper): docs/scene_pack.md, "Triangulation".
// Does not extrude or place anything in 3D (extrude.hpp does).
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>

#include <berann/core/result.hpp>
#include "bake/model.hpp"

namespace berann::bake {

struct Triangulation2 {
  std::vector<glm::dvec2> points;
  std::vector<std::uint32_t> indices;  // counter-clockwise triangles
  double area_m2() const;
};

// The cost of the bend-aware tessellation, summed over everything it touched: the mesh as it
// would be with no splitting (base_*), what the adaptive rule made, and the longest edge of
// the unsplit meshes (what uniform splitting of everything has to meet).
struct TessellationStats {
  double max_edge_m = 0.0;  // the budget the adaptive rule used (set by the scene builder)
  std::size_t base_vertices = 0;
  std::size_t base_edges = 0;
  std::size_t base_faces = 0;
  std::size_t adaptive_vertices = 0;
  // Uniform splitting per shape (one polygon, wall ring or ribbon): every edge of the shape
  // split into as many pieces as its longest edge needs for max_edge_m.
  std::size_t uniform_per_shape_vertices = 0;
  double longest_base_edge_m = 0.0;
  // Vertices if every edge were split into `pieces` (the same count everywhere) and every
  // triangle filled accordingly: V + E (k - 1) + F (k - 1)(k - 2) / 2.
  std::size_t uniform_vertices(std::size_t pieces) const;
  // Pieces per edge that uniform splitting needs so the longest edge meets max_edge_m.
  std::size_t uniform_pieces(double max_edge_m) const;
  void add_base(std::size_t vertices, std::size_t edges, std::size_t faces, double longest_m);
  void merge(const TessellationStats& other);
};

// max_edge_m <= 0: no refinement (the rings' own points only). A polygon whose triangulation
// covers none of its area (all rings degenerate) is an error.
Result<Triangulation2> triangulate(const Polygon& polygon, double max_edge_m,
                                   TessellationStats* stats = nullptr);

// Counts unique edges of an indexed triangle list (for the uniform-splitting comparison).
std::size_t count_unique_edges(const std::vector<std::uint32_t>& indices);
double longest_edge_xy(const std::vector<glm::dvec2>& points,
                       const std::vector<std::uint32_t>& indices);

}  // namespace berann::bake
