/// @file
/// RouteMatcher: snaps the displayed pose onto the route polyline when it is inside the
/// corridor and heading-consistent, with hysteresis (a wider corridor and heading tolerance to
/// stay matched than to become matched, and a search window around the last match) so it does
/// not flicker at junctions or jump to a parallel stretch of the same route, nor between the
/// two directions of a route that doubles back on itself (standing still, the direction of the
/// last match decides). Says whether the car is on or off the route: off after the pose has
/// disagreed with it (beyond the exit corridor or heading tolerance) for off_route_hold_s, back
/// on after it has agreed (inside the enter corridor and heading) for on_route_hold_s; while
/// off, nothing is snapped. Reports progress: distance travelled and remaining, the next turn
/// and its distance. along(s) places the car on the route at a distance (tunnel mode), and
/// turn_radius_m(s) says how sharply it turns there (tunnel mode's corner speed). It does not
/// filter.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include <glm/vec2.hpp>

#include <berann/geo/route_file.hpp>

namespace berann {

struct RouteMatcherConfig {
  double enter_m = 12.0;            ///< become matched within this lateral distance
  double exit_m = 25.0;             ///< stay matched within this
  double enter_heading_rad = 0.6;   ///< ~35 deg between vehicle and route direction
  double exit_heading_rad = 1.2;    ///< ~70 deg
  double search_back_m = 30.0;      ///< matched: search this far behind the last match
  double search_ahead_m = 120.0;    ///< ... and this far ahead (plus the distance driven)
  double turn_min_angle_rad = 0.5;  ///< ~30 deg over turn_window_m counts as a turn
  double turn_window_m = 15.0;
  double min_match_speed_mps = 1.0;  ///< below, the heading test is skipped (heading noisy)
  double tangent_half_m = 8.0;       ///< displayed heading: the route chord over +-this
  double off_route_hold_s = 3.0;     ///< disagreement held this long: off route
  double on_route_hold_s = 2.0;      ///< agreement held this long: back on route
};

enum class RouteState : std::uint8_t {
  unknown,    ///< not matched yet (or lost: reacquire)
  on_route,   ///< matched, or disagreeing for less than off_route_hold_s
  off_route,  ///< disagreed for off_route_hold_s; nothing is snapped until back on
};
const char* to_string(RouteState s);

struct RouteTurn {
  double s_m = 0.0;
  double angle_rad = 0.0;  ///< positive: left
  glm::dvec2 pos_enu{0.0};
};

struct RouteProgress {
  RouteState state = RouteState::unknown;
  bool matched = false;  ///< snapped this time (never while off route)
  double s_m = 0.0;      ///< along the route (last matched value when unmatched)
  double remaining_m = 0.0;
  double lateral_m = 0.0;    ///< signed distance to the route, positive left of it
  glm::dvec2 pos_enu{0.0};   ///< the snapped position (the input position when unmatched)
  double yaw_enu_rad = 0.0;  ///< route tangent there (the input heading when unmatched)
  bool has_next_turn = false;
  RouteTurn next_turn;
  double next_turn_m = 0.0;  ///< distance to the next turn
};

class RouteMatcher {
 public:
  explicit RouteMatcher(RoutePolyline route, const RouteMatcherConfig& config = {});

  /// The pose at t_s (seconds on any steady clock; it times the on/off-route hysteresis).
  RouteProgress update(double t_s, glm::dvec2 pos_enu, double yaw_enu_rad, double speed_mps);
  /// On the route at s_m (clamped), on route, snapped: where tunnel mode carries the car.
  RouteProgress along(double s_m);
  /// Forgets where on the route the car is (after tunnel mode): the next update searches the
  /// whole route near the pose, with the enter thresholds, and comes back on route at once.
  void reacquire();
  /// The route's turn radius at s_m: half the window over the direction change between the
  /// chords [s - window/2, s] and [s, s + window/2] (a sharp 90-degree vertex over a 20 m
  /// window: 6.4 m); infinity on a straight.
  double turn_radius_m(double s_m, double window_m) const;
  const std::vector<RouteTurn>& turns() const { return turns_; }
  const RoutePolyline& route() const { return route_; }
  RouteState state() const { return state_; }
  std::uint64_t switches() const { return switches_; }  // matched <-> unmatched changes
  std::uint64_t off_route_events() const { return off_route_events_; }
  /// Updates where a nearer stretch of the route running the other way was refused.
  std::uint64_t direction_holds() const { return direction_holds_; }
  /// Segments distance-tested so far: the matching cost (unmatched, only those in the grid
  /// cells near the position; matched, only those in the window around the last match).
  std::uint64_t segments_tested() const { return segments_tested_; }

 private:
  struct Candidate {
    bool found = false;
    std::size_t segment = 0;
    double t = 0.0;
    double dist_m = 0.0;
    double heading_diff = 0.0;
    bool refused_opposite = false;  ///< a nearer segment ran the other way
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
  Candidate best_near(const Query& q) const;  ///< through the grid
  void build_grid();
  static std::uint64_t cell_key(std::int64_t ix, std::int64_t iy);
  double direction(std::size_t segment) const;
  /// Fills the progress fields at s_m_ (remaining, next turn) and the state.
  void fill_progress(RouteProgress& p) const;
  /// Snaps p onto segment i at parameter t (s_m_, position, tangent, lateral offset of pos).
  void snap(RouteProgress& p, std::size_t i, double t, glm::dvec2 pos);
  /// Moves the on/off-route state on by one observation (agree: the pose fits the route).
  void judge(double t_s, bool agree);

  RoutePolyline route_;
  RouteMatcherConfig config_;
  std::vector<RouteTurn> turns_;
  bool matched_ = false;
  double s_m_ = 0.0;
  double last_dir_rad_ = 0.0;  ///< route direction at the last match
  RouteState state_ = RouteState::unknown;
  double since_t_s_ = -1.0;  ///< when the current disagreement (on) / agreement (off) began
  std::uint64_t switches_ = 0;
  std::uint64_t off_route_events_ = 0;
  std::uint64_t direction_holds_ = 0;
  mutable std::uint64_t segments_tested_ = 0;
  double cell_m_ = 10.0;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> grid_;  ///< (cell, segment), sorted
};

}  // namespace berann
