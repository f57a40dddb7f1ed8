#include "bake/geometry/triangulate.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <exception>
#include <limits>
#include <unordered_set>

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <glm/geometric.hpp>

#include "bake/geometry/polygon_math.hpp"

namespace berann::bake {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
struct FaceInfo {
  int nesting = -1;  // -1 = not visited; odd = inside the polygon
};
using VertexBase = CGAL::Triangulation_vertex_base_with_info_2<std::uint32_t, Kernel>;
using FaceBaseInfo = CGAL::Triangulation_face_base_with_info_2<FaceInfo, Kernel>;
using FaceBase = CGAL::Constrained_triangulation_face_base_2<Kernel, FaceBaseInfo>;
using Tds = CGAL::Triangulation_data_structure_2<VertexBase, FaceBase>;
// Exact_predicates_tag: crossing constraints (self-intersecting rings) get an intersection
// vertex instead of an exception.
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<Kernel, Tds, CGAL::Exact_predicates_tag>;
using Point = Kernel::Point_2;

// Flood fill from the infinite face: crossing a constrained edge increments the nesting
// level, so the polygon's inside (outer ring minus holes) has odd levels.
void mark_nesting(Cdt& cdt) {
  for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f) f->info().nesting = -1;
  std::deque<std::pair<Cdt::Face_handle, int>> border{{cdt.infinite_face(), 0}};
  while (!border.empty()) {
    auto [start, level] = border.front();
    border.pop_front();
    if (start->info().nesting != -1) continue;
    std::deque<Cdt::Face_handle> queue{start};
    while (!queue.empty()) {
      Cdt::Face_handle f = queue.front();
      queue.pop_front();
      if (f->info().nesting != -1) continue;
      f->info().nesting = level;
      for (int i = 0; i < 3; ++i) {
        Cdt::Face_handle n = f->neighbor(i);
        if (n->info().nesting != -1) continue;
        if (cdt.is_constrained(Cdt::Edge(f, i))) {
          border.emplace_back(n, level + 1);
        } else {
          queue.push_back(n);
        }
      }
    }
  }
}

void insert_ring(Cdt& cdt, const Ring& ring) {
  if (ring.size() < 3) return;
  std::vector<Cdt::Vertex_handle> handles;
  handles.reserve(ring.size());
  for (const auto& p : ring) handles.push_back(cdt.insert(Point(p.x, p.y)));
  for (std::size_t i = 0; i < handles.size(); ++i) {
    const auto a = handles[i];
    const auto b = handles[(i + 1) % handles.size()];
    if (a != b) cdt.insert_constraint(a, b);
  }
}

Result<Triangulation2> triangulate_impl(const Polygon& polygon, double max_edge_m) {
  Cdt cdt;
  insert_ring(cdt, densify_ring(polygon.outer, max_edge_m));
  for (const Ring& hole : polygon.holes) insert_ring(cdt, densify_ring(hole, max_edge_m));
  if (max_edge_m > 0.0) {
    // Steiner points on a grid: spacing max_edge / sqrt(2) keeps Delaunay edges near max_edge.
    const Bounds2 b = ring_bounds(polygon.outer);
    const double step = max_edge_m / std::sqrt(2.0);
    const double width = b.max.x - b.min.x;
    const double height = b.max.y - b.min.y;
    const int nx = static_cast<int>(width / step);
    const int ny = static_cast<int>(height / step);
    if (nx > 0 && ny > 0 && static_cast<double>(nx) * ny < 4e6) {
      std::vector<Point> steiner;
      for (int j = 1; j <= ny; ++j) {
        for (int i = 1; i <= nx; ++i) {
          const glm::dvec2 p{b.min.x + (width / (nx + 1)) * i, b.min.y + (height / (ny + 1)) * j};
          if (point_in_polygon(polygon, p)) steiner.emplace_back(p.x, p.y);
        }
      }
      cdt.insert(steiner.begin(), steiner.end());
    }
  }
  if (cdt.dimension() < 2) {
    return Error{"triangulation covers nothing (degenerate or zero-area rings)"};
  }
  mark_nesting(cdt);

  Triangulation2 out;
  std::uint32_t next = 0;
  for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v) {
    v->info() = std::numeric_limits<std::uint32_t>::max();
  }
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (f->info().nesting % 2 != 1) continue;
    for (int i = 0; i < 3; ++i) {
      auto v = f->vertex(i);
      if (v->info() == std::numeric_limits<std::uint32_t>::max()) {
        v->info() = next++;
        out.points.emplace_back(v->point().x(), v->point().y());
      }
      out.indices.push_back(v->info());
    }
  }
  if (out.indices.empty()) {
    return Error{"triangulation covers nothing (degenerate or zero-area rings)"};
  }
  return out;
}

}  // namespace

