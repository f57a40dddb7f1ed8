#include <berann/view/follow_camera.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

#include <berann/core/check.hpp>

namespace berann {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// The first-order lag h' = (x - h) / tau over dt, exact for an input x that moves linearly
// from x0 to x1 meanwhile (so the result does not depend on how a span is cut into frames).
double lag(double h0, double x0, double x1, double dt, double tau) {
  if (tau <= 0.0) return x1;
  if (dt <= 0.0) return h0;
  const double k = -std::expm1(-dt / tau);  // 1 - exp(-dt / tau)
  return x0 + (h0 - x0) * (1.0 - k) + (x1 - x0) * (1.0 - k * tau / dt);
}

double decay(double dt, double tau) {
  return tau <= 0.0 ? 0.0 : std::exp(-dt / tau);
}

bool finite(const glm::dvec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

glm::dvec2 unit(double yaw_enu_rad) {
  return {std::cos(yaw_enu_rad), std::sin(yaw_enu_rad)};
}

// Speed along the vehicle's nose: reverse gear makes it backwards whatever its sign.
double signed_speed(const FollowInput& in) {
  return in.reversing ? -std::abs(in.speed_mps) : in.speed_mps;
}

bool backing(const FollowParams& p, const FollowInput& in) {
  return in.reversing || in.speed_mps < -p.heading_hold_speed_mps;
}

double look_ahead_target(const FollowParams& p, const FollowInput& in) {
  const double l =
      std::max(0.0, p.look_ahead_s * (std::abs(in.speed_mps) - p.heading_hold_speed_mps));
  return backing(p, in) ? -std::min(l, p.reverse_max_look_ahead_m)
                        : std::min(l, p.max_look_ahead_m);
}

// Whether the heading follows the input: hold below one speed, follow from another.
bool heading_following(const FollowParams& p, const FollowInput& in, bool was_following) {
  if (!in.heading_valid) return false;
  const double v = std::abs(in.speed_mps);
  if (v >= p.heading_resume_speed_mps) return true;
  if (v < p.heading_hold_speed_mps) return false;
  return was_following;
}

}  // namespace

Camera place_follow_camera(const glm::dvec3& look_at_enu, double compass_rad, Degrees alpha,
                           glm::ivec2 viewport, const FollowPlacement& placement) {
  Camera cam;
  const double alpha_deg = std::isfinite(alpha.value) ? std::clamp(alpha.value, 0.0, 90.0) : 0.0;
  const double a = Degrees(alpha_deg).radians().value;
  const double dist =
      placement.distance_m + (placement.steep_distance_m - placement.distance_m) * std::sin(a);
  cam.compass_rad = compass_rad;
  cam.view_angle = Degrees(alpha_deg);
  cam.viewport = viewport;
  cam.vertical_fov = placement.vertical_fov;
  const glm::dvec2 f = cam.forward();
  // The view axis points at the look-at point; a minimum height keeps alpha = 0 off the ground.
  const double height = std::max(dist * std::sin(a), placement.min_height_m);
  const double back = dist * std::cos(a);
  cam.position_enu = look_at_enu + glm::dvec3(-back * f.x, -back * f.y, height);
  return cam;
}

FollowInput follow_input(const PoseEstimate& pose, double ground_z_m, Degrees view_angle,
                         glm::ivec2 viewport) {
  FollowInput in;
  const glm::dvec2 p = pose.display_pos_enu();
  in.target_enu = {p.x, p.y, ground_z_m};
  in.yaw_enu_rad = pose.display_yaw_enu_rad();
  in.speed_mps = pose.speed_mps;
  in.reversing = pose.reversing;
  in.heading_valid =
      pose.status == PoseStatus::tracking || pose.status == PoseStatus::dead_reckoning;
  in.view_angle = view_angle;
  in.viewport = viewport;
  return in;
}

FollowCamera::FollowCamera(const FollowParams& params) : params_(params) {
  BERANN_CHECK(params.position_tau_s >= 0.0 && params.heading_tau_s >= 0.0 &&
                   params.look_ahead_tau_s >= 0.0 && params.reverse_tau_s >= 0.0,
               "FollowParams: time constants must be >= 0");
  BERANN_CHECK(params.heading_hold_speed_mps <= params.heading_resume_speed_mps,
               "FollowParams: heading_hold_speed_mps above heading_resume_speed_mps");
  BERANN_CHECK(params.max_look_ahead_m >= 0.0 && params.reverse_max_look_ahead_m >= 0.0 &&
                   params.look_ahead_s >= 0.0 && params.snap_distance_m > 0.0,
               "FollowParams: look-ahead and snap distances must be >= 0");
}

glm::dvec3 FollowCamera::look_at_enu() const {
  if (!state_) return glm::dvec3(0.0);
  const glm::dvec2 f = unit(state_->heading) * state_->look_ahead_m;
  return state_->anchor_enu + glm::dvec3(f, 0.0);
}

void FollowCamera::snap(const FollowInput& in, double t_s) {
  State s;
  s.t_s = t_s;
  s.target_enu = in.target_enu;
  s.anchor_enu = in.target_enu;
  // The heading: the input's when valid, else the one held so far, else north.
  double yaw = state_ ? wrap_pi(state_->heading) : std::numbers::pi / 2.0;
  if (in.heading_valid) yaw = in.yaw_enu_rad;
  s.heading_target = s.heading = yaw;
  s.heading_following = heading_following(params_, in, false);
  s.velocity_enu = s.heading_following ? signed_speed(in) * unit(yaw) : glm::dvec2(0.0);
  s.look_ahead_target_m = s.look_ahead_m = look_ahead_target(params_, in);
  s.reverse_target = s.reverse_blend = backing(params_, in) ? 1.0 : 0.0;
  state_ = s;
  ++snaps_;
}

Camera FollowCamera::update(const FollowInput& in, double t_s) {
  const bool yaw_ok = !in.heading_valid || std::isfinite(in.yaw_enu_rad);
  if (!std::isfinite(t_s) || !finite(in.target_enu) || !std::isfinite(in.speed_mps) || !yaw_ok ||
      !std::isfinite(in.view_angle.value)) {
    ++rejected_;
    return camera_;
  }
  if (!state_ || t_s < state_->t_s) {
    snap(in, t_s);
    camera_ = place(in);
    return camera_;
  }
  State& s = *state_;
  const double dt = t_s - s.t_s;

  // Position: the anchor moves as the speed along the heading predicts (trapezoid over the
  // step; nothing while the heading is held, so a car at rest stays put), and its error lags
  // away. What the prediction missed (a re-snap, a GNSS step) enters the error at the sample's
  // time, so a jump is followed the same way at any frame rate.
  s.heading_following = heading_following(params_, in, s.heading_following);
  const glm::dvec2 velocity =
      s.heading_following ? signed_speed(in) * unit(in.yaw_enu_rad) : glm::dvec2(0.0);
  const glm::dvec3 predicted(0.5 * (s.velocity_enu + velocity) * dt, 0.0);
  const glm::dvec3 miss = in.target_enu - s.target_enu - predicted;
  const glm::dvec3 error = (s.anchor_enu - s.target_enu) * decay(dt, params_.position_tau_s) - miss;
  if (std::hypot(error.x, error.y) > params_.snap_distance_m) {
    snap(in, t_s);
    camera_ = place(in);
    return camera_;
  }
  s.anchor_enu = in.target_enu + error;
  s.velocity_enu = velocity;
  s.target_enu = in.target_enu;

  // Heading: the target moves only while following; unwrapped so a lag never goes the long way.
  const double heading_from = s.heading_target;
  if (s.heading_following) s.heading_target += wrap_pi(in.yaw_enu_rad - s.heading_target);
  s.heading = lag(s.heading, heading_from, s.heading_target, dt, params_.heading_tau_s);
  const double turns = std::round(s.heading_target / kTwoPi) * kTwoPi;  // keep both small
  s.heading_target -= turns;
  s.heading -= turns;

  const double look_from = s.look_ahead_target_m;
  s.look_ahead_target_m = look_ahead_target(params_, in);
  s.look_ahead_m =
      lag(s.look_ahead_m, look_from, s.look_ahead_target_m, dt, params_.look_ahead_tau_s);

  // The reverse view: a switch, so it takes effect from the sample's time on.
  s.reverse_blend =
      s.reverse_target + (s.reverse_blend - s.reverse_target) * decay(dt, params_.reverse_tau_s);
  s.reverse_target = backing(params_, in) ? 1.0 : 0.0;
  s.t_s = t_s;
  camera_ = place(in);
  return camera_;
}

Camera FollowCamera::place(const FollowInput& in) const {
  const State& s = *state_;
  const double alpha = std::clamp(in.view_angle.value, 0.0, 90.0);
  const double raise = std::max(0.0, std::min(params_.reverse_view_angle.value, 90.0) - alpha);
  const Degrees view_angle(alpha + s.reverse_blend * raise);
  // The vehicle below the middle of the screen: look a share of the horizontal eye distance
  // further ahead (the driver sees more ahead than behind).
  const double a = view_angle.radians().value;
  const FollowPlacement& pl = params_.placement;
  const double back =
      (pl.distance_m + (pl.steep_distance_m - pl.distance_m) * std::sin(a)) * std::cos(a);
  const glm::dvec2 ahead = unit(s.heading) * (params_.frame_ahead_fraction * back);
  return place_follow_camera(look_at_enu() + glm::dvec3(ahead, 0.0),
                             wrap_pi(compass_from_yaw_enu(s.heading)), view_angle, in.viewport, pl);
}

}  // namespace berann
