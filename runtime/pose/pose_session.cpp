#include <berann/pose/pose_session.hpp>

#include <cmath>
#include <numbers>

#include <berann/core/angle.hpp>

namespace berann {

PoseSession::PoseSession(const PoseSessionConfig& config, std::optional<VehicleCodec> codec,
                         std::optional<Route> route)
    : config_(config), codec_(std::move(codec)), route_(std::move(route)), filter_(config.filter) {
  if (config_.origin) {
    set_frame(*config_.origin);
  } else if (route_ && !route_->points.empty()) {
    set_frame(route_->points.front());
  }
}

void PoseSession::set_frame(const GeoPoint& origin) {
  frame_.emplace(origin);
  if (route_) matcher_.emplace(to_enu_polyline(*route_, *frame_), config_.matcher);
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

void PoseSession::on_fix(double t_s, const GnssFix& fix) {
  ++measurements_;
  ++counts_.fixes;
  if (!fix.valid() || !validate(fix.position).ok()) {
    ++counts_.fixes_invalid;
    return;
  }
  if (!frame_) set_frame(GeoPoint{fix.position.lat_deg, fix.position.lon_deg, fix.position.alt_m});
  const glm::dvec3 e = frame_->to_enu(fix.position);
  const double course_rad = Degrees(fix.course_deg).radians().value;
  filter_.set_reversing(gear_ == Gear::reverse || reverse_gpio_);
  (void)filter_.gnss(t_s, {e.x, e.y}, fix.horizontal_sigma_m(config_.uere_m), fix.speed_mps,
                     course_rad);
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
  e.can_age_s = last_can_t_s_ < 0.0 ? -1.0 : e.t_s - last_can_t_s_;
  e.can_fresh = codec_ && last_can_t_s_ >= 0.0 && e.can_age_s <= codec_->profile().signal_timeout_s;
  e.gear = gear_;
  e.reversing = gear_ == Gear::reverse || reverse_gpio_;
  e.night = night_;
  e.view_presses = view_presses_;
  e.route = RouteProgress{};
  e.route.pos_enu = e.pos_enu;
  e.route.yaw_enu_rad = e.yaw_enu_rad;
  if (matcher_ && (st.status == PoseStatus::tracking || st.status == PoseStatus::dead_reckoning))
    e.route = matcher_->update(e.pos_enu, e.yaw_enu_rad, e.speed_mps);
  return e;
}

}  // namespace berann
