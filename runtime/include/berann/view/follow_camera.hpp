/// @file
/// The view's follow camera. place_follow_camera() is the static placement: it looks at a point
/// on the ground from behind and above at the view angle alpha, from a distance that grows with
/// alpha (steeper views see more). FollowCamera drives that placement from the pose, frame by
/// frame, with time injected by the host:
///   - look-ahead: the look-at point lies ahead of the vehicle along its travel direction, by
///     L = clamp(look_ahead_s * (|v| - heading_hold_speed_mps), 0, max_look_ahead_m);
///   - damping: first-order lags with time constants, integrated exactly (for heading and
///     look-ahead: inputs that move linearly between updates; for the reverse switch and the
///     position's unpredicted jumps: steps at the update's time, taken from the next update on),
///     so 30 and 60 fps stepping agree. The position lag acts only on what speed and heading
///     do not predict (a route re-snap, a GNSS step): no lag at constant speed and heading;
///   - standstill: the heading target is held below heading_hold_speed_mps and followed again
///     from heading_resume_speed_mps, so GNSS heading noise at rest never rotates the view;
///     while it is held the position is not predicted either, so speed noise never moves it;
///   - reverse (the reversing flag, or rolling backwards faster than heading_hold_speed_mps):
///     the camera keeps the vehicle's heading (no 180 degree turn of the map), the look-ahead
///     points backwards along the travel direction (at most reverse_max_look_ahead_m), and the
///     view angle rises to at least reverse_view_angle, blended in and out over reverse_tau_s;
///   - snaps: the first update, a target more than snap_distance_m from where the camera
///     expected it (a teleport, a re-anchor) and time running backwards place the camera at
///     once, without flying; an update with a non-finite input keeps the last camera.
/// It does not choose the view angle (ViewAnglePolicy does), run the pose or touch the GPU.
#pragma once

#include <cstdint>
#include <optional>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <berann/core/angle.hpp>
#include <berann/pose/pose_session.hpp>
#include <berann/render/camera.hpp>

namespace berann {

/// The static geometry: eye distance to the look-at point, blended by sin(alpha).
struct FollowPlacement {
  double distance_m = 160.0;        ///< eye to look-at point at alpha = 0
  double steep_distance_m = 420.0;  ///< eye to look-at point at alpha = 90
  double min_height_m = 12.0;       ///< eye height above the look-at point, at least
  Degrees vertical_fov{50.0};       ///< the camera's (a portrait screen wants more)
};

/// The camera looking at `look_at_enu` with heading `compass_rad` (clockwise from north) and
/// view angle alpha (clamped to [0, 90]; NaN = 0).
Camera place_follow_camera(const glm::dvec3& look_at_enu, double compass_rad, Degrees alpha,
                           glm::ivec2 viewport, const FollowPlacement& placement = {});

struct FollowParams {
  FollowPlacement placement;
  /// Look-ahead L (see the top of this file): seconds of travel, and its caps in metres.
  double look_ahead_s = 2.5;
  double max_look_ahead_m = 60.0;
  double reverse_max_look_ahead_m = 15.0;
  /// Time constants of the first-order lags, seconds (0 = follow at once).
  double position_tau_s = 0.3;  ///< the part of the target's motion speed and heading miss
  double heading_tau_s = 0.6;
  double look_ahead_tau_s = 1.0;
  double reverse_tau_s = 0.8;  ///< the blend into and out of the reverse view
  /// Heading held below the first speed, followed again from the second (m/s, |speed|).
  double heading_hold_speed_mps = 1.5;
  double heading_resume_speed_mps = 2.0;
  Degrees reverse_view_angle{60.0};  ///< the view angle while reversing, at least
  double snap_distance_m = 200.0;    ///< a target farther than this from its expected place snaps
  /// The camera looks this share of its horizontal eye distance ahead of look_at_enu(), so
  /// the vehicle sits below the middle of the screen (0: at the middle).
  double frame_ahead_fraction = 0.3;
};

struct FollowInput {
  glm::dvec3 target_enu{0.0};  ///< the vehicle's ground position, z on the terrain
  double yaw_enu_rad = 0.0;    ///< vehicle heading (its nose), counter-clockwise from east
  double speed_mps = 0.0;      ///< negative when rolling backwards
  bool reversing = false;      ///< reverse gear: travel is backwards whatever the speed's sign
  bool heading_valid = true;   ///< false: yaw_enu_rad is ignored and the heading held
  Degrees view_angle{30.0};    ///< alpha, from the view-angle policy
  glm::ivec2 viewport{1280, 720};
};

/// The input for a pose: the displayed position at ground height `ground_z_m`, its heading
/// (valid while tracking or dead reckoning), speed and reversing flag.
FollowInput follow_input(const PoseEstimate& pose, double ground_z_m, Degrees view_angle,
                         glm::ivec2 viewport);

class FollowCamera {
 public:
  explicit FollowCamera(const FollowParams& params = {});

  /// The camera for display time t_s (seconds, any origin, normally increasing).
  Camera update(const FollowInput& in, double t_s);

  /// The last camera (a default Camera before the first good update).
  const Camera& camera() const { return camera_; }
  bool has_camera() const { return state_.has_value(); }
  /// Forgets the state: the next update snaps.
  void reset() { state_.reset(); }
  const FollowParams& params() const { return params_; }

  /// Where the camera looks: the smoothed vehicle position plus the look-ahead.
  glm::dvec3 look_at_enu() const;
  /// The signed look-ahead now, metres (negative: behind the vehicle, reversing).
  double look_ahead_m() const { return state_ ? state_->look_ahead_m : 0.0; }
  /// How far the reverse view is blended in, [0, 1].
  double reverse_blend() const { return state_ ? state_->reverse_blend : 0.0; }

  std::uint64_t snaps() const { return snaps_; }        // first updates, teleports, time reversals
  std::uint64_t rejected() const { return rejected_; }  // updates with a non-finite input

 private:
  struct State {
    double t_s = 0.0;
    glm::dvec3 target_enu{0.0};  ///< the last input position
    glm::dvec3 anchor_enu{0.0};  ///< the smoothed vehicle position
    glm::dvec2 velocity_enu{0.0};
    double heading_target = 0.0;  ///< yaw ENU, unwrapped (continuous across +-pi)
    double heading = 0.0;         ///< smoothed, unwrapped
    bool heading_following = false;
    double look_ahead_target_m = 0.0;
    double look_ahead_m = 0.0;
    double reverse_target = 0.0;
    double reverse_blend = 0.0;
  };

  void snap(const FollowInput& in, double t_s);
  Camera place(const FollowInput& in) const;

  FollowParams params_;
  std::optional<State> state_;
  Camera camera_;
  std::uint64_t snaps_ = 0;
  std::uint64_t rejected_ = 0;
};

}  // namespace berann
