#include <berann/pose/pose_session.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>

#include <berann/core/angle.hpp>

namespace berann {

namespace {

constexpr double kCapStep_m = 2.0;      // the tunnel's speed-cap table spacing
constexpr double kTunnelStep_s = 0.05;  // its speed profile's integration step

}  // namespace

PoseSession::PoseSession(const PoseSessionConfig& config, std::optional<VehicleCodec> codec,
                         std::optional<Route> route)
    : config_(config),
      codec_(std::move(codec)),
      route_(std::move(route)),
      filter_(config.filter),
      gnss_lag_(config.gnss_lag) {
  if (config_.origin) {
    set_frame(*config_.origin);
  } else if (route_ && !route_->points.empty()) {
    set_frame(route_->points.front());
  }
}

void PoseSession::set_frame(const GeoPoint& origin) {
  frame_.emplace(origin);
  if (route_) matcher_.emplace(to_enu_polyline(*route_, *frame_), config_.matcher);
  build_tunnel_caps();
}

void PoseSession::build_tunnel_caps() {
  tunnel_caps_mps_.clear();
  if (!matcher_) return;
  const auto n = static_cast<std::size_t>(matcher_->route().length_m() / kCapStep_m) + 2;
  tunnel_caps_mps_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double r =
        matcher_->turn_radius_m(kCapStep_m * static_cast<double>(i), config_.tunnel_turn_window_m);
    tunnel_caps_mps_[i] = std::isfinite(r) ? std::sqrt(config_.tunnel_lateral_accel_mps2 * r)
                                           : config_.filter.max_speed_mps;
  }
  // Braked into: no faster before a turn than stopping distance allows.
  for (std::size_t i = n - 1; i-- > 0;)
    tunnel_caps_mps_[i] =
        std::fmin(tunnel_caps_mps_[i], std::sqrt(tunnel_caps_mps_[i + 1] * tunnel_caps_mps_[i + 1] +
                                                 2.0 * config_.tunnel_brake_mps2 * kCapStep_m));
}

double PoseSession::tunnel_cap_mps(double s_m) const {
  if (tunnel_caps_mps_.empty()) return config_.filter.max_speed_mps;
  const double x =
      std::clamp(s_m / kCapStep_m, 0.0, static_cast<double>(tunnel_caps_mps_.size() - 1));
  const auto i = std::min(static_cast<std::size_t>(x), tunnel_caps_mps_.size() - 2);
  const double u = x - static_cast<double>(i);
  return tunnel_caps_mps_[i] + u * (tunnel_caps_mps_[i + 1] - tunnel_caps_mps_[i]);
}

void PoseSession::on_nmea_bytes(double t_s, std::string_view bytes) {
  splitter_.feed(bytes, [&](std::string_view s) { on_nmea_sentence(t_s, s); });
  counts_.nmea.garbage_bytes = splitter_.garbage_bytes();
  counts_.nmea.comment_lines = splitter_.comment_lines();
}

void PoseSession::on_nmea_sentence(double t_s, std::string_view sentence) {
  const NmeaParse p = parse_nmea_sentence(sentence);
  counts_.nmea.add(p.verdict);
  if (p.verdict != NmeaVerdict::parsed) return;
  // A fix is stamped with the arrival of its epoch's last sentence, not with the sentence of
  // the next epoch that closed it (a whole epoch later).
  assembler_.add(p.record, t_s, [&](const GnssFix& fix) { on_fix(fix.received_s, fix); });
}

void PoseSession::finish_nmea(double t_s) {
  splitter_.finish([&](std::string_view s) { on_nmea_sentence(t_s, s); });
  assembler_.finish([&](const GnssFix& fix) { on_fix(fix.received_s, fix); });
}

bool PoseSession::fix_time_plausible(double t_s, const GnssFix& fix) {
  if (!std::isfinite(fix.utc_s) || !std::isfinite(t_s)) return true;
  const double offset = fix.utc_s - t_s;
  if (std::isnan(utc_offset_s_) || offset - utc_offset_s_ <= config_.future_fix_s) {
    // A step back (the receiver clock re-synchronised) is taken at once; the fix is now.
    if (!std::isnan(utc_offset_s_) && offset - utc_offset_s_ < -config_.future_fix_s)
      ++counts_.gnss_clock_steps;
    utc_offset_s_ = offset;
    future_run_ = 0;
    return true;
  }
  // Ahead: one glitched epoch is dropped; a run that agrees is a clock step.
  if (future_run_ > 0 && std::fabs(offset - future_offset_s_) <= config_.future_fix_s) {
    ++future_run_;
  } else {
    future_run_ = 1;
    future_offset_s_ = offset;
  }
  if (future_run_ >= config_.future_fix_steps) {
    ++counts_.gnss_clock_steps;
    utc_offset_s_ = offset;
    future_run_ = 0;
    return true;
  }
  ++counts_.fixes_future;
  return false;
}

