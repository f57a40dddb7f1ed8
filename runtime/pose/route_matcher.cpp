#include "pose/route_matcher.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

namespace berann {

namespace {

double wrap_pi(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }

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

RouteMatcher::RouteMatcher(RoutePolyline route, const RouteMatcherConfig& config)
    : route_(std::move(route)), config_(config) {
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

RouteMatcher::Candidate RouteMatcher::best(glm::dvec2 pos, double heading, bool use_heading,
                                           std::size_t first, std::size_t last, double max_dist,
                                           double max_heading) const {
  Candidate c;
  for (std::size_t i = first; i < last; ++i) {
    const glm::dvec2 a = route_.pos_enu[i];
    const glm::dvec2 ab = route_.pos_enu[i + 1] - a;
    const double len2 = glm::dot(ab, ab);
    const double t = len2 > 0.0 ? std::clamp(glm::dot(pos - a, ab) / len2, 0.0, 1.0) : 0.0;
    const double d = glm::distance(pos, a + t * ab);
    if (d > max_dist || (c.found && d >= c.dist_m)) continue;
    const double hd = std::fabs(wrap_pi(heading - direction(i)));
    if (use_heading && hd > max_heading) continue;
    c = {true, i, t, d, hd};
  }
  return c;
}

RouteProgress RouteMatcher::update(glm::dvec2 pos, double heading, double speed_mps) {
  RouteProgress p;
  p.pos_enu = pos;
  p.heading_rad = heading;
  const std::size_t n = route_.pos_enu.size();
  if (n < 2) return p;
  const bool use_heading = std::fabs(speed_mps) >= config_.min_match_speed_mps;
  Candidate c;
  if (matched_) {
    // Stay on the stretch we were on: a window around the last match, wider thresholds.
    const double lo = s_m_ - config_.search_back_m;
    const double hi = s_m_ + config_.search_ahead_m + std::fabs(speed_mps) * 2.0;
    const auto first = static_cast<std::size_t>(
        std::max<std::ptrdiff_t>(0, std::lower_bound(route_.s_m.begin(), route_.s_m.end(), lo) -
                                        route_.s_m.begin() - 1));
    const auto last = std::min<std::size_t>(
        n - 1, static_cast<std::size_t>(std::upper_bound(route_.s_m.begin(), route_.s_m.end(), hi) -
                                        route_.s_m.begin()));
    c = best(pos, heading, use_heading, first, last, config_.exit_m, config_.exit_heading_rad);
  } else {
    c = best(pos, heading, use_heading, 0, n - 1, config_.enter_m, config_.enter_heading_rad);
  }
  if (c.found != matched_) ++switches_;
  matched_ = c.found;
  if (matched_) {
    const std::size_t i = c.segment;
    s_m_ = route_.s_m[i] + c.t * (route_.s_m[i + 1] - route_.s_m[i]);
    const glm::dvec2 a = route_.pos_enu[i];
    const glm::dvec2 ab = route_.pos_enu[i + 1] - a;
    p.pos_enu = a + c.t * ab;
    // The tangent over a chord of +-tangent_half_m: smooth through vertices, as a car turns.
    const glm::dvec2 chord = point_at(route_, s_m_ + config_.tangent_half_m) -
                             point_at(route_, s_m_ - config_.tangent_half_m);
    p.heading_rad = glm::length(chord) > 1e-6 ? std::atan2(chord.y, chord.x) : direction(i);
    const glm::dvec2 rel = pos - p.pos_enu;
    p.lateral_m = (ab.x * rel.y - ab.y * rel.x) / std::max(glm::length(ab), 1e-9);
  }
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
  return p;
}

}  // namespace berann
