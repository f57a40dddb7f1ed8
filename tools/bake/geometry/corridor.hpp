// The route corridor: the route polyline buffered by corridor_m (Clipper). Only what lies in
// it is baked: areas are cut to it, streets and waterways cut into the pieces inside,
// buildings and landmarks kept when their centroid is inside (a building is never cut).
// Without a route the bake keeps the extent it was given instead (clip_model_to_extent).
#pragma once

#include <functional>
#include <vector>

#include <glm/vec2.hpp>

#include "bake/geometry/polygon_math.hpp"
#include "bake/import_report.hpp"
#include "bake/model.hpp"

namespace berann::bake {

class Corridor {
 public:
  // Route in ENU metres; half_width_m = --corridor-m.
  Corridor(const std::vector<glm::dvec2>& route_enu, double half_width_m);
  // An axis-aligned rectangle (the extent without a route).
  explicit Corridor(const Bounds2& extent);

  bool contains(const glm::dvec2& p) const;
  std::vector<Polygon> clip(const Polygon& polygon) const;
  std::vector<std::vector<glm::dvec2>> clip_line(const std::vector<glm::dvec2>& line) const;
  const Bounds2& bounds() const { return bounds_; }
  double area_m2() const;
  // Rectangles covering the corridor grown by margin_m: each route segment's, or the extent;
  // indexed for the import's test of every object (a long route's thousands of segments).
  Region reach(double margin_m) const;

 private:
  std::vector<Polygon> polygons_;
  Bounds2 bounds_;
  std::vector<glm::dvec2> route_;  // empty: the extent rectangle
  double half_width_m_ = 0.0;
};

// `polygon` cut into the cells of a grid: cell (i, j) spans [xs[i], xs[i + 1]] x [ys[j],
// ys[j + 1]]. The cell range is halved again and again and the pieces clipped to each half,
// so a vertex is clipped about log2(cells) times, not once per cell (a coastline over a
// country's cells); `wanted(i, j)` (null: every cell) prunes the halves with none wanted.
struct CellPiece {
  int i = 0, j = 0;
  Polygon polygon;
};
std::vector<CellPiece> cut_to_cells(const Polygon& polygon, const std::vector<double>& xs,
                                    const std::vector<double>& ys,
                                    const std::function<bool(int i, int j)>& wanted = nullptr);

// Drops or cuts everything outside; counts "corridor:dropped:<kind>" in the report.
void clip_model(CityModel& model, const Corridor& corridor, ImportReport& report);

}  // namespace berann::bake
