/// @file
/// The view-angle policy: which view angle alpha the follow camera uses, from the speed, the
/// distance to the next manoeuvre and the view button, with time injected by the host.
///   - auto: a speed angle, eased from `slow` (at or below slow_speed_mps: crawling, see
///     around) to `open_road` (at or above open_road_speed_mps: low and degressive, see far
///     ahead), then eased toward `turn` as the next turn comes from turn_far_m to turn_near_m
///     (steep and progressive, so the turn is seen). After the turn the turn weight is held for
///     turn_hold_s before it follows the next turn's distance;
///   - degressive / progressive: the fixed angles of those modes;
///   - each view-button press (the PoseEstimate::view_presses counter going up) cycles
///     auto -> degressive -> progressive -> auto; a counter that goes down is taken as a reset
///     and cycles nothing;
///   - alpha follows its target like a critically damped spring of time constant ease_s whose
///     speed is capped at max_rate_deg_s: it eases in and out and never jumps. A new target is
///     followed from its update's time on (so a change is followed alike at any frame rate);
///     the first update starts at the target;
///   - an override (a fixed alpha, or a sweep over time: berann-nav --view-angle / --sweep)
///     bypasses all of that and is exact at once; button presses still cycle the mode beneath,
///     and when the override is cleared alpha eases from the override's value.
/// The policy is data (routes/presets/view_policy.json), read by load_view_policy(). It does not
/// place the camera (FollowCamera does) or raise the view for reversing (FollowCamera does).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include <berann/core/angle.hpp>
#include <berann/core/result.hpp>
#include <berann/pose/pose_session.hpp>

namespace berann {

enum class ViewMode : std::uint8_t { automatic, degressive, progressive };
const char* to_string(ViewMode mode);  ///< "auto", "degressive", "progressive"

/// The file's "auto" object. Every field is required in the file.
struct AutoViewAngles {
  Degrees open_road{20.0};            ///< open_road_deg: cruising, no turn near
  Degrees slow{45.0};                 ///< slow_deg: at or below slow_speed_mps
  double slow_speed_mps = 5.0;        ///< slow_speed_mps
  double open_road_speed_mps = 15.0;  ///< open_road_speed_mps, > slow_speed_mps
  Degrees turn{55.0};                 ///< turn_deg: at turn_near_m or nearer
  double turn_near_m = 80.0;          ///< turn_near_m
  double turn_far_m = 400.0;          ///< turn_far_m, > turn_near_m: no turn influence beyond
  double turn_hold_s = 3.0;           ///< turn_hold_s: the turn weight held after the turn
};

/// A policy file. Defaults are those of routes/presets/view_policy.json.
struct ViewAnglePolicyConfig {
  std::string name;                             ///< optional
  ViewMode initial_mode = ViewMode::automatic;  ///< optional "initial_mode": "auto" by default
  AutoViewAngles automatic;                     ///< "auto", required
  Degrees degressive{25.0};                     ///< degressive_deg, required
  Degrees progressive{65.0};                    ///< progressive_deg, required
  double max_rate_deg_s = 15.0;                 ///< max_rate_deg_s, required, > 0
  double ease_s = 0.5;                          ///< ease_s, required, >= 0 (0: rate limit only)
};

/// Reads a policy: `file: json.path: reason` on the first error. Angles must lie in [0, 90],
/// speeds, distances and times be >= 0, max_rate_deg_s > 0, slow_speed_mps <
/// open_road_speed_mps and turn_near_m < turn_far_m. Only name, description and initial_mode
/// may be missing; a missing number is an error (so a misspelt field is not silently defaulted).
Result<ViewAnglePolicyConfig> parse_view_policy(const std::string& json_text,
                                                const std::string& source);
Result<ViewAnglePolicyConfig> load_view_policy(const std::string& path);

struct PolicyInput {
  double speed_mps = 0.0;      ///< its sign is ignored
  bool has_next_turn = false;  ///< a turn ahead on a matched route
  double next_turn_m = 0.0;    ///< distance to it
  std::uint32_t view_presses = 0;
};

/// The input for a pose: a next turn counts only while the route is matched.
PolicyInput policy_input(const PoseEstimate& pose);

struct PolicyOutput {
  Degrees view_angle{0.0};  ///< alpha for this frame (the override's while one is set)
  ViewMode mode = ViewMode::automatic;
  bool overridden = false;
};

class ViewAnglePolicy {
 public:
  explicit ViewAnglePolicy(const ViewAnglePolicyConfig& policy = {});

  /// Alpha at display time t_s (seconds, normally increasing; a step back moves nothing).
  /// Non-finite speeds keep the last target; a non-finite distance counts as no turn.
  PolicyOutput update(const PolicyInput& in, double t_s);

  Degrees alpha() const { return alpha_; }
  /// Where alpha is heading: the policy's target, also while an override is set.
  Degrees target() const { return target_; }
  ViewMode mode() const { return mode_; }
  void set_mode(ViewMode mode) { mode_ = mode; }
  const ViewAnglePolicyConfig& policy() const { return policy_; }

  /// Overrides: a fixed alpha, or alpha from `from` at start_s linearly to `to` at
  /// start_s + duration_s (held at the ends).
  void set_fixed(Degrees alpha);
  void set_sweep(Degrees from, Degrees to, double start_s, double duration_s);
  void clear_override() { override_.reset(); }
  bool overridden() const { return override_.has_value(); }

 private:
  struct Override {
    Degrees from, to;
    double start_s = 0.0;
    double duration_s = 0.0;
  };

  Degrees auto_target(const PolicyInput& in, double t_s);
  void follow(double dt);

  ViewAnglePolicyConfig policy_;
  ViewMode mode_;
  std::optional<Override> override_;
  bool started_ = false;
  double t_s_ = 0.0;
  std::uint32_t presses_ = 0;
  Degrees alpha_{0.0};
  double rate_deg_s_ = 0.0;  ///< alpha's speed
  Degrees target_{0.0};
  double turn_weight_ = 0.0;  ///< held after a turn
  double turn_hold_until_s_ = 0.0;
};

}  // namespace berann
