#include "bake/osm/coastline.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <set>

#include <clipper.hpp>

#include "bake/geometry/clipper_paths.hpp"

namespace berann::bake {

namespace {

using Line = std::vector<glm::dvec2>;

bool same_point(const glm::dvec2& a, const glm::dvec2& b) {
  return std::abs(a.x - b.x) < 1e-3 && std::abs(a.y - b.y) < 1e-3;
}

// Joins chains whose end is another's start: each open chain in turn, while one starts where
// it ends, takes the first such (in order) onto its end. The starts are found through a grid
// of same_point's reach (the 3 x 3 cells around an end hold every start within it), so the
// time grows with the chains, not with their square.
std::vector<Line> join_chains(std::vector<Line> lines) {
  constexpr double kCell = 1e-3;
  using Cell = std::pair<std::int64_t, std::int64_t>;
  const auto cell_of = [](const glm::dvec2& p) {
    return Cell{static_cast<std::int64_t>(std::floor(p.x / kCell)),
                static_cast<std::int64_t>(std::floor(p.y / kCell))};
  };
  std::map<Cell, std::set<std::size_t>> starts;  // the chains by the cell of their start
  for (std::size_t i = 0; i < lines.size(); ++i)
    if (!lines[i].empty()) starts[cell_of(lines[i].front())].insert(i);
  // The first chain but `i` that starts where `i` ends; lines.size(): none.
  const auto successor = [&](std::size_t i) {
    const glm::dvec2 end = lines[i].back();
    const Cell c = cell_of(end);
    std::size_t best = lines.size();
    for (std::int64_t dy = -1; dy <= 1; ++dy)
      for (std::int64_t dx = -1; dx <= 1; ++dx) {
        const auto it = starts.find({c.first + dx, c.second + dy});
        if (it == starts.end()) continue;
        for (const std::size_t j : it->second) {
          if (j >= best) break;
          if (j != i && same_point(end, lines[j].front())) {
            best = j;
            break;
          }
        }
      }
    return best;
  };
  for (std::size_t i = 0; i < lines.size(); ++i) {
    while (!lines[i].empty() && !same_point(lines[i].front(), lines[i].back())) {
      const std::size_t j = successor(i);
      if (j == lines.size()) break;
      lines[i].insert(lines[i].end(), lines[j].begin() + 1, lines[j].end());
      starts[cell_of(lines[j].front())].erase(j);
      lines[j].clear();
    }
  }
  std::vector<Line> out;
  for (Line& l : lines) {
    if (l.size() >= 2) out.push_back(std::move(l));
  }
  return out;
}

// Liang-Barsky: the part of segment a-b inside the rectangle, as parameters [t0, t1].
bool clip_segment(const glm::dvec2& a, const glm::dvec2& b, const Bounds2& r, double& t0,
                  double& t1) {
  t0 = 0.0;
  t1 = 1.0;
  const glm::dvec2 d = b - a;
  const double p[4] = {-d.x, d.x, -d.y, d.y};
  const double q[4] = {a.x - r.min.x, r.max.x - a.x, a.y - r.min.y, r.max.y - a.y};
  for (int k = 0; k < 4; ++k) {
    if (p[k] == 0.0) {
      if (q[k] < 0.0) return false;
      continue;
    }
    const double t = q[k] / p[k];
    if (p[k] < 0.0) {
      t0 = std::max(t0, t);
    } else {
      t1 = std::min(t1, t);
    }
    if (t0 > t1) return false;
  }
  return true;
}

std::vector<Line> cut_to_rect(const Line& line, const Bounds2& r) {
  std::vector<Line> pieces;
  Line current;
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    double t0, t1;
    if (!clip_segment(line[i], line[i + 1], r, t0, t1)) {
      if (current.size() >= 2) pieces.push_back(std::move(current));
      current.clear();
      continue;
    }
    const glm::dvec2 a = line[i] + (line[i + 1] - line[i]) * t0;
    const glm::dvec2 b = line[i] + (line[i + 1] - line[i]) * t1;
    if (current.empty() || !same_point(current.back(), a)) {
      if (current.size() >= 2) pieces.push_back(std::move(current));
      current = {a};
    }
    current.push_back(b);
    if (t1 < 1.0) {
      pieces.push_back(std::move(current));
      current.clear();
    }
  }
  if (current.size() >= 2) pieces.push_back(std::move(current));
  return pieces;
}

// Position along the rectangle's border, counter-clockwise from its south-west corner.
double border_param(const glm::dvec2& p, const Bounds2& r) {
  const double w = r.max.x - r.min.x;
  const double h = r.max.y - r.min.y;
  const double d[4] = {std::abs(p.y - r.min.y), std::abs(p.x - r.max.x), std::abs(p.y - r.max.y),
                       std::abs(p.x - r.min.x)};
  const int side = static_cast<int>(std::min_element(d, d + 4) - d);
  switch (side) {
    case 0:
      return std::clamp(p.x - r.min.x, 0.0, w);
    case 1:
      return w + std::clamp(p.y - r.min.y, 0.0, h);
    case 2:
      return w + h + std::clamp(r.max.x - p.x, 0.0, w);
    default:
      return 2 * w + h + std::clamp(r.max.y - p.y, 0.0, h);
  }
}

glm::dvec2 border_point(double t, const Bounds2& r) {
  const double w = r.max.x - r.min.x;
  const double h = r.max.y - r.min.y;
  if (t <= w) return {r.min.x + t, r.min.y};
  if (t <= w + h) return {r.max.x, r.min.y + (t - w)};
  if (t <= 2 * w + h) return {r.max.x - (t - w - h), r.max.y};
  return {r.min.x, r.max.y - (t - 2 * w - h)};
}

// Snaps a chain's end that stops inside the rectangle onto the nearest border point.
glm::dvec2 snap_to_border(const glm::dvec2& p, const Bounds2& r) {
  return border_point(border_param(p, r), r);
}

}  // namespace

