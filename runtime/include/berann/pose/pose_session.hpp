/// @file
/// PoseSession: the one code path from inputs to a displayed pose, shared by live input and
/// drive replay. It takes NMEA bytes or sentences, CAN frames and GPIO events with their times,
/// decodes them (NMEA parser + fix assembler, DBC through the vehicle profile), feeds the
/// PoseFilter, and snaps the result onto the route. advance_to(t) gives the pose predicted to
/// a display time without disturbing the filter. Tunnel mode: in a GNSS outage without CAN
/// odometry, a pose that was on the route goes on along it at a speed that follows the route's
/// geometry (no faster than sqrt(a_lat * R) at each turn of radius R, braking into it) and the
/// trend of the last fixes (a car that was braking keeps braking to the speed of the corner
/// ahead, then picks up the speed it had before), with an along-track sigma that grows with the
/// time and a cross-track one of a road; the first fix after it is judged against that pose. A fix
/// whose receiver time runs ahead of its arrival (against the receiver's usual offset) is dropped
/// and counted. It does not read devices or files.
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include <berann/geo/local_frame.hpp>
#include <berann/geo/route_file.hpp>
#include <berann/input/gnss_fix.hpp>
#include <berann/input/nmea.hpp>
#include <berann/input/vehicle_profile.hpp>
#include <berann/pose/gnss_lag.hpp>
#include <berann/pose/input_sources.hpp>
#include <berann/pose/pose_filter.hpp>
#include <berann/pose/route_matcher.hpp>
#include <berann/pose/speed_series.hpp>

namespace berann {

struct PoseSessionConfig {
  std::optional<GeoPoint> origin;  ///< the ENU origin (the scene's); default: the route's first
                                   ///< point, else the first valid fix
  PoseFilterConfig filter;
  RouteMatcherConfig matcher;
  double uere_m = 2.5;  ///< HDOP -> sigma when a receiver sends no GST
  bool tunnel_mode = true;
  double tunnel_speed_sigma_rel = 0.25;  ///< the mean speed through an outage: held speed +-25 %
  double tunnel_cross_sigma_m = 5.0;     ///< across the road, in tunnel mode
  double tunnel_heading_sigma_rad = 0.1;
  /// Displayed heading on the route: the filter's heading blended onto the route's tangent by
  /// weight straightness x confidence. Straightness: 0 at a turn radius (over
  /// route_heading_window_m) <= route_heading_r0_m, 1 from route_heading_r1_m. Confidence: on
  /// route and snapped, falling linearly to 0 at the matcher's enter corridor (distance) and
  /// enter heading (angle). false: the filter's heading.
  bool route_heading = true;
  double route_heading_window_m = 20.0;
  double route_heading_r0_m = 50.0;
  double route_heading_r1_m = 200.0;
  /// The tunnel's speed profile (false: the speed at the last fix, held; a baseline). A turn
  /// of radius R is taken at no more than sqrt(tunnel_lateral_accel * R), R over
  /// tunnel_turn_window_m, braked into at tunnel_brake; a car whose last fixes' speed fell
  /// faster than tunnel_braking over tunnel_trend_s keeps braking at that rate to the speed of
  /// the slowest turn within its stopping distance (none: to a stop: it braked for something
  /// the route does not show), then, past the turn, goes back to the highest speed of the last
  /// tunnel_cruise_s at tunnel_resume_accel.
  bool tunnel_speed_profile = true;
  double tunnel_lateral_accel_mps2 = 2.5;
  double tunnel_turn_window_m = 20.0;
  double tunnel_brake_mps2 = 2.0;
  double tunnel_braking_mps2 = 0.5;
  double tunnel_trend_s = 2.0;
  double tunnel_cruise_s = 10.0;
  double tunnel_resume_accel_mps2 = 1.0;
  /// A fix whose receiver time is this much further ahead of its arrival time than the last
  /// fix's was is from the future: dropped, unless future_fix_steps in a row agree (a step of
  /// the receiver clock, taken and counted).
  double future_fix_s = 2.0;
  int future_fix_steps = 3;
  /// GNSS and CAN clocks that drift apart: the GNSS lag behind CAN, estimated from speed, is
  /// applied to each fix (moved on along the filter's motion) before it is fused.
  GnssLagConfig gnss_lag;
};

struct PoseEstimate {
  double t_s = 0.0;
  PoseStatus status = PoseStatus::no_fix;
  glm::dvec2 pos_enu{0.0};   ///< filtered
  double yaw_enu_rad = 0.0;  ///< ENU yaw, counter-clockwise from east
  double speed_mps = 0.0;    ///< negative when reversing
  double yaw_rate_rps = 0.0;
  glm::dmat2 pos_cov_m2{0.0};
  double heading_sigma_rad = 0.0;
  double speed_sigma_mps = 0.0;
  double since_fix_s = 0.0;
  bool tunnel = false;      ///< carried along the route through a GNSS outage without CAN
  double gnss_lag_s = 0.0;  ///< the GNSS lag behind CAN applied to the fixes (0 without CAN)
  double can_age_s = -1.0;  ///< since the last decoded vehicle signal; -1 when none yet
  bool can_fresh = false;   ///< can_age_s within the profile's signal timeout
  Gear gear = Gear::unknown;
  bool reversing = false;
  bool night = false;
  std::uint32_t view_presses = 0;
  RouteProgress route;  ///< the route match and progress (route.state, matched, s_m, ...)

