// PoseFilter: an extended Kalman filter over (x, y, heading, speed, yaw rate) in local ENU
// metres. CAN odometry (speed, yaw rate — or yaw rate derived from steering angle or from
// the rear wheel speeds, as the vehicle profile says) drives it at 50-100 Hz; GNSS fixes
// correct it with their reported accuracy, after a chi-square gate on the innovation that
// rejects multipath jumps. Heading is initialised from the GNSS course once moving; through
// outages it dead-reckons with a growing covariance. Defined behaviour for no fix yet,
// out-of-order and duplicate times, clock jumps, NaN or absurd values, and reversing.
// yaw_enu_rad is ENU yaw: counter-clockwise from east (+x); forward = (cos, sin).
// It does not parse anything and does not snap to the route (route_matcher.hpp does).
#pragma once

#include <array>
#include <cstdint>

#include <glm/mat2x2.hpp>
#include <glm/vec2.hpp>

namespace berann {

enum class PoseStatus : std::uint8_t {
  no_fix,          // nothing known yet
  position_only,   // a fix, but no heading yet (not moving fast enough for a course)
  tracking,        // full state, GNSS recent
  dead_reckoning,  // full state, no accepted GNSS for longer than the outage threshold
};
const char* to_string(PoseStatus s);

struct PoseFilterConfig {
  double gate_chi2 = 13.8;            // 2 dof, 99.9 %: position innovations beyond are outliers
  double course_min_speed_mps = 3.0;  // GNSS course is used above this speed
  double accel_sigma_mps2 = 1.5;      // process noise on speed
  double yaw_accel_sigma_rps2 = 0.4;  // process noise on yaw rate
  double heading_sigma_rps = 0.005;   // process noise on heading (slip, yaw-rate bias)
  double pos_sigma_mps = 0.2;         // process noise on position (lateral slip)
  double outage_s = 2.0;              // no accepted fix for longer: dead_reckoning
  double max_speed_mps = 90.0;        // above (324 km/h) a value is absurd: rejected
  double max_yaw_rate_rps = 2.0;
  double clock_jump_s = 120.0;            // a forward step longer than this is a clock jump
  double out_of_order_tolerance_s = 1.0;  // further back than this is a backward clock jump
  double reset_after_rejected_s = 5.0;    // a fix stream rejected this long re-anchors the filter
  double yaw_rate_tau_s = 3.0;  // without odometry, yaw rate decays with this time constant
  bool use_can = true;          // false: GNSS-only (a benchmark baseline)
};

struct PoseFilterCounts {
  std::uint64_t fixes_used = 0;
  std::uint64_t fixes_gated = 0;      // rejected by the chi-square gate
  std::uint64_t fixes_duplicate = 0;  // same time as the previous fix
  std::uint64_t out_of_order = 0;     // older than the filter time: dropped
  std::uint64_t absurd = 0;           // NaN or out-of-range values: dropped
  std::uint64_t clock_jumps = 0;
  std::uint64_t resets = 0;  // re-anchored after a long rejected stream
  std::uint64_t odometry_used = 0;
};

struct FilterState {
  double t_s = 0.0;
  PoseStatus status = PoseStatus::no_fix;
  glm::dvec2 pos_enu{0.0};
  double yaw_enu_rad = 0.0;
  double speed_mps = 0.0;  // negative when reversing
  double yaw_rate_rps = 0.0;
  glm::dmat2 pos_cov_m2{0.0};
  double heading_sigma_rad = 0.0;
  double speed_sigma_mps = 0.0;
  double since_fix_s = 0.0;  // time since the last accepted GNSS fix
};

class PoseFilter {
 public:
  explicit PoseFilter(const PoseFilterConfig& config = {});

  // A GNSS position (ENU) with its 1-sigma per axis, and optionally speed/course (NaN when
  // absent; course clockwise from north in radians). Returns true when accepted.
  bool gnss(double t_s, glm::dvec2 pos_enu, double sigma_m, double speed_mps, double course_rad);
  // CAN odometry: speed (signed: negative reversing) and yaw rate, each NaN when absent.
  void odometry(double t_s, double speed_mps, double speed_sigma, double yaw_rate_rps,
                double yaw_sigma);
  // Predicts to t_s (no measurement). Times before the filter time are ignored.
  void predict_to(double t_s);

  FilterState state() const;
  const PoseFilterCounts& counts() const { return counts_; }
  const PoseFilterConfig& config() const { return config_; }
  bool reversing() const { return reversing_; }
  void set_reversing(bool r) { reversing_ = r; }

 private:
  using Vec = std::array<double, 5>;
  using Mat = std::array<std::array<double, 5>, 5>;
  enum class Time : std::uint8_t { ok, drop, jumped };
  Time advance(double t_s);
  void predict(double dt);
  bool update(const double* y, const double (*H)[5], const double* R, int m, double gate);
  void init_position(double t_s, glm::dvec2 pos, double sigma_m);
  // Counts a gated fix; true when fixes have been gated for reset_after_rejected_s (the
  // caller re-anchors on this one, counted as a reset).
  bool gated_long_enough(double t_s);

  PoseFilterConfig config_;
  PoseStatus status_ = PoseStatus::no_fix;
  Vec x_{};
  Mat P_{};
  double t_s_ = 0.0;
  bool have_time_ = false;
  double last_fix_t_s_ = -1e300;
  double last_accepted_fix_t_s_ = -1e300;
  double first_rejected_t_s_ = -1.0;
  double last_odometry_t_s_ = -1e300;
  bool reversing_ = false;
  PoseFilterCounts counts_;
};

}  // namespace berann