void PoseSession::on_fix(double t_s, const GnssFix& fix) {
  ++measurements_;
  ++counts_.fixes;
  if (!fix.valid() || !validate(fix.position).ok()) {
    ++counts_.fixes_invalid;
    return;
  }
  if (!fix_time_plausible(t_s, fix)) return;
  fix_speeds_.push(t_s, fix.speed_mps, std::fmax(config_.tunnel_trend_s, config_.tunnel_cruise_s));
  if ((std::isfinite(fix.sigma_lat_m) && fix.sigma_lat_m <= 0.0) ||
      (std::isfinite(fix.sigma_lon_m) && fix.sigma_lon_m <= 0.0))
    ++counts_.fixes_sigma_zero;
  if (!frame_) set_frame(GeoPoint{fix.position.lat_deg, fix.position.lon_deg, fix.position.alt_m});
  const glm::dvec3 e = frame_->to_enu(fix.position);
  const double course_rad = Degrees(fix.course_deg).radians().value;
  filter_.set_reversing(gear_ == Gear::reverse || reverse_gpio_);
  if (tunnel_.active) {
    // Out of the tunnel: the filter learns where the route carried the car before it judges
    // the first fix (its own straight-line guess may be far off at a corner).
    PoseEstimate at;
    tunnel_pose(t_s, at);
    filter_.constrain(t_s, at.pos_enu, at.pos_cov_m2, at.yaw_enu_rad,
                      config_.tunnel_heading_sigma_rad);
    tunnel_.active = false;
    matcher_->reacquire();  // the tunnel's guess along the road may be far off: search afresh
  }
  glm::dvec2 pos(e.x, e.y);
  double speed = fix.speed_mps;
  double course = course_rad;
  const bool with_can = can_fresh(t_s);
  if (with_can) gnss_lag_.gnss_speed(t_s, fix.speed_mps);
  counts_.gnss_lag = gnss_lag_.counts();
  const double lag = with_can ? gnss_lag_.lag_s() : 0.0;
  const FilterState st = filter_.state();
  if (lag != 0.0 && st.status == PoseStatus::tracking) {
    // The fix describes the car lag seconds ago: move it on along the filter's motion since.
    const double yaw_mid = st.yaw_enu_rad - 0.5 * st.yaw_rate_rps * lag;
    pos += lag * st.speed_mps * glm::dvec2(std::cos(yaw_mid), std::sin(yaw_mid));
    course -= st.yaw_rate_rps * lag;  // compass course turns clockwise
    // The speed over ground then, moved on by the CAN acceleration: never below 0 (braking to
    // a stop, it would be, and the filter would call the fix's speed absurd).
    const double accel = gnss_lag_.can_accel_mps2();
    if (std::isfinite(accel)) speed = std::fmax(0.0, speed + accel * lag);
  }
  (void)filter_.gnss(t_s, pos, fix.horizontal_sigma_m(config_.uere_m), speed, course);
}

bool PoseSession::can_fresh(double t_s) const {
  return codec_ && last_can_t_s_ >= 0.0 &&
         t_s - last_can_t_s_ <= codec_->profile().signal_timeout_s;
}

void PoseSession::route_heading(PoseEstimate& e) const {
  e.display_yaw_offset_rad = 0.0;
  if (!config_.route_heading || !matcher_ || !e.route.matched ||
      e.route.state != RouteState::on_route)
    return;
  // A phone nav app shows the road's direction on a straight road: the filter's heading carries
  // its noise and, at 1 Hz, the lag of the last turn. Through a corner the tangent of a
  // polyline jumps, so it gives way to the filter there.
  const double r = matcher_->turn_radius_m(e.route.s_m, config_.route_heading_window_m);
  const double straight = std::clamp(
      (r - config_.route_heading_r0_m) / (config_.route_heading_r1_m - config_.route_heading_r0_m),
      0.0, 1.0);
  const double d = wrap_pi(e.route.yaw_enu_rad - e.yaw_enu_rad);
  const double by_angle = 1.0 - std::fabs(d) / config_.matcher.enter_heading_rad;
  const double by_distance = 1.0 - std::fabs(e.route.lateral_m) / config_.matcher.enter_m;
  const double w = straight * std::clamp(std::fmin(by_angle, by_distance), 0.0, 1.0);
  e.display_yaw_offset_rad = w * d;
}

