#include <berann/view/tile_choice.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include <glm/geometric.hpp>

#include <berann/render/draw_list.hpp>

namespace berann {
namespace {

Aabb grown(const Aabb& box, double margin_m) {
  return {box.min - glm::dvec3(margin_m, margin_m, 0.0),
          box.max + glm::dvec3(margin_m, margin_m, 0.0)};
}

// Points every `step_m` along the look-ahead: the route from route_s_m on, else the heading.
void lookahead_points(const TileView& view, double length_m, double step_m,
                      std::vector<glm::dvec2>& out) {
  out.clear();
  const RoutePolyline* route = view.route;
  if (route != nullptr && route->pos_enu.size() >= 2 &&
      route->s_m.size() == route->pos_enu.size()) {
    const double s0 = std::clamp(view.route_s_m, 0.0, route->length_m());
    const double s1 = std::min(s0 + length_m, route->length_m());
    std::size_t seg = 0;
    for (double s = s0; s <= s1 + 1e-9; s += step_m) {
      while (seg + 2 < route->s_m.size() && route->s_m[seg + 1] < s) ++seg;
      const double len = route->s_m[seg + 1] - route->s_m[seg];
      const double f = len > 0.0 ? std::clamp((s - route->s_m[seg]) / len, 0.0, 1.0) : 0.0;
      out.push_back(glm::mix(route->pos_enu[seg], route->pos_enu[seg + 1], f));
    }
    return;
  }
  for (double d = 0.0; d <= length_m + 1e-9; d += step_m)
    out.push_back(view.target_enu + d * view.heading_enu);
}

}  // namespace

TileReach tile_reach(const Aabb& box, const TileView& view) {
  TileReach r;
  const glm::dvec2 cam(view.camera.position_enu);
  const glm::dvec2 f = view.camera.forward();
  r.ahead_min_m = 1e300;
  r.ahead_max_m = -1e300;
  for (int i = 0; i < 4; ++i) {
    const glm::dvec2 c((i & 1) ? box.max.x : box.min.x, (i & 2) ? box.max.y : box.min.y);
    const double d = glm::dot(c - cam, f);
    r.ahead_min_m = std::min(r.ahead_min_m, d);
    r.ahead_max_m = std::max(r.ahead_max_m, d);
  }
  r.distance_m = ground_distance_m(cam, box);
  if (view.deformation != nullptr && view.deformation->enabled()) {
    r.bend_start_m = view.deformation->start_m();
    r.bend_end_m = view.deformation->end_m();
  } else {
    r.bend_start_m = r.bend_end_m = view.camera.far_m;
  }
  return r;
}

bool far_ground_wanted(const TileReach& reach, bool near, double far_from_m) {
  return far_from_m > 0.0 && !near && reach.ahead_min_m >= far_from_m;
}

double ground_distance_m(const glm::dvec2& p, const Aabb& box) {
  const double dx = std::max({box.min.x - p.x, 0.0, p.x - box.max.x});
  const double dy = std::max({box.min.y - p.y, 0.0, p.y - box.max.y});
  return std::hypot(dx, dy);
}

LoaSet default_loa_choice(const TileReach& reach, std::size_t loa_count, std::size_t near_loa,
                          double coarse_from_m) {
  if (loa_count == 0) return 0;
  const double limit = coarse_from_m >= 0.0 ? coarse_from_m : reach.bend_start_m;
  const std::size_t loa =
      reach.ahead_min_m < limit ? std::min(near_loa, loa_count - 1) : loa_count - 1;
  return LoaSet{1} << loa;
}

TileCells::TileCells(const Scene& scene) {
  // One cell per tile origin (the bake's grid corner), in first-seen order.
  std::map<std::tuple<double, double, double>, std::size_t> by_origin;
  cell_of_.resize(scene.tiles.size());
  for (std::size_t i = 0; i < scene.tiles.size(); ++i) {
    const SceneTile& t = scene.tiles[i];
    const glm::dvec3& o = t.mesh.origin_enu;
    const auto [it, inserted] = by_origin.try_emplace({o.x, o.y, o.z}, cells_.size());
    if (inserted) {
      TileCell cell;
      cell.bounds_enu = {glm::dvec3(1e300), glm::dvec3(-1e300)};
      cell.loa_tiles.assign(scene.loas.size(), -1);
      cells_.push_back(std::move(cell));
    }
    TileCell& cell = cells_[it->second];
    cell_of_[i] = it->second;
    cell.tiles.push_back(i);
    if (!t.bounds_enu.empty()) {
      cell.bounds_enu.min = glm::min(cell.bounds_enu.min, t.bounds_enu.min);
      cell.bounds_enu.max = glm::max(cell.bounds_enu.max, t.bounds_enu.max);
    }
    if (t.layer == kBaseLayer) cell.base = int(i);
    if (t.layer == kFarBaseLayer) cell.far_base = int(i);
    for (std::size_t k = 0; k < scene.loas.size(); ++k)
      if (scene.loas[k].name == t.layer) cell.loa_tiles[k] = int(i);
  }
  // The spacing: the smallest step between the distinct origin coordinates of either axis.
  std::vector<double> xs, ys;
  for (const auto& [origin, cell] : by_origin) {
    xs.push_back(std::get<0>(origin));
    ys.push_back(std::get<1>(origin));
  }
  double step = 1e300;
  for (std::vector<double>* axis : {&xs, &ys}) {
    std::sort(axis->begin(), axis->end());
    for (std::size_t k = 1; k < axis->size(); ++k)
      if ((*axis)[k] - (*axis)[k - 1] > 1e-6) step = std::min(step, (*axis)[k] - (*axis)[k - 1]);
  }
  if (step < 1e300) cell_size_m_ = step;
  far_base_from_m_ = scene.far_base_from_m;
}

int TileCells::other_base(std::size_t tile) const {
  const TileCell& cell = cells_[cell_of_[tile]];
  if (int(tile) == cell.base) return cell.far_base;
  if (int(tile) == cell.far_base) return cell.base;
  return -1;
}

void choose_tiles(const TileCells& cells, const TileView& view, const TileChoiceOptions& options,
                  const LoaChoice& loa_choice, TileChoice& choice) {
  std::vector<TileWant>& out = choice.wants;
  std::vector<glm::dvec2>& ahead = choice.lookahead;
  out.clear();
  const double lookahead_m =
      std::max(options.min_lookahead_m, view.speed_mps * options.lookahead_s);
  lookahead_points(view, lookahead_m, std::max(options.margin_m, 10.0), ahead);
  const glm::dmat4 vp = view.camera.view_projection();
  const glm::dvec3 cam = view.camera.position_enu;
  const bool bend = view.deformation != nullptr && view.deformation->enabled();
  const double far_from = cells.far_base_from_m();
  for (const TileCell& cell : cells.cells()) {
    const Aabb& box = cell.bounds_enu;
    if (box.empty()) continue;
    const double target_distance = ground_distance_m(view.target_enu, box);
    const bool near = target_distance <= options.near_radius_m;
    bool wanted = near;
    for (std::size_t k = 0; k < ahead.size() && !wanted; ++k)
      wanted = ground_distance_m(ahead[k], box) <= options.margin_m;
    if (!wanted && ground_distance_m(glm::dvec2(cam), box) < view.camera.far_m) {
      const Aabb g = grown(box, options.margin_m);
      wanted = !outside_frustum(vp, cam, bend ? view.deformation->bent_bounds(g) : g);
    }
    if (!wanted) continue;
    const double priority = target_distance;
    TileReach reach = tile_reach(box, view);
    reach.cell = std::size_t(&cell - cells.cells().data());
    const std::size_t n = cell.loa_tiles.size();
    const LoaSet loas = loa_choice ? loa_choice(reach, n) : default_loa_choice(reach, n, 0, -1.0);
    const bool far =
        cell.far_base >= 0 && (cell.base < 0 || far_ground_wanted(reach, near, far_from));
    const int base = far ? cell.far_base : cell.base;
    if (base >= 0) out.push_back({std::size_t(base), priority, near});
    for (std::size_t k = 0; k < n; ++k)
      if ((loas >> k & 1u) != 0 && cell.loa_tiles[k] >= 0)
        out.push_back({std::size_t(cell.loa_tiles[k]), priority, near});
  }
  // std::sort with the tile as tie-break: the same order each time, and no temporary buffer
  // (stable_sort allocates one: a frame allocates nothing).
  std::sort(out.begin(), out.end(), [](const TileWant& a, const TileWant& b) {
    return a.priority_m != b.priority_m ? a.priority_m < b.priority_m : a.tile < b.tile;
  });
}

}  // namespace berann
