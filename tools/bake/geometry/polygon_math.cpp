#include "bake/geometry/polygon_math.hpp"

#include <algorithm>
#include <cmath>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

namespace berann::bake {

double signed_area(const Ring& ring) {
  double twice = 0.0;
  const std::size_t n = ring.size();
  for (std::size_t i = 0; i < n; ++i) {
    const glm::dvec2& a = ring[i];
    const glm::dvec2& b = ring[(i + 1) % n];
    twice += a.x * b.y - b.x * a.y;
  }
  return 0.5 * twice;
}

double polygon_area(const Polygon& polygon) {
  double area = std::abs(signed_area(polygon.outer));
  for (const Ring& hole : polygon.holes) area -= std::abs(signed_area(hole));
  return area;
}

namespace {
// Returns twice the signed area and accumulates 6 * area * centroid.
double ring_moments(const Ring& ring, glm::dvec2& moment) {
  double twice = 0.0;
  const std::size_t n = ring.size();
  if (n == 0) return 0.0;
  const glm::dvec2 ref = ring[0];  // relative to the first point: keeps precision
  for (std::size_t i = 0; i < n; ++i) {
    const glm::dvec2 a = ring[i] - ref;
    const glm::dvec2 b = ring[(i + 1) % n] - ref;
    const double cross = a.x * b.y - b.x * a.y;
    twice += cross;
    moment += (a + b) * cross + ref * (3.0 * cross);
  }
  return twice;
}
}  // namespace

glm::dvec2 polygon_centroid(const Polygon& polygon) {
  glm::dvec2 moment{0.0};
  double twice = std::abs(ring_moments(polygon.outer, moment));
  if (signed_area(polygon.outer) < 0.0) moment = -moment;
  for (const Ring& hole : polygon.holes) {
    glm::dvec2 hole_moment{0.0};
    const double hole_twice = ring_moments(hole, hole_moment);
    const double sign = hole_twice < 0.0 ? 1.0 : -1.0;  // holes subtract
    twice -= std::abs(hole_twice);
    moment += sign * hole_moment;
  }
  if (std::abs(twice) < 1e-9) {
    glm::dvec2 mean{0.0};
    for (const auto& p : polygon.outer) mean += p;
    return polygon.outer.empty() ? mean : mean / static_cast<double>(polygon.outer.size());
  }
  return moment / (3.0 * twice);
}

bool point_in_ring(const Ring& ring, const glm::dvec2& p) {
  bool inside = false;
  const std::size_t n = ring.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const glm::dvec2& a = ring[i];
    const glm::dvec2& b = ring[j];
    if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x) {
      inside = !inside;
    }
  }
  return inside;
}

bool point_in_polygon(const Polygon& polygon, const glm::dvec2& p) {
  if (!point_in_ring(polygon.outer, p)) return false;
  for (const Ring& hole : polygon.holes) {
    if (point_in_ring(hole, p)) return false;
  }
  return true;
}

namespace {
void clean_ring(Ring& ring) {
  constexpr double kMinStep2 = 1e-6;  // 1 mm squared
  Ring out;
  out.reserve(ring.size());
  for (const auto& p : ring) {
    if (out.empty()) {
      out.push_back(p);
      continue;
    }
    const glm::dvec2 d = p - out.back();
    if (glm::dot(d, d) > kMinStep2) out.push_back(p);
  }
  while (out.size() > 1) {
    const glm::dvec2 d = out.back() - out.front();
    if (glm::dot(d, d) > kMinStep2) break;
    out.pop_back();
  }
  ring = std::move(out);
}
}  // namespace

bool normalize_polygon(Polygon& polygon) {
  clean_ring(polygon.outer);
  if (polygon.outer.size() < 3 || std::abs(signed_area(polygon.outer)) < 1e-6) return false;
  if (signed_area(polygon.outer) < 0.0) std::reverse(polygon.outer.begin(), polygon.outer.end());
  std::vector<Ring> holes;
  for (Ring& hole : polygon.holes) {
    clean_ring(hole);
    if (hole.size() < 3 || std::abs(signed_area(hole)) < 1e-6) continue;
    if (signed_area(hole) > 0.0) std::reverse(hole.begin(), hole.end());
    holes.push_back(std::move(hole));
  }
  polygon.holes = std::move(holes);
  return true;
}

namespace {
void append_split_edge(std::vector<glm::dvec2>& out, const glm::dvec2& a, const glm::dvec2& b,
                       double max_edge_m) {
  out.push_back(a);
  if (max_edge_m <= 0.0) return;
  const double length = glm::length(b - a);
  const int pieces = static_cast<int>(std::ceil(length / max_edge_m));
  for (int k = 1; k < pieces; ++k) {
    out.push_back(a + (b - a) * (static_cast<double>(k) / pieces));
  }
}
}  // namespace