  bool valid() const { return status != PoseStatus::no_fix; }
  bool off_route() const { return route.state == RouteState::off_route; }
  /// Added to yaw_enu_rad for display: on the route, where the road is straight, the heading
  /// follows the road's tangent (PoseSessionConfig::route_heading); 0 elsewhere.
  double display_yaw_offset_rad = 0.0;

  /// What to display: the position snapped onto the route when matched (never off route: then
  /// the filtered pose). The heading is the filter's, pulled onto the route's tangent where the
  /// road is straight and the match confident (a tangent through a corner is worse than the
  /// filter; see docs/pose.md); route.yaw_enu_rad has the route's own direction.
  glm::dvec2 display_pos_enu() const { return route.matched ? route.pos_enu : pos_enu; }
  double display_yaw_enu_rad() const { return yaw_enu_rad + display_yaw_offset_rad; }
};

struct PoseSessionCounts {
  NmeaCounts nmea;
  std::uint64_t fixes = 0;          ///< assembled epochs
  std::uint64_t fixes_invalid = 0;  ///< epochs without a usable position (no fix, V, quality 0)
  std::uint64_t can_frames = 0;
  std::uint64_t can_error_frames = 0;
  std::uint64_t gpio_events = 0;
  std::uint64_t fixes_sigma_zero = 0;  ///< GST sigma <= 0: HDOP (else 10 m) used instead
  std::uint64_t fixes_future = 0;      ///< receiver time ahead of its arrival: dropped
  std::uint64_t gnss_clock_steps = 0;  ///< the receiver-vs-arrival offset stepped: taken
  std::uint64_t tunnels = 0;           ///< outages carried along the route (tunnel mode)
  GnssLagCounts gnss_lag;              ///< the GNSS-behind-CAN lag fits (gnss_lag.hpp)
};

class PoseSession {
 public:
  /// codec: the vehicle's CAN decoding (absent: GNSS only). route: optional.
  PoseSession(const PoseSessionConfig& config, std::optional<VehicleCodec> codec,
              std::optional<Route> route);

  void on_nmea_bytes(double t_s, std::string_view bytes);
  void on_nmea_sentence(double t_s, std::string_view sentence);
  void on_can_frame(double t_s, const CanFrame& frame);
  void on_gpio(const GpioEvent& event);
  /// End of an input stream: flushes a partial NMEA epoch.
  void finish_nmea(double t_s);
  /// A whole fix from a source that assembles its own (gpsd's TPV reports, GpsdReader),
  /// received at t_s: taken exactly like an NMEA epoch.
  void on_gnss_fix(double t_s, const GnssFix& fix) { on_fix(t_s, fix); }

