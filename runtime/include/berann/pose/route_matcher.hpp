// RouteMatcher: snaps the displayed pose onto the route polyline when it is inside the
// corridor and heading-consistent, with hysteresis (a wider corridor and heading tolerance to
// stay matched than to become matched, and a search window around the last match) so it does
// not flicker at junctions or jump to a parallel stretch of the same route. Reports progress:
// distance travelled and remaining, the next turn and its distance. It does not filter.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include <glm/vec2.hpp>

#include <berann/geo/route_file.hpp>

namespace berann {

struct RouteMatcherConfig {
  double enter_m = 12.0;            // become matched within this lateral distance
  double exit_m = 25.0;             // stay matched within this
  double enter_heading_rad = 0.6;   // ~35 deg between vehicle and route direction
  double exit_heading_rad = 1.2;    // ~70 deg
  double search_back_m = 30.0;      // matched: search this far behind the last match
  double search_ahead_m = 120.0;    // ... and this far ahead (plus the distance driven)
  double turn_min_angle_rad = 0.5;  // ~30 deg over turn_window_m counts as a turn
  double turn_window_m = 15.0;
  double min_match_speed_mps = 1.0;  // below, the heading test is skipped (heading noisy)
  double tangent_half_m = 8.0;       // displayed heading: the route chord over +-this
};

struct RouteTurn {
  double s_m = 0.0;
  double angle_rad = 0.0;  // positive: left
  glm::dvec2 pos_enu{0.0};
};

struct RouteProgress {
  bool matched = false;
  double s_m = 0.0;  // along the route (last matched value when unmatched)
  double remaining_m = 0.0;
  double lateral_m = 0.0;    // signed distance to the route, positive left of it
  glm::dvec2 pos_enu{0.0};   // the snapped position (the input position when unmatched)
  double yaw_enu_rad = 0.0;  // route tangent there (the input heading when unmatched)
  bool has_next_turn = false;
  RouteTurn next_turn;
  double next_turn_m = 0.0;  // distance to the next turn
};

class RouteMatcher {
 public:
  explicit RouteMatcher(RoutePolyline route, const RouteMatcherConfig& config = {});

  RouteProgress update(glm::dvec2 pos_enu, double yaw_enu_rad, double speed_mps);
  const std::vector<RouteTurn>& turns() const { return turns_; }
  const RoutePolyline& route() const { return route_; }
  std::uint64_t switches() const { return switches_; }  // matched <-> unmatched changes
  // Segments distance-tested so far: the matching cost (unmatched, only those in the grid
  // cells near the position; matched, only those in the window around the last match).
  std::uint64_t segments_tested() const { return segments_tested_; }

 private:
  struct Candidate {
    bool found = false;
    std::size_t segment = 0;
    double t = 0.0;
    double dist_m = 0.0;
    double heading_diff = 0.0;
  };
  struct Query {
    glm::dvec2 pos;
    double heading;
    bool use_heading;
    double max_dist;
    double max_heading;
  };
  void consider(Candidate& c, std::size_t segment, const Query& q) const;
  Candidate best(const Query& q, std::size_t first, std::size_t last) const;
  Candidate best_near(const Query& q) const;  // through the grid
  void build_grid();
  static std::uint64_t cell_key(std::int64_t ix, std::int64_t iy);
  double direction(std::size_t segment) const;

  RoutePolyline route_;
  RouteMatcherConfig config_;
  std::vector<RouteTurn> turns_;
  bool matched_ = false;
  double s_m_ = 0.0;
  std::uint64_t switches_ = 0;
  mutable std::uint64_t segments_tested_ = 0;
  double cell_m_ = 10.0;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> grid_;  // (cell, segment), sorted
};

}  // namespace berann
