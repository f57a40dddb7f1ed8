#include "bake/geometry/corridor.hpp"

#include <algorithm>
#include <cmath>

#include <clipper.hpp>
#include <glm/common.hpp>

#include "bake/geometry/clipper_paths.hpp"

namespace berann::bake {

namespace {
Bounds2 bounds_of(const std::vector<Polygon>& polygons) {
  Bounds2 b;
  for (const Polygon& p : polygons) {
    for (const auto& q : p.outer) b.add(q);
  }
  return b;
}
}  // namespace

Corridor::Corridor(const std::vector<glm::dvec2>& route_enu, double half_width_m)
    : route_(route_enu), half_width_m_(half_width_m) {
  ClipperLib::ClipperOffset offset(2.0, 0.25 * clip::kScale);
  offset.AddPath(clip::to_path(route_enu), ClipperLib::jtRound, ClipperLib::etOpenRound);
  ClipperLib::PolyTree tree;
  offset.Execute(tree, half_width_m * clip::kScale);
  polygons_ = clip::to_polygons(tree);
  bounds_ = bounds_of(polygons_);
}

Corridor::Corridor(const Bounds2& extent) {
  Polygon rect;
  rect.outer = {extent.min, {extent.max.x, extent.min.y}, extent.max, {extent.min.x, extent.max.y}};
  polygons_.push_back(rect);
  bounds_ = extent;
}

bool Corridor::contains(const glm::dvec2& p) const {
  if (p.x < bounds_.min.x || p.x > bounds_.max.x || p.y < bounds_.min.y || p.y > bounds_.max.y) {
    return false;
  }
  for (const Polygon& poly : polygons_) {
    if (point_in_polygon(poly, p)) return true;
  }
  return false;
}

Region Corridor::reach(double margin_m) const {
  Region region;
  const glm::dvec2 grow(half_width_m_ + margin_m);
  if (route_.empty()) {
    region.parts.push_back(
        Bounds2{bounds_.min - glm::dvec2(margin_m), bounds_.max + glm::dvec2(margin_m)});
  } else if (route_.size() == 1) {
    region.parts.push_back(Bounds2{route_[0] - grow, route_[0] + grow});
  } else {
    // A long diagonal segment in pieces no longer than the growth, so its rectangles hug it.
    for (std::size_t i = 0; i + 1 < route_.size(); ++i) {
      const glm::dvec2 a = route_[i], d = route_[i + 1] - route_[i];
      const double pieces = std::clamp(std::ceil(std::hypot(d.x, d.y) / grow.x), 1.0, 1e4);
      for (double k = 0.0; k < pieces; k += 1.0) {
        const glm::dvec2 p = a + d * (k / pieces);
        const glm::dvec2 q = a + d * ((k + 1.0) / pieces);
        region.parts.push_back(Bounds2{glm::min(p, q) - grow, glm::max(p, q) + grow});
      }
    }
  }
  region.index(std::max(2.0 * grow.x, 100.0));
  return region;
}

double Corridor::area_m2() const {
  double area = 0.0;
  for (const Polygon& p : polygons_) area += polygon_area(p);
  return area;
}

namespace {

// The pieces in cells [i0, i1] x [j0, j1] (inclusive) into `out`.
void cut_range(std::vector<Polygon> pieces, const std::vector<double>& xs,
               const std::vector<double>& ys, int i0, int i1, int j0, int j1,
               const std::function<bool(int, int)>& wanted, std::vector<CellPiece>& out) {
  if (pieces.empty()) return;
  if (wanted) {
    bool any = false;
    for (int j = j0; j <= j1 && !any; ++j)
      for (int i = i0; i <= i1 && !any; ++i) any = wanted(i, j);
    if (!any) return;
  }
  if (i0 == i1 && j0 == j1) {
    for (Polygon& p : pieces) out.push_back({i0, j0, std::move(p)});
    return;
  }
  // Halve the longer side of the range (in cells), at a cell border.
  const bool along_x = i1 - i0 >= j1 - j0;
  const int mid = along_x ? (i0 + i1) / 2 : (j0 + j1) / 2;
  const int ranges[2][4] = {{i0, along_x ? mid : i1, j0, along_x ? j1 : mid},
                            {along_x ? mid + 1 : i0, i1, along_x ? j0 : mid + 1, j1}};
  for (const auto& r : ranges) {
    const Bounds2 half{{xs[r[0]], ys[r[2]]}, {xs[r[1] + 1], ys[r[3] + 1]}};
    const Corridor square(half);
    std::vector<Polygon> inside;
    for (const Polygon& p : pieces) {
      const Bounds2 b = ring_bounds(p.outer);
      if (b.min.x >= half.min.x && b.max.x <= half.max.x && b.min.y >= half.min.y &&
          b.max.y <= half.max.y) {
        inside.push_back(p);  // whole in this half: nothing to cut
      } else {
        for (Polygon& q : square.clip(p)) inside.push_back(std::move(q));
      }
    }
    cut_range(std::move(inside), xs, ys, r[0], r[1], r[2], r[3], wanted, out);
  }
}

}  // namespace

std::vector<CellPiece> cut_to_cells(const Polygon& polygon, const std::vector<double>& xs,
                                    const std::vector<double>& ys,
                                    const std::function<bool(int, int)>& wanted) {
  std::vector<CellPiece> out;
  if (xs.size() < 2 || ys.size() < 2) return out;
  cut_range({polygon}, xs, ys, 0, int(xs.size()) - 2, 0, int(ys.size()) - 2, wanted, out);
  return out;
}

std::vector<Polygon> Corridor::clip(const Polygon& polygon) const {
  if (!ring_bounds(polygon.outer).overlaps(bounds_)) return {};
  ClipperLib::Clipper c;
  c.AddPaths(clip::to_paths(polygon), ClipperLib::ptSubject, true);
  for (const Polygon& p : polygons_) c.AddPaths(clip::to_paths(p), ClipperLib::ptClip, true);
  ClipperLib::PolyTree tree;
  c.Execute(ClipperLib::ctIntersection, tree, ClipperLib::pftEvenOdd, ClipperLib::pftNonZero);
  return clip::to_polygons(tree);
}

std::vector<std::vector<glm::dvec2>> Corridor::clip_line(
    const std::vector<glm::dvec2>& line) const {
  std::vector<std::vector<glm::dvec2>> out;
  if (!ring_bounds(line).overlaps(bounds_)) return out;
  ClipperLib::Clipper c;
  c.AddPath(clip::to_path(line), ClipperLib::ptSubject, false);
  for (const Polygon& p : polygons_) c.AddPaths(clip::to_paths(p), ClipperLib::ptClip, true);
  ClipperLib::PolyTree tree;
  c.Execute(ClipperLib::ctIntersection, tree, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
  ClipperLib::Paths open;
  ClipperLib::OpenPathsFromPolyTree(tree, open);
  for (const auto& path : open) {
    if (path.size() >= 2) out.push_back(clip::to_ring(path));
  }
  return out;
}

namespace {
template <typename T, typename Keep>
void filter(std::vector<T>& items, Keep keep, ImportReport& report, const std::string& kind) {
  std::vector<T> kept;
  kept.reserve(items.size());
  for (T& item : items) {
    if (keep(item)) {
      kept.push_back(std::move(item));
    } else {
      report.count("corridor:dropped:" + kind);
    }
  }
  items = std::move(kept);
}

template <typename T>
void clip_lines(std::vector<T>& items, const Corridor& corridor, ImportReport& report,
                const std::string& kind) {
  std::vector<T> out;
  for (T& item : items) {
    auto pieces = corridor.clip_line(item.centerline);
    if (pieces.empty()) report.count("corridor:dropped:" + kind);
    for (std::size_t k = 0; k < pieces.size(); ++k) {
      T copy = item;
      copy.centerline = std::move(pieces[k]);
      copy.ordinal.piece = static_cast<std::uint32_t>(k);
      out.push_back(std::move(copy));
    }
  }
  items = std::move(out);
}
}  // namespace

void clip_model(CityModel& model, const Corridor& corridor, ImportReport& report) {
  filter(
      model.buildings,
      [&](const Building& b) {
        return !b.parts.empty() && corridor.contains(polygon_centroid(b.parts.front().footprint));
      },
      report, "building");
  filter(
      model.landmarks, [&](const Landmark& l) { return corridor.contains(l.position); }, report,
      "landmark");
  clip_lines(model.streets, corridor, report, "street");
  clip_lines(model.waterways, corridor, report, "waterway");
  std::vector<Area> areas;
  for (Area& a : model.areas) {
    auto pieces = corridor.clip(a.polygon);
    if (pieces.empty()) report.count("corridor:dropped:area");
    for (std::size_t k = 0; k < pieces.size(); ++k) {
      Area copy = a;
      copy.polygon = std::move(pieces[k]);
      copy.ordinal.piece = static_cast<std::uint32_t>(k);
      areas.push_back(std::move(copy));
    }
  }
  model.areas = std::move(areas);
}

}  // namespace berann::bake
