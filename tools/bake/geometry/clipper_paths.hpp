// Conversions between the bake model's rings/polygons (ENU metres, double) and Clipper's
// integer paths (millimetres), and buffering of polylines into polygons. Shared by corridor
// clipping and the LoA block cells. Clipper (libpolyclipping) does the polygon booleans.
#pragma once

#include <vector>

#include <clipper.hpp>

#include "bake/model.hpp"

namespace berann::bake::clip {

inline constexpr double kScale = 1000.0;  // Clipper units per metre

ClipperLib::Path to_path(const Ring& ring);
Ring to_ring(const ClipperLib::Path& path);
ClipperLib::Paths to_paths(const Polygon& polygon);
// Outer rings with their holes from a PolyTree (nested islands become separate polygons).
std::vector<Polygon> to_polygons(const ClipperLib::PolyTree& tree);
// Union of each polyline buffered by its half width (round joins and butt ends).
ClipperLib::Paths buffer_lines(const std::vector<std::vector<glm::dvec2>>& lines,
                               const std::vector<double>& half_widths_m);

}  // namespace berann::bake::clip
