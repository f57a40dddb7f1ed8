#include "bake/geometry/corridor.hpp"

#include <clipper.hpp>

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

Corridor::Corridor(const std::vector<glm::dvec2>& route_enu, double half_width_m) {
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

double Corridor::area_m2() const {
  double area = 0.0;
  for (const Polygon& p : polygons_) area += polygon_area(p);
  return area;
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
    for (auto& piece : pieces) {
      T copy = item;
      copy.centerline = std::move(piece);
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
    for (auto& piece : pieces) {
      Area copy = a;
      copy.polygon = std::move(piece);
      areas.push_back(std::move(copy));
    }
  }
  model.areas = std::move(areas);
}

}  // namespace berann::bake
