#include <berann/pose/route_matcher.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <glm/geometric.hpp>

#include <berann/core/angle.hpp>

namespace berann {

namespace {

// The polyline position at distance s (clamped).
glm::dvec2 point_at(const RoutePolyline& r, double s) {
  if (r.pos_enu.empty()) return glm::dvec2(0.0);
  if (s <= 0.0) return r.pos_enu.front();
  if (s >= r.length_m()) return r.pos_enu.back();
  const auto it = std::upper_bound(r.s_m.begin(), r.s_m.end(), s);
  const std::size_t i = static_cast<std::size_t>(it - r.s_m.begin()) - 1;
  const double len = r.s_m[i + 1] - r.s_m[i];
  const double t = len > 0.0 ? (s - r.s_m[i]) / len : 0.0;
  return r.pos_enu[i] + t * (r.pos_enu[i + 1] - r.pos_enu[i]);
}

}  // namespace

const char* to_string(RouteState s) {
  switch (s) {
    case RouteState::unknown:
      return "unknown";
    case RouteState::on_route:
      return "on_route";
    case RouteState::off_route:
      return "off_route";
  }
  return "?";
}

RouteMatcher::RouteMatcher(RoutePolyline route, const RouteMatcherConfig& config)
    : route_(std::move(route)), config_(config) {
  build_grid();
  // Turns: the direction change between the stretch before and after each vertex, over
  // turn_window_m each way; keep the strongest vertex of each run above the threshold.
  const double w = config_.turn_window_m;
  const std::size_t n = route_.pos_enu.size();
  RouteTurn run;
  bool in_run = false;
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const double s = route_.s_m[i];
    const glm::dvec2 before = route_.pos_enu[i] - point_at(route_, s - w);
    const glm::dvec2 after = point_at(route_, s + w) - route_.pos_enu[i];
    if (glm::length(before) < 1e-3 || glm::length(after) < 1e-3) continue;
    const double a = wrap_pi(std::atan2(after.y, after.x) - std::atan2(before.y, before.x));
    if (std::fabs(a) >= config_.turn_min_angle_rad) {
      if (!in_run || std::fabs(a) > std::fabs(run.angle_rad)) run = {s, a, route_.pos_enu[i]};
      in_run = true;
    } else if (in_run && s - run.s_m > w) {
      turns_.push_back(run);
      in_run = false;
    }
  }
  if (in_run) turns_.push_back(run);
}

double RouteMatcher::direction(std::size_t i) const {
  const glm::dvec2 d = route_.pos_enu[i + 1] - route_.pos_enu[i];
  return std::atan2(d.y, d.x);
}

void RouteMatcher::consider(Candidate& c, std::size_t i, const Query& q) const {
  ++segments_tested_;
  const glm::dvec2 a = route_.pos_enu[i];
  const glm::dvec2 ab = route_.pos_enu[i + 1] - a;
  const double len2 = glm::dot(ab, ab);
  const double t = len2 > 0.0 ? std::clamp(glm::dot(q.pos - a, ab) / len2, 0.0, 1.0) : 0.0;
  const double d = glm::distance(q.pos, a + t * ab);
  if (!(d <= q.max_dist)) return;
  // The nearest wins; on a tie the earlier segment, whatever order they are tested in.
  if (c.found && (d > c.dist_m || (d == c.dist_m && i >= c.segment))) return;
  const double hd = std::fabs(wrap_pi(q.heading - direction(i)));
  if (q.use_heading && hd > q.max_heading) {
    c.refused_opposite = c.refused_opposite || hd > 0.5 * std::numbers::pi;
    return;
  }
  c = {true, i, t, d, hd, c.refused_opposite};
}

RouteMatcher::Candidate RouteMatcher::best(const Query& q, std::size_t first,
                                           std::size_t last) const {
  Candidate c;
  for (std::size_t i = first; i < last; ++i) consider(c, i, q);
  return c;
}

std::uint64_t RouteMatcher::cell_key(std::int64_t ix, std::int64_t iy) {
  return (static_cast<std::uint64_t>(ix) << 32) ^ static_cast<std::uint32_t>(iy);
}