double Triangulation2::area_m2() const {
  double area = 0.0;
  for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
    const glm::dvec2 a = points[indices[t]];
    const glm::dvec2 b = points[indices[t + 1]];
    const glm::dvec2 c = points[indices[t + 2]];
    area += 0.5 * ((b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y));
  }
  return area;
}

std::size_t count_unique_edges(const std::vector<std::uint32_t>& indices) {
  std::unordered_set<std::uint64_t> edges;
  edges.reserve(indices.size());
  for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
    for (int k = 0; k < 3; ++k) {
      std::uint64_t a = indices[t + k];
      std::uint64_t b = indices[t + (k + 1) % 3];
      if (a > b) std::swap(a, b);
      edges.insert((a << 32) | b);
    }
  }
  return edges.size();
}

double longest_edge_xy(const std::vector<glm::dvec2>& points,
                       const std::vector<std::uint32_t>& indices) {
  double longest = 0.0;
  for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
    for (int k = 0; k < 3; ++k) {
      longest = std::max(longest, glm::length(points[indices[t + k]] -
                                              points[indices[t + (k + 1) % 3]]));
    }
  }
  return longest;
}

namespace {
std::size_t split_vertices(std::size_t v, std::size_t e, std::size_t f, std::size_t pieces) {
  const std::size_t k = std::max<std::size_t>(pieces, 1);
  return v + e * (k - 1) + f * (k - 1) * (k > 1 ? k - 2 : 0) / 2;
}
std::size_t pieces_for(double longest_m, double max_edge_m) {
  if (max_edge_m <= 0.0) return 1;
  return std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(longest_m / max_edge_m)));
}
}  // namespace

std::size_t TessellationStats::uniform_vertices(std::size_t pieces) const {
  return split_vertices(base_vertices, base_edges, base_faces, pieces);
}

std::size_t TessellationStats::uniform_pieces(double max_edge) const {
  return pieces_for(longest_base_edge_m, max_edge);
}

void TessellationStats::add_base(std::size_t vertices, std::size_t edges, std::size_t faces,
                                 double longest_m) {
  base_vertices += vertices;
  base_edges += edges;
  base_faces += faces;
  uniform_per_shape_vertices += split_vertices(vertices, edges, faces, pieces_for(longest_m, max_edge_m));
  longest_base_edge_m = std::max(longest_base_edge_m, longest_m);
}

void TessellationStats::merge(const TessellationStats& other) {
  base_vertices += other.base_vertices;
  base_edges += other.base_edges;
  base_faces += other.base_faces;
  longest_base_edge_m = std::max(longest_base_edge_m, other.longest_base_edge_m);
  uniform_per_shape_vertices += other.uniform_per_shape_vertices;
  adaptive_vertices += other.adaptive_vertices;
}

Result<Triangulation2> triangulate(const Polygon& polygon, double max_edge_m,
                                   TessellationStats* stats) {
  try {
    auto refined = triangulate_impl(polygon, max_edge_m);
    if (!refined.ok() || stats == nullptr) return refined;
    auto base = max_edge_m > 0.0 ? triangulate_impl(polygon, 0.0) : refined;
    if (base.ok()) {
      stats->add_base(base->points.size(), count_unique_edges(base->indices),
                      base->indices.size() / 3, longest_edge_xy(base->points, base->indices));
    }
    stats->adaptive_vertices += refined->points.size();
    return refined;
  } catch (const std::exception& e) {
    return Error{std::string("triangulation failed: ") + e.what()};
  }
}

}  // namespace berann::bake
