#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "bake/geometry/mesh_builder.hpp"
#include "bake/geometry/polygon_math.hpp"

namespace berann::bake {

namespace {

void add_cap(const Triangulation2& tri, double z_m, double base_z_m, bool facing_up,
             MeshBuilder& out) {
  const glm::vec3 normal{0.0f, 0.0f, facing_up ? 1.0f : -1.0f};
  const std::uint32_t first = static_cast<std::uint32_t>(out.vertex_count());
  const auto above = static_cast<float>(z_m - base_z_m);
  for (const auto& p : tri.points) out.add_vertex({p.x, p.y, z_m}, normal, above);
  for (std::size_t t = 0; t + 2 < tri.indices.size(); t += 3) {
    const std::uint32_t a = first + tri.indices[t];
    const std::uint32_t b = first + tri.indices[t + 1];
    const std::uint32_t c = first + tri.indices[t + 2];
    if (facing_up) {
      out.add_triangle(a, b, c);
    } else {
      out.add_triangle(a, c, b);
    }
  }
}

// Walls of one ring from ground(p) + bottom_m to ground(p) + top_m, with the class
// parameters bottom_above / top_above: outer rings are counter-clockwise and holes clockwise,
// so (dy, -dx) of each edge points out of the solid in both cases.
void add_walls(const Ring& ring, const GroundHeight& ground, double bottom_m, double top_m,
               float bottom_above, float top_above, double max_edge_m, MeshBuilder& out,
               TessellationStats* stats) {
  const Ring dense = densify_ring(ring, max_edge_m);
  const std::size_t n = dense.size();
  for (std::size_t i = 0; i < n; ++i) {
    const glm::dvec2 a = dense[i];
    const glm::dvec2 b = dense[(i + 1) % n];
    const glm::dvec2 d = b - a;
    const double length = glm::length(d);
    if (length < 1e-6) continue;
    const glm::vec3 normal{static_cast<float>(d.y / length), static_cast<float>(-d.x / length),
                           0.0f};
    const double za = ground(a), zb = ground(b);
    const std::uint32_t v0 = out.add_vertex({a.x, a.y, za + bottom_m}, normal, bottom_above);
    const std::uint32_t v1 = out.add_vertex({b.x, b.y, zb + bottom_m}, normal, bottom_above);
    const std::uint32_t v2 = out.add_vertex({b.x, b.y, zb + top_m}, normal, top_above);
    const std::uint32_t v3 = out.add_vertex({a.x, a.y, za + top_m}, normal, top_above);
    out.add_triangle(v0, v1, v2);
    out.add_triangle(v0, v2, v3);
  }
  if (stats != nullptr) {
    // Unsplit: 4 vertices, 5 edges, 2 faces per ring edge.
    double longest = 0.0;
    for (std::size_t i = 0; i < ring.size(); ++i) {
      longest = std::max(longest, glm::length(ring[(i + 1) % ring.size()] - ring[i]));
    }
    stats->add_base(4 * ring.size(), 5 * ring.size(), 2 * ring.size(), longest);
    stats->adaptive_vertices += 4 * n;
  }
}

}  // namespace

Result<double> add_extruded_part(const BuildingPart& part, double base_z_m, double max_edge_m,
                                 MeshBuilder& out, TessellationStats* stats) {
  auto tri = triangulate(part.footprint, max_edge_m, stats);
  if (!tri.ok()) return tri.error();
  const double bottom = base_z_m + part.min_height_m;
  const double top = base_z_m + std::max(part.height_m, part.min_height_m + 0.5);
  add_cap(*tri, top, base_z_m, true, out);
  if (part.min_height_m > 0.0) add_cap(*tri, bottom, base_z_m, false, out);
  const GroundHeight base = [base_z_m](const glm::dvec2&) { return base_z_m; };
  const auto bottom_above = static_cast<float>(bottom - base_z_m);
  const auto top_above = static_cast<float>(top - base_z_m);
  add_walls(part.footprint.outer, base, bottom - base_z_m, top - base_z_m, bottom_above, top_above,
            max_edge_m, out, stats);
  for (const Ring& hole : part.footprint.holes) {
    add_walls(hole, base, bottom - base_z_m, top - base_z_m, bottom_above, top_above, max_edge_m,
              out, stats);
  }
  return tri->area_m2();
}

Result<double> add_draped_prism(const Polygon& footprint, const GroundHeight& ground,
                                double height_m, double sink_m, double max_edge_m, MeshBuilder& out,
                                TessellationStats* stats) {
  auto tri = triangulate(footprint, max_edge_m, stats);
  if (!tri.ok()) return tri.error();
  const glm::vec3 up{0.0f, 0.0f, 1.0f};
  const auto h = static_cast<float>(height_m);
  const std::uint32_t first = static_cast<std::uint32_t>(out.vertex_count());
  for (const auto& p : tri->points) out.add_vertex({p.x, p.y, ground(p) + height_m}, up, h);
  for (std::size_t t = 0; t + 2 < tri->indices.size(); t += 3)
    out.add_triangle(first + tri->indices[t], first + tri->indices[t + 1],
                     first + tri->indices[t + 2]);
  add_walls(footprint.outer, ground, -sink_m, height_m, 0.0f, h, max_edge_m, out, stats);
  for (const Ring& hole : footprint.holes)
    add_walls(hole, ground, -sink_m, height_m, 0.0f, h, max_edge_m, out, stats);
  return tri->area_m2();
}

Result<double> add_draped_polygon(const Polygon& polygon, const GroundHeight& ground,
                                  double z_offset_m, double max_edge_m, MeshBuilder& out,
                                  TessellationStats* stats) {
  auto tri = triangulate(polygon, max_edge_m, stats);
  if (!tri.ok()) return tri.error();
  const glm::vec3 up{0.0f, 0.0f, 1.0f};
  const std::uint32_t first = static_cast<std::uint32_t>(out.vertex_count());
  for (const auto& p : tri->points) out.add_vertex({p.x, p.y, ground(p) + z_offset_m}, up);
  for (std::size_t t = 0; t + 2 < tri->indices.size(); t += 3) {
    out.add_triangle(first + tri->indices[t], first + tri->indices[t + 1],
                     first + tri->indices[t + 2]);
  }
  return tri->area_m2();
}

void add_ribbon(const std::vector<glm::dvec2>& centerline, double width_m,
                const GroundHeight& ground, double z_offset_m, double max_edge_m, MeshBuilder& out,
                TessellationStats* stats) {
  const std::vector<glm::dvec2> line = densify_polyline(centerline, max_edge_m);
  if (line.size() < 2) return;
  const double half = 0.5 * width_m;
  const glm::vec3 up{0.0f, 0.0f, 1.0f};
  auto direction = [&](std::size_t i) {
    const glm::dvec2 d = line[i + 1] - line[i];
    const double length = glm::length(d);
    return length > 1e-9 ? d / length : glm::dvec2{1.0, 0.0};
  };
  std::uint32_t prev_left = 0;
  std::uint32_t prev_right = 0;
  for (std::size_t i = 0; i < line.size(); ++i) {
    glm::dvec2 normal;  // left-pointing offset direction, mitred
    double scale = 1.0;
    if (i == 0) {
      const glm::dvec2 d = direction(0);
      normal = {-d.y, d.x};
    } else if (i + 1 == line.size()) {
      const glm::dvec2 d = direction(i - 1);
      normal = {-d.y, d.x};
    } else {
      const glm::dvec2 d0 = direction(i - 1);
      const glm::dvec2 d1 = direction(i);
      const glm::dvec2 n0{-d0.y, d0.x};
      const glm::dvec2 n1{-d1.y, d1.x};
      glm::dvec2 sum = n0 + n1;
      const double length = glm::length(sum);
      normal = length > 1e-9 ? sum / length : n0;
      const double cos_half = glm::dot(normal, n0);
      scale = std::min(1.0 / std::max(cos_half, 1e-3), 3.0);  // miter limit 3
    }
    const glm::dvec2 left = line[i] + normal * (half * scale);
    const glm::dvec2 right = line[i] - normal * (half * scale);
    const std::uint32_t l = out.add_vertex({left.x, left.y, ground(left) + z_offset_m}, up, -1.0f);
    const std::uint32_t r =
        out.add_vertex({right.x, right.y, ground(right) + z_offset_m}, up, 1.0f);
    if (i > 0) {
      out.add_triangle(prev_right, r, l);
      out.add_triangle(prev_right, l, prev_left);
    }
    prev_left = l;
    prev_right = r;
  }
  if (stats != nullptr) {
    double longest = 0.0;
    for (std::size_t i = 0; i + 1 < centerline.size(); ++i) {
      longest = std::max(longest, glm::length(centerline[i + 1] - centerline[i]));
    }
    const std::size_t segments = centerline.size() - 1;
    stats->add_base(2 * centerline.size(), 1 + 3 * segments, 2 * segments, longest);
    stats->adaptive_vertices += 2 * line.size();
  }
}

void add_surfaces(const std::vector<Triangle>& surfaces, double z_offset_m, double max_edge_m,
                  MeshBuilder& out, TessellationStats* stats) {
  const glm::dvec3 shift{0.0, 0.0, z_offset_m};
  double base_z = 1e300;  // the model's lowest point: its class parameter is height above it
  for (const Triangle& t : surfaces) base_z = std::min({base_z, t.a.z, t.b.z, t.c.z});
  auto above = [base_z](const glm::dvec3& p) { return static_cast<float>(p.z - base_z); };
  std::vector<std::uint32_t> row, next_row;
  for (const Triangle& t : surfaces) {
    const glm::dvec3 cross = glm::cross(t.b - t.a, t.c - t.a);
    const double length = glm::length(cross);
    if (length < 1e-9) continue;
    const glm::vec3 normal = glm::vec3(cross / length);
    // Split into k x k similar triangles so no edge is longer than the bend's budget: a
    // long roof or wall edge would otherwise be a chord across the bend.
    const double longest =
        std::max({glm::length(t.b - t.a), glm::length(t.c - t.b), glm::length(t.a - t.c)});
    const int k = max_edge_m > 0.0
                      ? std::clamp(static_cast<int>(std::ceil(longest / max_edge_m)), 1, 256)
                      : 1;
    if (stats) {
      stats->add_base(3, 3, 1, longest);
      stats->adaptive_vertices += std::size_t((k + 1) * (k + 2) / 2);
    }
    auto vertex = [&](int i, int j) {  // i steps along a->b, j along a->c
      const glm::dvec3 p = t.a + (t.b - t.a) * (double(i) / k) + (t.c - t.a) * (double(j) / k);
      return out.add_vertex(p + shift, normal, above(p));
    };
    row.clear();
    for (int i = 0; i <= k; ++i) row.push_back(vertex(i, 0));
    for (int j = 1; j <= k; ++j) {
      next_row.clear();
      for (int i = 0; i <= k - j; ++i) next_row.push_back(vertex(i, j));
      for (int i = 0; i < k - j + 1; ++i) {
        out.add_triangle(row[i], row[i + 1], next_row[i]);
        if (i + 1 < static_cast<int>(next_row.size()))
          out.add_triangle(row[i + 1], next_row[i + 1], next_row[i]);
      }
      std::swap(row, next_row);
    }
  }
}

}  // namespace berann::bake