void RouteMatcher::build_grid() {
  cell_m_ = std::max(2.0 * config_.enter_m, 10.0);
  for (std::size_t i = 0; i + 1 < route_.pos_enu.size(); ++i) {
    const glm::dvec2 a = route_.pos_enu[i];
    const glm::dvec2 b = route_.pos_enu[i + 1];
    const auto x0 = static_cast<std::int64_t>(std::floor(std::min(a.x, b.x) / cell_m_));
    const auto x1 = static_cast<std::int64_t>(std::floor(std::max(a.x, b.x) / cell_m_));
    const auto y0 = static_cast<std::int64_t>(std::floor(std::min(a.y, b.y) / cell_m_));
    const auto y1 = static_cast<std::int64_t>(std::floor(std::max(a.y, b.y) / cell_m_));
    for (std::int64_t ix = x0; ix <= x1; ++ix)
      for (std::int64_t iy = y0; iy <= y1; ++iy)
        grid_.emplace_back(cell_key(ix, iy), static_cast<std::uint32_t>(i));
  }
  std::sort(grid_.begin(), grid_.end());
}

RouteMatcher::Candidate RouteMatcher::best_near(const Query& q) const {
  // Every segment within max_dist of pos has a point in a cell overlapping the query box.
  Candidate c;
  const double r = q.max_dist;
  const auto x0 = static_cast<std::int64_t>(std::floor((q.pos.x - r) / cell_m_));
  const auto x1 = static_cast<std::int64_t>(std::floor((q.pos.x + r) / cell_m_));
  const auto y0 = static_cast<std::int64_t>(std::floor((q.pos.y - r) / cell_m_));
  const auto y1 = static_cast<std::int64_t>(std::floor((q.pos.y + r) / cell_m_));
  for (std::int64_t ix = x0; ix <= x1; ++ix)
    for (std::int64_t iy = y0; iy <= y1; ++iy) {
      const std::uint64_t key = cell_key(ix, iy);
      auto it = std::lower_bound(grid_.begin(), grid_.end(), std::make_pair(key, std::uint32_t{0}));
      for (; it != grid_.end() && it->first == key; ++it) consider(c, it->second, q);
    }
  return c;
}

void RouteMatcher::snap(RouteProgress& p, std::size_t i, double t, glm::dvec2 pos) {
  s_m_ = route_.s_m[i] + t * (route_.s_m[i + 1] - route_.s_m[i]);
  last_dir_rad_ = direction(i);
  const glm::dvec2 a = route_.pos_enu[i];
  const glm::dvec2 ab = route_.pos_enu[i + 1] - a;
  p.pos_enu = a + t * ab;
  // The tangent over a chord of +-tangent_half_m: smooth through vertices, as a car turns.
  const glm::dvec2 chord = point_at(route_, s_m_ + config_.tangent_half_m) -
                           point_at(route_, s_m_ - config_.tangent_half_m);
  p.yaw_enu_rad = glm::length(chord) > 1e-6 ? std::atan2(chord.y, chord.x) : last_dir_rad_;
  const glm::dvec2 rel = pos - p.pos_enu;
  p.lateral_m = (ab.x * rel.y - ab.y * rel.x) / std::max(glm::length(ab), 1e-9);
}

void RouteMatcher::fill_progress(RouteProgress& p) const {
  p.state = state_;
  p.matched = matched_;
  p.s_m = s_m_;
  p.remaining_m = std::max(0.0, route_.length_m() - s_m_);
  const auto next = std::upper_bound(turns_.begin(), turns_.end(), s_m_,
                                     [](double s, const RouteTurn& t) { return s < t.s_m; });
  if (next != turns_.end()) {
    p.has_next_turn = true;
    p.next_turn = *next;
    p.next_turn_m = next->s_m - s_m_;
  }
}

void RouteMatcher::judge(double t_s, bool agree) {
  // on_route: since_t_s_ is when the pose began to disagree; off_route: when it began to agree.
  // A clock that steps back restarts the wait.
  const bool waiting = state_ == RouteState::on_route ? !agree : agree;
  if (state_ == RouteState::unknown) {
    if (agree) state_ = RouteState::on_route;
    since_t_s_ = -1.0;
    return;
  }
  if (!waiting || !std::isfinite(t_s)) {
    since_t_s_ = -1.0;
    return;
  }
  if (since_t_s_ < 0.0 || t_s < since_t_s_) since_t_s_ = t_s;
  const double hold =
      state_ == RouteState::on_route ? config_.off_route_hold_s : config_.on_route_hold_s;
  if (t_s - since_t_s_ < hold) return;
  if (state_ == RouteState::on_route) ++off_route_events_;
  state_ = state_ == RouteState::on_route ? RouteState::off_route : RouteState::on_route;
  since_t_s_ = -1.0;
}