Ring densify_ring(const Ring& ring, double max_edge_m) {
  Ring out;
  out.reserve(ring.size());
  for (std::size_t i = 0; i < ring.size(); ++i) {
    append_split_edge(out, ring[i], ring[(i + 1) % ring.size()], max_edge_m);
  }
  return out;
}

std::vector<glm::dvec2> densify_polyline(const std::vector<glm::dvec2>& line, double max_edge_m) {
  std::vector<glm::dvec2> out;
  if (line.empty()) return out;
  out.reserve(line.size());
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    append_split_edge(out, line[i], line[i + 1], max_edge_m);
  }
  out.push_back(line.back());
  return out;
}

void Bounds2::add(const glm::dvec2& p) {
  min = glm::min(min, p);
  max = glm::max(max, p);
}

bool Bounds2::overlaps(const Bounds2& other) const {
  return min.x <= other.max.x && other.min.x <= max.x && min.y <= other.max.y &&
         other.min.y <= max.y;
}

namespace {
// A grid cell's key, and the cell range [lo, hi] of a span (clamped: far cells share keys).
std::uint64_t cell_key(std::int64_t i, std::int64_t j) {
  return (std::uint64_t(std::uint32_t(i)) << 32) | std::uint32_t(j);
}
constexpr double kGridReach = 1e6;  // cells beyond +-1e6 (of any size) are not gridded
constexpr std::int64_t kMostCells = 4096;
}  // namespace

bool Region::overlaps(const Bounds2& b) const {
  const auto any = [&](const auto& indices) {
    for (const std::uint32_t k : indices)
      if (parts[k].overlaps(b)) return true;
    return false;
  };
  // Empty or not a number: nothing to overlap.
  if (!(b.min.x <= b.max.x && b.min.y <= b.max.y)) return false;
  if (cells_.empty() && endless_.empty())
    return std::any_of(parts.begin(), parts.end(), [&](const Bounds2& p) { return p.overlaps(b); });
  if (any(endless_)) return true;
  const auto cell = [this](double v) {
    return std::int64_t(std::floor(std::clamp(v / cell_m_, -kGridReach, kGridReach)));
  };
  const std::int64_t i0 = cell(b.min.x), i1 = cell(b.max.x);
  const std::int64_t j0 = cell(b.min.y), j1 = cell(b.max.y);
  if (i1 < i0 || j1 < j0) return false;
  if ((i1 - i0 + 1) * (j1 - j0 + 1) > kMostCells)
    return std::any_of(parts.begin(), parts.end(), [&](const Bounds2& p) { return p.overlaps(b); });
  for (std::int64_t j = j0; j <= j1; ++j)
    for (std::int64_t i = i0; i <= i1; ++i)
      if (const auto it = cells_.find(cell_key(i, j)); it != cells_.end() && any(it->second))
        return true;
  return false;
}

Region Region::grown(double m) const {
  Region out;
  out.parts = parts;
  for (Bounds2& p : out.parts) p.min -= glm::dvec2(m), p.max += glm::dvec2(m);
  return out;
}

void Region::index(double cell_m) {
  cells_.clear();
  endless_.clear();
  if (!(cell_m > 0.0 && std::isfinite(cell_m))) return;  // not indexed: every part is tested
  cell_m_ = cell_m;
  for (std::uint32_t k = 0; k < parts.size(); ++k) {
    const Bounds2& p = parts[k];
    const double i0 = std::floor(p.min.x / cell_m), i1 = std::floor(p.max.x / cell_m);
    const double j0 = std::floor(p.min.y / cell_m), j1 = std::floor(p.max.y / cell_m);
    if (!(std::max({std::fabs(i0), std::fabs(i1), std::fabs(j0), std::fabs(j1)}) < kGridReach) ||
        (i1 - i0 + 1.0) * (j1 - j0 + 1.0) > double(kMostCells)) {
      endless_.push_back(k);
      continue;
    }
    for (auto j = std::int64_t(j0); j <= std::int64_t(j1); ++j)
      for (auto i = std::int64_t(i0); i <= std::int64_t(i1); ++i)
        cells_[cell_key(i, j)].push_back(k);
  }
}

Bounds2 footprint_bounds(const Building& b) {
  Bounds2 bounds;
  for (const BuildingPart& part : b.parts)
    for (const glm::dvec2& q : part.footprint.outer) bounds.add(q);
  return bounds;
}

Bounds2 ring_bounds(const Ring& ring) {
  Bounds2 b;
  for (const auto& p : ring) b.add(p);
  return b;
}

double polyline_length(const std::vector<glm::dvec2>& line) {
  double length = 0.0;
  for (std::size_t i = 0; i + 1 < line.size(); ++i) length += glm::length(line[i + 1] - line[i]);
  return length;
}

}  // namespace berann::bake