  /// The pose predicted to t_s, route-matched. The filter itself is not advanced: a
  /// measurement older than t_s but newer than the last one is still taken.
  const PoseEstimate& advance_to(double t_s);
  const PoseEstimate& pose() const { return estimate_; }

  const PoseSessionCounts& counts() const { return counts_; }
  const PoseFilter& filter() const { return filter_; }
  const VehicleCodec* codec() const { return codec_ ? &*codec_ : nullptr; }
  const std::optional<LocalFrame>& frame() const { return frame_; }
  const RouteMatcher* matcher() const { return matcher_ ? &*matcher_ : nullptr; }

 private:
  void on_fix(double t_s, const GnssFix& fix);
  void on_sample(double t_s, const VehicleSample& s);
  void set_frame(const GeoPoint& origin);
  /// False when the fix's receiver time runs ahead of its arrival (dropped and counted).
  bool fix_time_plausible(double t_s, const GnssFix& fix);
  /// The tunnel pose at t_s: along the route from where the outage began, the speed profile
  /// moved on to t_s.
  void tunnel_pose(double t_s, PoseEstimate& e);
  /// Sets the tunnel's speed profile off from the last fixes' speeds.
  void tunnel_begin();
  void route_heading(PoseEstimate& e) const;
  /// Moves the tunnel's distance and speed on to t_s.
  void tunnel_step(double t_s);
  /// The speed the route allows at s_m: each turn's sqrt(a_lat R), braked into (a table at
  /// kCapStep_m built with the matcher).
  double tunnel_cap_mps(double s_m) const;
  void build_tunnel_caps();
  /// A decoded vehicle signal within the profile's timeout of t_s.
  bool can_fresh(double t_s) const;

  struct Tunnel {
    bool active = false;
    double start_t_s = 0.0;
    double start_s_m = 0.0;
    double speed_mps = 0.0;     ///< at the last fix (the covariance's scale)
    double start_var_m2 = 0.0;  ///< the along-track variance it began with
    /// The speed profile, moved on to t_s.
    double t_s = 0.0;
    double s_m = 0.0;
    double v_mps = 0.0;
    bool braking = false;
    double brake_mps2 = 0.0;  ///< the last fixes' deceleration (> 0), while braking
    double target_mps = 0.0;  ///< braking down to this (the corner's speed; 0: a stop)
    double corner_s_m = 0.0;  ///< ... until past this
    double cruise_mps = 0.0;  ///< then back to this
  };

  PoseSessionConfig config_;
  std::optional<VehicleCodec> codec_;
  std::optional<Route> route_;
  std::optional<LocalFrame> frame_;
  std::optional<RouteMatcher> matcher_;
  PoseFilter filter_;
  std::optional<PoseFilter> display_;  ///< filter_ predicted to the last display time
  std::uint64_t measurements_ = 0;     ///< fixes and vehicle samples handed to filter_
  std::uint64_t display_measurements_ = 0;
  NmeaSplitter splitter_;
  GnssFixAssembler assembler_;
  PoseSessionCounts counts_;
  PoseEstimate estimate_;
  VehicleSample sample_;
  Tunnel tunnel_;
  std::vector<double> tunnel_caps_mps_;  ///< tunnel_cap_mps at every kCapStep_m of the route
  SpeedSeries fix_speeds_;               ///< the GNSS speed of the last fixes
  GnssLagEstimator gnss_lag_;
  double utc_offset_s_ = std::nan("");  // receiver time - arrival time of the last fix taken
  double future_offset_s_ = 0.0;        ///< the offset of the run of future fixes
  int future_run_ = 0;
  double last_can_t_s_ = -1.0;
  double last_speed_mps_ = 0.0;  ///< unsigned, for the steering yaw model
  double last_speed_t_s_ = -1e300;
  Gear gear_ = Gear::unknown;
  bool reverse_gpio_ = false;
  bool night_ = false;
  std::uint32_t view_presses_ = 0;
};

}  // namespace berann
