// The sea where coastlines cross the extract. OSM coastline ways have the land on their left.
// Chains are joined end to end, cut to the extent rectangle, and closed into land polygons
// by walking the rectangle's border counter-clockwise from each chain's exit to the next
// chain's entry; closed counter-clockwise chains are islands. Sea = extent - land (Clipper).
// Chains that end inside the extent (a cut extract) are extended to the nearest border.
// Not a full coastline processor (osmcoastline): no repair of crossing or broken chains.
#pragma once

#include <vector>

#include "bake/geometry/polygon_math.hpp"
#include "bake/import_report.hpp"
#include "bake/model.hpp"

namespace berann::bake {

// Sea polygons within `extent`; empty when no coastline touches it.
std::vector<Polygon> sea_polygons(const std::vector<std::vector<glm::dvec2>>& coastlines,
                                  const Bounds2& extent, ImportReport& report);

}  // namespace berann::bake