void PoseSession::tunnel_begin() {
  Tunnel& T = tunnel_;
  T.t_s = T.start_t_s;
  T.s_m = T.start_s_m;
  T.v_mps = T.speed_mps;
  T.braking = false;
  T.cruise_mps = T.v_mps;
  if (!config_.tunnel_speed_profile || T.v_mps <= 0.0 || fix_speeds_.size() < 3) return;
  // The trend of the last fixes: tunnel_trend_s, and at least the last three.
  const auto& f = fix_speeds_.samples();
  const double t_last = f.back().t_s;
  const double a =
      fix_speeds_.slope(std::fmin(t_last - config_.tunnel_trend_s, f[f.size() - 3].t_s), t_last);
  if (!std::isfinite(a)) return;
  if (std::fabs(a) > config_.tunnel_braking_mps2)
    T.cruise_mps = std::fmax(T.v_mps, fix_speeds_.max(t_last - config_.tunnel_cruise_s, t_last));
  if (a >= -config_.tunnel_braking_mps2) return;
  // Braking: for the slowest turn within the stopping distance at this rate, else for
  // something the route does not show (to a stop).
  T.braking = true;
  T.brake_mps2 = -a;
  T.target_mps = 0.0;
  T.corner_s_m = std::numeric_limits<double>::infinity();
  const double reach =
      T.s_m + T.v_mps * T.v_mps / (2.0 * T.brake_mps2) + config_.tunnel_turn_window_m;
  double slowest = T.v_mps;
  for (double s = T.s_m; s <= reach; s += kCapStep_m) {
    const double cap = tunnel_cap_mps(s);
    if (cap < slowest) {
      slowest = cap;
      T.corner_s_m = s;
    }
  }
  if (std::isfinite(T.corner_s_m)) T.target_mps = slowest;
}

void PoseSession::tunnel_step(double t_s) {
  Tunnel& T = tunnel_;
  while (T.t_s < t_s - 1e-9) {
    const double h = std::fmin(kTunnelStep_s, t_s - T.t_s);
    double v = T.v_mps;
    if (config_.tunnel_speed_profile && v >= 0.0) {
      if (T.braking && T.s_m > T.corner_s_m) T.braking = false;
      v = T.braking
              ? std::fmax(v - T.brake_mps2 * h, std::fmin(v, T.target_mps))
              : std::fmin(v + config_.tunnel_resume_accel_mps2 * h, std::fmax(v, T.cruise_mps));
      v = std::fmin(v, tunnel_cap_mps(T.s_m));
    }
    T.s_m += v * h;
    T.v_mps = v;
    T.t_s += h;
  }
}

void PoseSession::tunnel_pose(double t_s, PoseEstimate& e) {
  const double dt = std::fmax(0.0, t_s - tunnel_.start_t_s);
  tunnel_step(t_s);
  e.route = matcher_->along(tunnel_.s_m);
  e.tunnel = true;
  e.pos_enu = e.route.pos_enu;
  e.yaw_enu_rad = e.route.yaw_enu_rad;
  e.speed_mps = tunnel_.v_mps;
  e.yaw_rate_rps = 0.0;
  const double along_sigma = config_.tunnel_speed_sigma_rel * std::fabs(tunnel_.speed_mps) * dt;
  const double along_var = tunnel_.start_var_m2 + along_sigma * along_sigma;
  const double cross_var = config_.tunnel_cross_sigma_m * config_.tunnel_cross_sigma_m;
  const glm::dvec2 f(std::cos(e.yaw_enu_rad), std::sin(e.yaw_enu_rad));
  const glm::dvec2 l(-f.y, f.x);
  e.pos_cov_m2 = along_var * glm::outerProduct(f, f) + cross_var * glm::outerProduct(l, l);
  e.heading_sigma_rad = config_.tunnel_heading_sigma_rad;
}

void PoseSession::on_can_frame(double t_s, const CanFrame& frame) {
  ++counts_.can_frames;
  if (frame.error) {
    ++counts_.can_error_frames;
    return;
  }
  if (!codec_ || !codec_->decode(frame, sample_)) return;
  on_sample(t_s, sample_);
}

