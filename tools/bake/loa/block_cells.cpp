#include "bake/loa/block_cells.hpp"

#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include <clipper.hpp>

#include "bake/geometry/clipper_paths.hpp"
#include "bake/geometry/polygon_math.hpp"
#include "bake/osm/osm_tags.hpp"

namespace berann::bake {

std::vector<BlockCell> build_block_cells(const std::vector<Street>& streets,
                                         const std::vector<Building>& buildings,
                                         const std::vector<Area>& areas, bool major_only) {
  Bounds2 extent;
  for (const Building& b : buildings) {
    if (b.landmark) continue;
    for (const auto& part : b.parts) {
      for (const auto& p : part.footprint.outer) extent.add(p);
    }
  }
  if (extent.empty()) return {};
  extent.min -= glm::dvec2(5.0);
  extent.max += glm::dvec2(5.0);

  std::vector<std::vector<glm::dvec2>> lines;
  std::vector<double> half_widths;
  for (const Street& s : streets) {
    if (s.tunnel || s.street_class == StreetClass::rail || s.street_class == StreetClass::path) {
      continue;
    }
    if (major_only && !osm::is_major_street(s.street_class)) continue;
    lines.push_back(s.centerline);
    half_widths.push_back(0.5 * s.width_m + 1.5);  // a pavement's width on each side
  }
  const ClipperLib::Paths network = clip::buffer_lines(lines, half_widths);

  Ring rect{extent.min, {extent.max.x, extent.min.y}, extent.max, {extent.min.x, extent.max.y}};
  ClipperLib::Clipper c;
  c.AddPath(clip::to_path(rect), ClipperLib::ptSubject, true);
  c.AddPaths(network, ClipperLib::ptClip, true);
  for (const Area& a : areas) {
    if (a.feature_class == FeatureClass::water)
      c.AddPaths(clip::to_paths(a.polygon), ClipperLib::ptClip, true);
  }
  ClipperLib::PolyTree tree;
  c.Execute(ClipperLib::ctDifference, tree, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
  std::vector<Polygon> blocks = clip::to_polygons(tree);

  std::vector<Bounds2> block_bounds;
  block_bounds.reserve(blocks.size());
  for (const Polygon& b : blocks) block_bounds.push_back(ring_bounds(b.outer));
  // The blocks by the grid squares their bounds touch, in block order, so that a building
  // tries only the blocks around its centroid (the first that holds it, as over all of them).
  constexpr double kBucketM = 200.0;
  const auto bucket_of = [&extent](glm::dvec2 p) {
    return std::pair<long, long>{static_cast<long>(std::floor((p.x - extent.min.x) / kBucketM)),
                                 static_cast<long>(std::floor((p.y - extent.min.y) / kBucketM))};
  };
  std::map<std::pair<long, long>, std::vector<std::size_t>> buckets;
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    const auto lo = bucket_of(block_bounds[i].min), hi = bucket_of(block_bounds[i].max);
    for (long y = lo.second; y <= hi.second; ++y)
      for (long x = lo.first; x <= hi.first; ++x) buckets[{x, y}].push_back(i);
  }
  static const std::vector<std::size_t> kNone;
  std::vector<double> weighted_height(blocks.size(), 0.0);
  std::vector<double> weight(blocks.size(), 0.0);
  std::vector<std::size_t> count(blocks.size(), 0);
  std::vector<ClipperLib::Paths> reach(blocks.size());  // grown footprints per block
  for (const Building& b : buildings) {
    if (b.landmark || b.parts.empty()) continue;
    const glm::dvec2 c2 = polygon_centroid(b.parts.front().footprint);
    double area = 0.0;
    double height = 0.0;
    for (const auto& part : b.parts) {
      const double a = polygon_area(part.footprint);
      area += a;
      height += a * part.height_m;
    }
    const auto found = buckets.find(bucket_of(c2));
    for (const std::size_t i : found == buckets.end() ? kNone : found->second) {
      const Bounds2& bb = block_bounds[i];
      if (c2.x < bb.min.x || c2.x > bb.max.x || c2.y < bb.min.y || c2.y > bb.max.y) continue;
      if (!point_in_polygon(blocks[i], c2)) continue;
      weighted_height[i] += height;
      weight[i] += area;
      ++count[i];
      // Mitred, not rounded: a cell is a symbol of its block, and round corners cost it
      // more vertices than the buildings it stands for.
      ClipperLib::ClipperOffset grow(2.0);
      for (const auto& part : b.parts) {
        grow.AddPath(clip::to_path(part.footprint.outer), ClipperLib::jtMiter,
                     ClipperLib::etClosedPolygon);
      }
      ClipperLib::Paths grown;
      grow.Execute(grown, kCellReachM * clip::kScale);
      reach[i].insert(reach[i].end(), grown.begin(), grown.end());
      break;
    }
  }
  std::vector<BlockCell> cells;
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    if (count[i] == 0 || weight[i] <= 0.0) continue;
    ClipperLib::Clipper limit;
    limit.AddPaths(clip::to_paths(blocks[i]), ClipperLib::ptSubject, true);
    limit.AddPaths(reach[i], ClipperLib::ptClip, true);
    ClipperLib::Paths limited;
    limit.Execute(ClipperLib::ctIntersection, limited, ClipperLib::pftNonZero,
                  ClipperLib::pftNonZero);
    ClipperLib::CleanPolygons(limited, kCellCleanM * clip::kScale);  // near-collinear points
    ClipperLib::Clipper tidy;
    tidy.AddPaths(limited, ClipperLib::ptSubject, true);
    ClipperLib::PolyTree tree_limited;
    tidy.Execute(ClipperLib::ctUnion, tree_limited, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
    for (Polygon& p : clip::to_polygons(tree_limited)) {
      cells.push_back({std::move(p), weighted_height[i] / weight[i], count[i]});
    }
  }
  return cells;
}

}  // namespace berann::bake