std::vector<Polygon> sea_polygons(const std::vector<std::vector<glm::dvec2>>& coastlines,
                                  const Bounds2& extent, ImportReport& report) {
  if (coastlines.empty() || extent.empty()) return {};
  const double perimeter = 2.0 * ((extent.max.x - extent.min.x) + (extent.max.y - extent.min.y));
  std::vector<Line> pieces;
  std::vector<Ring> islands;
  for (Line& chain : join_chains(coastlines)) {
    if (same_point(chain.front(), chain.back())) {
      chain.pop_back();
      if (signed_area(chain) > 0.0) {
        islands.push_back(std::move(chain));  // land on the left of a ccw ring: an island
      } else {
        report.count("coastline:enclosed_water_ring");
      }
      continue;
    }
    for (Line& piece : cut_to_rect(chain, extent)) {
      piece.front() = snap_to_border(piece.front(), extent);
      piece.back() = snap_to_border(piece.back(), extent);
      pieces.push_back(std::move(piece));
    }
  }
  ClipperLib::Paths land;
  for (const Ring& island : islands) land.push_back(clip::to_path(island));
  // Close land polygons: exit of one piece -> border ccw -> entry of the next piece.
  std::vector<bool> used(pieces.size(), false);
  for (std::size_t first = 0; first < pieces.size(); ++first) {
    if (used[first]) continue;
    Ring ring;
    std::size_t current = first;
    for (std::size_t guard = 0; guard <= pieces.size(); ++guard) {
      used[current] = true;
      ring.insert(ring.end(), pieces[current].begin(), pieces[current].end());
      const double exit_t = border_param(pieces[current].back(), extent);
      std::size_t next = first;
      double best = perimeter + 1.0;
      for (std::size_t j = 0; j < pieces.size(); ++j) {
        if (used[j] && j != first) continue;
        double gap = border_param(pieces[j].front(), extent) - exit_t;
        if (gap < 0.0) gap += perimeter;
        if (gap < best) {
          best = gap;
          next = j;
        }
      }
      // Corners passed on the way, counter-clockwise.
      const double w = extent.max.x - extent.min.x;
      const double h = extent.max.y - extent.min.y;
      const double corners[4] = {w, w + h, 2 * w + h, perimeter};
      for (int lap = 0; lap < 2; ++lap) {
        for (double c : corners) {
          double gap = c + lap * perimeter - exit_t;
          if (gap > 0.0 && gap < best)
            ring.push_back(border_point(std::fmod(c, perimeter), extent));
        }
      }
      if (next == first) break;
      current = next;
    }
    if (ring.size() >= 3) land.push_back(clip::to_path(ring));
  }
  if (land.empty()) {
    report.count("coastline:outside_extent");
    return {};
  }
  Ring rect{extent.min, {extent.max.x, extent.min.y}, extent.max, {extent.min.x, extent.max.y}};
  ClipperLib::Clipper c;
  c.AddPath(clip::to_path(rect), ClipperLib::ptSubject, true);
  c.AddPaths(land, ClipperLib::ptClip, true);
  ClipperLib::PolyTree tree;
  c.Execute(ClipperLib::ctDifference, tree, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
  std::vector<Polygon> sea = clip::to_polygons(tree);
  report.count("sea_polygon", sea.size());
  return sea;
}

}  // namespace berann::bake