void PoseSession::on_sample(double t_s, const VehicleSample& s) {
  using VS = VehicleSignal;
  const VehicleProfile& prof = codec_->profile();
  last_can_t_s_ = t_s;
  if (s.has(VS::gear)) gear_ = s.gear;
  const bool reversing = gear_ == Gear::reverse || reverse_gpio_;
  filter_.set_reversing(reversing);
  const double sign = reversing ? -1.0 : 1.0;
  double speed = std::nan("");
  double yaw = std::nan("");
  const bool wheels_rear = s.has(VS::wheel_speed_rl) && s.has(VS::wheel_speed_rr);
  if (s.has(VS::speed)) {
    speed = s.get(VS::speed);
  } else if (!prof.binding(VS::speed).bound && wheels_rear) {
    speed = 0.5 * (s.get(VS::wheel_speed_rl) + s.get(VS::wheel_speed_rr));
  }
  if (!std::isnan(speed)) {
    last_speed_mps_ = std::fabs(speed);
    last_speed_t_s_ = t_s;
    gnss_lag_.can_speed(t_s, last_speed_mps_);
    speed = sign * std::fabs(speed);
  }
  const bool speed_recent = t_s - last_speed_t_s_ <= prof.signal_timeout_s;
  switch (prof.yaw_source) {
    case YawSource::yaw_rate:
      if (s.has(VS::yaw_rate)) yaw = s.get(VS::yaw_rate);
      break;
    case YawSource::steering:
      if (s.has(VS::steering_angle) && speed_recent) {
        const double road_wheel = s.get(VS::steering_angle) / prof.steering_ratio;
        yaw = sign * last_speed_mps_ * std::tan(road_wheel) / prof.wheelbase_m;
      }
      break;
    case YawSource::wheel_speeds:
      if (wheels_rear)
        yaw = sign * (s.get(VS::wheel_speed_rr) - s.get(VS::wheel_speed_rl)) / prof.track_width_m;
      break;
    case YawSource::none:
      break;
  }
  ++measurements_;
  if (std::isnan(speed) && std::isnan(yaw)) return;
  filter_.odometry(t_s, speed, prof.speed_sigma_mps, yaw, prof.yaw_rate_sigma_rps);
}

void PoseSession::on_gpio(const GpioEvent& e) {
  ++counts_.gpio_events;
  switch (e.line) {
    case GpioLine::day_night:
      night_ = e.active;
      break;
    case GpioLine::reverse:
      reverse_gpio_ = e.active;
      break;
    case GpioLine::view_button:
      if (e.active) ++view_presses_;
      break;
  }
}

const PoseEstimate& PoseSession::advance_to(double t_s) {
  // Display-time prediction runs on a copy and never moves the filter, so a measurement
  // stamped a little before t_s (live input latency) is still taken. The copy is kept between
  // calls while no measurement arrives, so in a long silence (an outage without CAN) each call
  // predicts only the time since the previous call.
  if (!display_ || display_measurements_ != measurements_) {
    display_ = filter_;
    display_measurements_ = measurements_;
  }
  display_->predict_to(t_s);
  const FilterState st = display_->state();
  PoseEstimate& e = estimate_;
  // Where the last call showed the car: where a tunnel begins.
  const bool was_on_route = e.route.matched && e.route.state == RouteState::on_route;
  const Tunnel was{
      true, e.t_s, e.route.s_m, 0.0,
      glm::dot(e.pos_cov_m2 * glm::dvec2(std::cos(e.yaw_enu_rad), std::sin(e.yaw_enu_rad)),
               glm::dvec2(std::cos(e.yaw_enu_rad), std::sin(e.yaw_enu_rad)))};
  e.t_s = std::isfinite(t_s) ? std::fmax(t_s, st.t_s) : st.t_s;
  e.status = st.status;
  e.pos_enu = st.pos_enu;
  e.yaw_enu_rad = st.yaw_enu_rad;
  e.speed_mps = st.speed_mps;
  e.yaw_rate_rps = st.yaw_rate_rps;
  e.pos_cov_m2 = st.pos_cov_m2;
  e.heading_sigma_rad = st.heading_sigma_rad;
  e.speed_sigma_mps = st.speed_sigma_mps;
  e.since_fix_s = st.since_fix_s;
  e.tunnel = false;
  e.can_age_s = last_can_t_s_ < 0.0 ? -1.0 : e.t_s - last_can_t_s_;
  e.can_fresh = can_fresh(e.t_s);
  e.gnss_lag_s = e.can_fresh ? gnss_lag_.lag_s() : 0.0;
  e.gear = gear_;
  e.reversing = gear_ == Gear::reverse || reverse_gpio_;
  e.night = night_;
  e.view_presses = view_presses_;
  // Tunnel mode: GNSS lost, no CAN to dead-reckon with, and the car was on the route.
  const bool outage =
      config_.tunnel_mode && matcher_ && st.status == PoseStatus::dead_reckoning && !e.can_fresh;
  if (!outage) tunnel_.active = false;
  if (outage && !tunnel_.active && was_on_route) {
    tunnel_ = was;
    tunnel_.speed_mps = filter_.state().speed_mps;  // at the last fix, before any decay
    tunnel_begin();
    ++counts_.tunnels;
  }
  if (tunnel_.active) {
    tunnel_pose(e.t_s, e);
    return e;
  }
  e.route = RouteProgress{};
  e.route.pos_enu = e.pos_enu;
  e.route.yaw_enu_rad = e.yaw_enu_rad;
  if (matcher_) e.route.state = matcher_->state();
  if (matcher_ && (st.status == PoseStatus::tracking || st.status == PoseStatus::dead_reckoning))
    e.route = matcher_->update(e.t_s, e.pos_enu, e.yaw_enu_rad, e.speed_mps);
  route_heading(e);
  return e;
}

}  // namespace berann
