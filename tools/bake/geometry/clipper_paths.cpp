#include "bake/geometry/clipper_paths.hpp"

#include <cmath>

#include "bake/geometry/polygon_math.hpp"

namespace berann::bake::clip {

ClipperLib::Path to_path(const Ring& ring) {
  ClipperLib::Path path;
  path.reserve(ring.size());
  for (const auto& p : ring) {
    path.emplace_back(static_cast<ClipperLib::cInt>(std::llround(p.x * kScale)),
                      static_cast<ClipperLib::cInt>(std::llround(p.y * kScale)));
  }
  return path;
}

Ring to_ring(const ClipperLib::Path& path) {
  Ring ring;
  ring.reserve(path.size());
  for (const auto& p : path) {
    ring.emplace_back(static_cast<double>(p.X) / kScale, static_cast<double>(p.Y) / kScale);
  }
  return ring;
}

ClipperLib::Paths to_paths(const Polygon& polygon) {
  ClipperLib::Paths paths;
  paths.push_back(to_path(polygon.outer));
  for (const Ring& hole : polygon.holes) paths.push_back(to_path(hole));
  return paths;
}

namespace {
void collect(const ClipperLib::PolyNode& node, std::vector<Polygon>& out) {
  for (const ClipperLib::PolyNode* child : node.Childs) {
    // child is an outer ring; its children are holes; their children outer rings again.
    Polygon p;
    p.outer = to_ring(child->Contour);
    for (const ClipperLib::PolyNode* hole : child->Childs) {
      p.holes.push_back(to_ring(hole->Contour));
      collect(*hole, out);
    }
    if (normalize_polygon(p)) out.push_back(std::move(p));
  }
}
}  // namespace

std::vector<Polygon> to_polygons(const ClipperLib::PolyTree& tree) {
  std::vector<Polygon> out;
  collect(tree, out);
  return out;
}

ClipperLib::Paths buffer_lines(const std::vector<std::vector<glm::dvec2>>& lines,
                               const std::vector<double>& half_widths_m) {
  ClipperLib::Clipper union_all;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].size() < 2) continue;
    ClipperLib::ClipperOffset offset(2.0, 0.25 * kScale);
    offset.AddPath(to_path(lines[i]), ClipperLib::jtRound, ClipperLib::etOpenButt);
    ClipperLib::Paths buffered;
    offset.Execute(buffered, half_widths_m[i] * kScale);
    union_all.AddPaths(buffered, ClipperLib::ptSubject, true);
  }
  ClipperLib::Paths out;
  union_all.Execute(ClipperLib::ctUnion, out, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
  return out;
}

}  // namespace berann::bake::clip