RouteProgress RouteMatcher::update(double t_s, glm::dvec2 pos, double heading, double speed_mps) {
  RouteProgress p;
  p.pos_enu = pos;
  p.yaw_enu_rad = heading;
  p.state = state_;
  const std::size_t n = route_.pos_enu.size();
  if (n < 2) return p;
  if (!std::isfinite(pos.x) || !std::isfinite(pos.y) || !std::isfinite(heading)) {
    // Nothing to match: report the last progress, unmatched, and keep the state.
    p.s_m = s_m_;
    p.remaining_m = std::max(0.0, route_.length_m() - s_m_);
    return p;
  }
  const bool moving = std::fabs(speed_mps) >= config_.min_match_speed_mps;
  Candidate c;
  if (state_ == RouteState::on_route) {
    // Stay on the stretch we were on: a window around the last match, wider thresholds.
    // Standing still the heading is noise: the direction of the last match decides, so a
    // route that doubles back does not flip to its other direction.
    const double lo = s_m_ - config_.search_back_m;
    const double hi = s_m_ + config_.search_ahead_m + std::fabs(speed_mps) * 2.0;
    const auto first = static_cast<std::size_t>(std::max<std::ptrdiff_t>(
        0, std::lower_bound(route_.s_m.begin(), route_.s_m.end(), lo) - route_.s_m.begin() - 1));
    const auto last = std::min<std::size_t>(
        n - 1, static_cast<std::size_t>(std::upper_bound(route_.s_m.begin(), route_.s_m.end(), hi) -
                                        route_.s_m.begin()));
    c = best(
        {pos, moving ? heading : last_dir_rad_, true, config_.exit_m, config_.exit_heading_rad},
        first, last);
  } else {
    c = best_near({pos, heading, moving, config_.enter_m, config_.enter_heading_rad});
  }
  if (c.refused_opposite && c.found) ++direction_holds_;
  judge(t_s, c.found);
  const bool snapped = c.found && state_ == RouteState::on_route;
  if (snapped != matched_) ++switches_;
  matched_ = snapped;
  if (matched_) snap(p, c.segment, c.t, pos);
  fill_progress(p);
  return p;
}

double RouteMatcher::turn_radius_m(double s_m, double window_m) const {
  const double h = 0.5 * window_m;
  const glm::dvec2 a = point_at(route_, s_m - h), b = point_at(route_, s_m),
                   c = point_at(route_, s_m + h);
  if (glm::length(b - a) < 1e-3 || glm::length(c - b) < 1e-3 || !(h > 0.0))
    return std::numeric_limits<double>::infinity();
  const double turn =
      std::fabs(wrap_pi(std::atan2(c.y - b.y, c.x - b.x) - std::atan2(b.y - a.y, b.x - a.x)));
  return turn > 1e-9 ? h / turn : std::numeric_limits<double>::infinity();
}

void RouteMatcher::reacquire() {
  state_ = RouteState::unknown;
  matched_ = false;
  since_t_s_ = -1.0;
}

RouteProgress RouteMatcher::along(double s_m) {
  RouteProgress p;
  if (route_.pos_enu.size() < 2 || !std::isfinite(s_m)) {
    fill_progress(p);
    p.matched = false;
    return p;
  }
  const double s = std::clamp(s_m, 0.0, route_.length_m());
  const auto it = std::upper_bound(route_.s_m.begin(), route_.s_m.end(), s);
  const std::size_t i = std::min<std::size_t>(
      route_.s_m.size() - 2,
      static_cast<std::size_t>(std::max<std::ptrdiff_t>(1, it - route_.s_m.begin()) - 1));
  const double len = route_.s_m[i + 1] - route_.s_m[i];
  const double t = len > 0.0 ? std::clamp((s - route_.s_m[i]) / len, 0.0, 1.0) : 0.0;
  if (!matched_) ++switches_;
  matched_ = true;
  state_ = RouteState::on_route;
  since_t_s_ = -1.0;
  snap(p, i, t, route_.pos_enu[i] + t * (route_.pos_enu[i + 1] - route_.pos_enu[i]));
  fill_progress(p);
  return p;
}

}  // namespace berann
