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
      // Scanlines: each grid row's even-odd intervals from the rings' crossings, so the cost is
      // rows x ring edges + points, not points x ring edges.
      std::vector<Point> steiner;
      std::vector<double> crossings;
      for (int j = 1; j <= ny; ++j) {
        const double y = b.min.y + (height / (ny + 1)) * j;
        crossings.clear();
        auto cross = [&](const Ring& r) {
          for (std::size_t k = 0; k < r.size(); ++k) {
            const glm::dvec2& p0 = r[k];
            const glm::dvec2& p1 = r[(k + 1) % r.size()];
            if ((p0.y > y) != (p1.y > y)) {
              crossings.push_back(p0.x + (y - p0.y) * (p1.x - p0.x) / (p1.y - p0.y));
            }
          }
        };
        cross(polygon.outer);
        for (const Ring& hole : polygon.holes) cross(hole);
        std::sort(crossings.begin(), crossings.end());
        const double dx = width / (nx + 1);
        for (std::size_t k = 0; k + 1 < crossings.size(); k += 2) {
          // Grid columns strictly inside [crossings[k], crossings[k + 1]], half a step clear.
          const int i0 =
              std::max(1, static_cast<int>(std::ceil((crossings[k] - b.min.x) / dx + 0.5)));
          const int i1 =
              std::min(nx, static_cast<int>(std::floor((crossings[k + 1] - b.min.x) / dx - 0.5)));
          for (int i = i0; i <= i1; ++i) steiner.emplace_back(b.min.x + dx * i, y);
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
      longest =
          std::max(longest, glm::length(points[indices[t + k]] - points[indices[t + (k + 1) % 3]]));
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
  uniform_per_shape_vertices +=
      split_vertices(vertices, edges, faces, pieces_for(longest_m, max_edge_m));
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
    // The unsplit triangulation by Euler's formula (no second CDT): n ring points and h holes
    // give n - 2 + 2h triangles and n + F - 1 + h edges; its longest edge is taken from the
    // rings (interior diagonals are not measured).
    std::size_t n = polygon.outer.size();
    double longest = 0.0;
    auto ring_longest = [&longest](const Ring& r) {
      for (std::size_t i = 0; i < r.size(); ++i) {
        longest = std::max(longest, glm::length(r[(i + 1) % r.size()] - r[i]));
      }
    };
    ring_longest(polygon.outer);
    for (const Ring& hole : polygon.holes) {
      n += hole.size();
      ring_longest(hole);
    }
    const std::size_t h = polygon.holes.size();
    const std::size_t faces = n + 2 * h >= 2 ? n + 2 * h - 2 : 0;
    stats->add_base(n, n + faces + h - 1, faces, longest);
    stats->adaptive_vertices += refined->points.size();
    return refined;
  } catch (const std::exception& e) {
    return Error{std::string("triangulation failed: ") + e.what()};
  }
}

}  // namespace berann::bake
