/// @file
/// PoseFilter: an extended Kalman filter over (x, y, heading, speed, yaw rate) in local ENU
/// metres. CAN odometry (speed, yaw rate — or yaw rate derived from steering angle or from
/// the rear wheel speeds, as the vehicle profile says) drives it at 50-100 Hz; GNSS fixes
/// correct it with their reported accuracy, after a chi-square gate on the innovation that
/// rejects multipath jumps. Heading is initialised from the GNSS course once moving; through
/// outages it dead-reckons with a growing covariance. Without odometry (GNSS only) an outage
/// is not extrapolated blindly: the yaw rate relaxes to zero, the speed decays (the expected
/// forward progress of a car that turns at random after a block or so) and the position
/// covariance grows by the distance the car could have driven. Defined behaviour for no fix
/// yet, out-of-order and duplicate times, clock jumps, NaN or absurd values, a reported sigma
/// of zero or absurd size, a receiver whose sigma is too optimistic (its innovations scale it
/// up), and reversing.
/// yaw_enu_rad is ENU yaw: counter-clockwise from east (+x); forward = (cos, sin).
/// It does not parse anything and does not snap to the route (route_matcher.hpp does).
#pragma once

#include <array>
#include <cstdint>

#include <glm/mat2x2.hpp>
#include <glm/vec2.hpp>

namespace berann {

enum class PoseStatus : std::uint8_t {
  no_fix,          ///< nothing known yet
  position_only,   ///< a fix, but no heading yet (not moving fast enough for a course)
  tracking,        ///< full state, GNSS recent
  dead_reckoning,  ///< full state, no accepted GNSS for longer than the outage threshold
};
const char* to_string(PoseStatus s);

struct PoseFilterConfig {
  double gate_chi2 = 13.8;            ///< 2 dof, 99.9 %: position innovations beyond are outliers
  double course_min_speed_mps = 3.0;  ///< GNSS course is used above this speed
  /// GNSS course sigma = course_floor_sigma_rad + gnss_velocity_sigma_mps / speed: a consumer
  /// receiver's Doppler velocity is good to a few tenths of a m/s (0.5 m/s and a 1.7 deg floor,
  /// before: the course counted for too little, and at 1 Hz the heading lagged each turn).
  double gnss_velocity_sigma_mps = 0.3;
  double course_floor_sigma_rad = 0.01;
  double accel_sigma_mps2 = 1.5;      ///< process noise on speed
  double yaw_accel_sigma_rps2 = 0.4;  ///< process noise on yaw rate
  double heading_sigma_rps = 0.005;   ///< process noise on heading (slip, yaw-rate bias)
  double pos_sigma_mps = 0.2;         ///< process noise on position (lateral slip)
  double outage_s = 2.0;              ///< no accepted fix for longer: dead_reckoning
  double max_speed_mps = 90.0;        ///< above (324 km/h) a value is absurd: rejected
  double max_yaw_rate_rps = 2.0;
  double clock_jump_s = 120.0;            ///< a forward step longer than this is a clock jump
  double out_of_order_tolerance_s = 1.0;  ///< further back than this is a backward clock jump
  double reset_after_rejected_s = 5.0;    ///< a fix stream rejected this long re-anchors the filter
  double yaw_rate_tau_s = 3.0;  ///< without odometry, yaw rate decays with this time constant
  /// GNSS-only outage: the speed decays with this time constant. Without odometry nothing says
  /// when the car brakes or turns; a receiver at 1 Hz misses single epochs, so the pose goes on
  /// for about that long and then stays: it moves at most v * tau (40 m at 50 km/h).
  double dr_speed_tau_s = 3.0;
  /// Reported sigma: <= 0 or NaN is replaced by fallback_sigma_m; above max_sigma_m the fix says
  /// nothing and is dropped; below min_sigma_m it is raised to it.
  double fallback_sigma_m = 10.0;
  double max_sigma_m = 150.0;
  double min_sigma_m = 0.3;
  double sigma_scale_rate = 0.05;  ///< how fast innovations scale an optimistic sigma (per fix)
  double max_sigma_scale = 400.0;  ///< variance scale bound (20x the reported sigma)
  bool use_can = true;             ///< false: GNSS-only (a benchmark baseline)
};

struct PoseFilterCounts {
  std::uint64_t fixes_used = 0;
  std::uint64_t fixes_gated = 0;      ///< rejected by the chi-square gate
  std::uint64_t fixes_duplicate = 0;  ///< same time as the previous fix
  std::uint64_t out_of_order = 0;     ///< older than the filter time: dropped
  std::uint64_t absurd = 0;           ///< NaN or out-of-range values: dropped
  std::uint64_t clock_jumps = 0;
  std::uint64_t resets = 0;  ///< re-anchored after a long rejected stream
  std::uint64_t odometry_used = 0;
  std::uint64_t sigma_fallback = 0;  ///< reported sigma <= 0 or NaN: fallback_sigma_m used
  std::uint64_t sigma_absurd = 0;    ///< reported sigma > max_sigma_m: fix dropped
  std::uint64_t sigma_inflated = 0;  ///< fixes whose sigma the innovations scaled up by > 2
  std::uint64_t constraints = 0;     ///< pose constraints applied (route tunnel mode)
};

struct FilterState {
  double t_s = 0.0;
  PoseStatus status = PoseStatus::no_fix;
  glm::dvec2 pos_enu{0.0};
  double yaw_enu_rad = 0.0;
  double speed_mps = 0.0;  ///< negative when reversing
  double yaw_rate_rps = 0.0;
  glm::dmat2 pos_cov_m2{0.0};
  double heading_sigma_rad = 0.0;
  double speed_sigma_mps = 0.0;
  double since_fix_s = 0.0;       ///< time since the last accepted GNSS fix
  double gnss_sigma_scale = 1.0;  ///< the innovations' verdict on the reported sigma (x)
};

class PoseFilter {
 public:
  explicit PoseFilter(const PoseFilterConfig& config = {});

  /// A GNSS position (ENU) with its 1-sigma per axis, and optionally speed/course (NaN when
  /// absent; course clockwise from north in radians). Returns true when accepted.
  bool gnss(double t_s, glm::dvec2 pos_enu, double sigma_m, double speed_mps, double course_rad);
  /// CAN odometry: speed (signed: negative reversing) and yaw rate, each NaN when absent.
  void odometry(double t_s, double speed_mps, double speed_sigma, double yaw_rate_rps,
                double yaw_sigma);
  /// Predicts to t_s (no measurement). Times before the filter time are ignored.
  void predict_to(double t_s);
  /// A pose known from elsewhere (the route in tunnel mode): position with its covariance and
  /// heading with its sigma, fused as a measurement at t_s (no gate). Ignored before a heading.
  void constrain(double t_s, glm::dvec2 pos_enu, const glm::dmat2& pos_cov_m2, double yaw_enu_rad,
                 double yaw_sigma_rad);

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
  /// Counts a gated fix; true when fixes have been gated for reset_after_rejected_s (the
  /// caller re-anchors on this one, counted as a reset).
  bool gated_long_enough(double t_s);
  bool odometry_fresh() const { return t_s_ - last_odometry_t_s_ <= 0.5; }
  void learn_sigma_scale(const double* y, double r);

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
  double dr_speed_mps_ = -1.0;  ///< GNSS-only outage: the speed it began with (-1: not in one)
  double sigma_scale_ = 1.0;    ///< variance scale of the reported sigma
  bool reversing_ = false;
  PoseFilterCounts counts_;
};

}  // namespace berann
