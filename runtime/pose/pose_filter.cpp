#include <berann/pose/pose_filter.hpp>

#include <berann/core/angle.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace berann {

namespace {

constexpr int X = 0, Y = 1, PSI = 2, V = 3, W = 4;
constexpr double kMaxStep_s = 0.05;

bool finite(double v) {
  return std::isfinite(v);
}

}  // namespace

const char* to_string(PoseStatus s) {
  switch (s) {
    case PoseStatus::no_fix:
      return "no_fix";
    case PoseStatus::position_only:
      return "position_only";
    case PoseStatus::tracking:
      return "tracking";
    case PoseStatus::dead_reckoning:
      return "dead_reckoning";
  }
  return "?";
}

PoseFilter::PoseFilter(const PoseFilterConfig& config) : config_(config) {
  for (int i = 0; i < 5; ++i) P_[i][i] = 1e6;
  P_[V][V] = 100.0;
  P_[W][W] = 1.0;
}

PoseFilter::Time PoseFilter::advance(double t_s) {
  if (!have_time_) {
    have_time_ = true;
    t_s_ = t_s;
    return Time::ok;
  }
  const double dt = t_s - t_s_;
  if (dt < 0.0 && -dt <= config_.out_of_order_tolerance_s) {
    ++counts_.out_of_order;
    return Time::drop;
  }
  if (dt < 0.0 || dt > config_.clock_jump_s) {
    // The clock jumped: keep the state, distrust it, and carry on from the new time.
    ++counts_.clock_jumps;
    t_s_ = t_s;
    P_[X][X] += 1e4;
    P_[Y][Y] += 1e4;
    P_[PSI][PSI] += 0.1;
    P_[V][V] += 4.0;
    P_[W][W] += 0.05;
    last_fix_t_s_ = -1e300;
    return Time::jumped;
  }
  predict(dt);
  t_s_ = t_s;
  return Time::ok;
}

void PoseFilter::predict(double dt) {
  const bool no_odometry = !odometry_fresh();
  double t = t_s_;
  while (dt > 1e-9) {
    const double h = std::fmin(dt, kMaxStep_s);
    dt -= h;
    t += h;
    // Unobserved (no odometry lately), yaw rate relaxes to zero: a Gauss-Markov process, so a
    // GNSS-only filter does not spiral through an outage on the last turn's yaw rate.
    if (no_odometry) x_[W] *= std::exp(-h / config_.yaw_rate_tau_s);
    // A GNSS-only outage: the speed decays (the car turns somewhere we do not know of), the
    // speed it may still have stays in its variance, and the position diffuses as a car that
    // keeps its direction for dr_speed_tau_s at a time (per axis v^2 tau per second).
    double speed_decay = 1.0;
    double diffusion_m2ps = 0.0;
    if (no_odometry && status_ == PoseStatus::tracking &&
        t - last_accepted_fix_t_s_ > config_.outage_s) {
      if (dr_speed_mps_ < 0.0) dr_speed_mps_ = std::fabs(x_[V]);
      speed_decay = std::exp(-h / config_.dr_speed_tau_s);
      x_[V] *= speed_decay;
      const double gap = dr_speed_mps_ - std::fabs(x_[V]);
      P_[V][V] = std::fmax(P_[V][V], gap * gap);
      diffusion_m2ps = dr_speed_mps_ * dr_speed_mps_ * config_.dr_speed_tau_s;
    }
    const double v = x_[V];
    // Process noise on the odometry states in every mode.
    P_[V][V] += config_.accel_sigma_mps2 * config_.accel_sigma_mps2 * h;
    P_[W][W] += config_.yaw_accel_sigma_rps2 * config_.yaw_accel_sigma_rps2 * h;
    if (status_ == PoseStatus::no_fix) continue;
    if (status_ == PoseStatus::position_only) {
      // Heading unknown: the position stays, its sigma grows by the distance driven.
      const double s = std::sqrt(P_[X][X]) + std::fabs(v) * h;
      P_[X][X] = P_[Y][Y] = s * s;
      P_[X][Y] = P_[Y][X] = 0.0;
      continue;
    }
    const double psi_m = x_[PSI] + 0.5 * x_[W] * h;
    const double c = std::cos(psi_m);
    const double sn = std::sin(psi_m);
    x_[X] += v * c * h;
    x_[Y] += v * sn * h;
    x_[PSI] = wrap_pi(x_[PSI] + x_[W] * h);
    // F = I + the Jacobian of the midpoint motion model.
    double F[5][5] = {};
    for (int i = 0; i < 5; ++i) F[i][i] = 1.0;
    F[X][PSI] = -v * sn * h;
    F[X][V] = c * h;
    F[X][W] = -v * sn * h * h * 0.5;
    F[Y][PSI] = v * c * h;
    F[Y][V] = sn * h;
    F[Y][W] = v * c * h * h * 0.5;
    F[PSI][W] = h;
    F[V][V] = speed_decay;
    Mat FP{};
    for (int i = 0; i < 5; ++i)
      for (int j = 0; j < 5; ++j) {
        double s = 0.0;
        for (int k = 0; k < 5; ++k) s += F[i][k] * P_[k][j];
        FP[i][j] = s;
      }
    for (int i = 0; i < 5; ++i)
      for (int j = 0; j < 5; ++j) {
        double s = 0.0;
        for (int k = 0; k < 5; ++k) s += FP[i][k] * F[j][k];
        P_[i][j] = s;
      }
    P_[X][X] += (config_.pos_sigma_mps * config_.pos_sigma_mps + diffusion_m2ps) * h;
    P_[Y][Y] += (config_.pos_sigma_mps * config_.pos_sigma_mps + diffusion_m2ps) * h;
    P_[PSI][PSI] += config_.heading_sigma_rps * config_.heading_sigma_rps * h;
  }
}

bool PoseFilter::update(const double* y, const double (*H)[5], const double* R, int m,
                        double gate) {
  // S = H P H^T + R (m <= 2), K = P H^T S^-1.
  double PHt[5][2] = {};
  for (int i = 0; i < 5; ++i)
    for (int r = 0; r < m; ++r) {
      double s = 0.0;
      for (int k = 0; k < 5; ++k) s += P_[i][k] * H[r][k];
      PHt[i][r] = s;
    }
  double S[2][2] = {};
  for (int r = 0; r < m; ++r)
    for (int c = 0; c < m; ++c) {
      double s = R[r * m + c];
      for (int k = 0; k < 5; ++k) s += H[r][k] * PHt[k][c];
      S[r][c] = s;
    }
  double Si[2][2] = {};
  if (m == 1) {
    if (!(S[0][0] > 0.0)) return false;
    Si[0][0] = 1.0 / S[0][0];
  } else {
    const double det = S[0][0] * S[1][1] - S[0][1] * S[1][0];
    if (!(det > 0.0)) return false;
    Si[0][0] = S[1][1] / det;
    Si[1][1] = S[0][0] / det;
    Si[0][1] = -S[0][1] / det;
    Si[1][0] = -S[1][0] / det;
  }
  if (gate > 0.0) {
    double nis = 0.0;
    for (int r = 0; r < m; ++r)
      for (int c = 0; c < m; ++c) nis += y[r] * Si[r][c] * y[c];
    if (!(nis <= gate)) return false;
  }
  double K[5][2] = {};
  for (int i = 0; i < 5; ++i)
    for (int c = 0; c < m; ++c) {
      double s = 0.0;
      for (int r = 0; r < m; ++r) s += PHt[i][r] * Si[r][c];
      K[i][c] = s;
    }
  for (int i = 0; i < 5; ++i)
    for (int c = 0; c < m; ++c) x_[i] += K[i][c] * y[c];
  x_[PSI] = wrap_pi(x_[PSI]);
  // P = P - K (H P) ; H P = PHt^T.
  Mat Pn = P_;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) {
      double s = 0.0;
      for (int c = 0; c < m; ++c) s += K[i][c] * PHt[j][c];
      Pn[i][j] -= s;
    }
  for (int i = 0; i < 5; ++i)
    for (int j = i; j < 5; ++j) P_[i][j] = P_[j][i] = 0.5 * (Pn[i][j] + Pn[j][i]);
  for (int i = 0; i < 5; ++i) P_[i][i] = std::fmax(P_[i][i], 1e-9);
  return true;
}

void PoseFilter::init_position(double t_s, glm::dvec2 pos, double sigma_m) {
  x_[X] = pos.x;
  x_[Y] = pos.y;
  for (int i = 0; i < 5; ++i) {
    P_[X][i] = P_[i][X] = 0.0;
    P_[Y][i] = P_[i][Y] = 0.0;
  }
  P_[X][X] = P_[Y][Y] = sigma_m * sigma_m;
  last_accepted_fix_t_s_ = t_s;
  first_rejected_t_s_ = -1.0;
  dr_speed_mps_ = -1.0;
}

void PoseFilter::learn_sigma_scale(const double* y, double r) {
  // The normalised innovation squared of a consistent receiver is chi-square with 2 dof (mean
  // 2); its log-mean is below log 2, so the scale rests at 1. A receiver that claims a sigma
  // far smaller than its noise pushes it up until the innovations fit. Capped at the gate, so
  // one multipath jump moves it by a few percent only.
  const double a = P_[X][X] + r, b = P_[X][Y], d = P_[Y][Y] + r;
  const double det = a * d - b * b;
  if (!(det > 0.0)) return;
  const double nis = (d * y[0] * y[0] - 2.0 * b * y[0] * y[1] + a * y[1] * y[1]) / det;
  const double capped = std::clamp(nis, 1e-3, config_.gate_chi2);
  sigma_scale_ = std::clamp(sigma_scale_ * std::pow(0.5 * capped, config_.sigma_scale_rate), 1.0,
                            config_.max_sigma_scale);
}

bool PoseFilter::gated_long_enough(double t_s) {
  ++counts_.fixes_gated;
  if (first_rejected_t_s_ < 0.0) first_rejected_t_s_ = t_s;
  if (t_s - first_rejected_t_s_ < config_.reset_after_rejected_s ||
      t_s - last_accepted_fix_t_s_ < config_.reset_after_rejected_s)
    return false;
  // A consistent stream of "outliers" means the filter, not the receiver, is wrong.
  ++counts_.resets;
  return true;
}

bool PoseFilter::gnss(double t_s, glm::dvec2 pos, double sigma_m, double speed_mps,
                      double course_rad) {
  if (!finite(t_s) || !finite(pos.x) || !finite(pos.y)) {
    ++counts_.absurd;
    return false;
  }
  if (t_s == last_fix_t_s_) {
    ++counts_.fixes_duplicate;
    return false;
  }
  // The first fix can be a little behind the odometry: a stream's first epoch is closed by the
  // next one (GnssFixAssembler learns then which sentence ends an epoch), after that epoch's
  // CAN frames. With no position yet there is nothing for it to be out of order with: it is
  // taken at the filter's time, its sigma grown by the distance driven since.
  double late_m = 0.0;
  if (status_ == PoseStatus::no_fix && have_time_ && t_s < t_s_ &&
      t_s_ - t_s <= config_.out_of_order_tolerance_s) {
    late_m = std::fabs(x_[V]) * (t_s_ - t_s);
    t_s = t_s_;
  }
  if (advance(t_s) == Time::drop) return false;
  last_fix_t_s_ = t_s;
  if (!finite(sigma_m) || sigma_m <= 0.0) {
    ++counts_.sigma_fallback;
    sigma_m = config_.fallback_sigma_m;
  } else if (sigma_m > config_.max_sigma_m) {
    ++counts_.sigma_absurd;  // a fix that says it may be anywhere tells nothing
    return false;
  }
  sigma_m = std::fmax(std::hypot(sigma_m, late_m), config_.min_sigma_m);
  if (sigma_scale_ > 4.0) ++counts_.sigma_inflated;
  sigma_m *= std::sqrt(sigma_scale_);
  if (finite(speed_mps) && (speed_mps < 0.0 || speed_mps > config_.max_speed_mps)) {
    ++counts_.absurd;
    speed_mps = std::nan("");  // the position may still be good; the speed is not
  }
  const bool moving =
      finite(speed_mps) && speed_mps >= config_.course_min_speed_mps && finite(course_rad);
  // GNSS course is clockwise from north; ENU yaw is counter-clockwise from east.
  double course_yaw = yaw_enu_from_compass(course_rad);
  if (reversing_) course_yaw += std::numbers::pi;
  course_yaw = wrap_pi(course_yaw);

  if (status_ == PoseStatus::no_fix) {
    init_position(t_s, pos, sigma_m);
    status_ = PoseStatus::position_only;
    if (!moving) {
      ++counts_.fixes_used;
      return true;
    }
    // Moving: the same fix gives the heading below, counted once there.
  }
  if (status_ == PoseStatus::position_only) {
    const double R[4] = {sigma_m * sigma_m, 0.0, 0.0, sigma_m * sigma_m};
    const double H[2][5] = {{1, 0, 0, 0, 0}, {0, 1, 0, 0, 0}};
    const double y[2] = {pos.x - x_[X], pos.y - x_[Y]};
    learn_sigma_scale(y, sigma_m * sigma_m);
    if (!update(y, H, R, 2, config_.gate_chi2)) {
      // No heading yet, but a jump is still an outlier until the receiver insists on it.
      if (!gated_long_enough(t_s)) return false;
      init_position(t_s, pos, sigma_m);
    }
    last_accepted_fix_t_s_ = t_s;
    first_rejected_t_s_ = -1.0;
    if (moving) {
      x_[PSI] = course_yaw;
      for (int i = 0; i < 5; ++i) P_[PSI][i] = P_[i][PSI] = 0.0;
      P_[PSI][PSI] = 0.1 * 0.1;
      if (std::fabs(x_[V]) < 0.5) x_[V] = reversing_ ? -speed_mps : speed_mps;
      status_ = PoseStatus::tracking;
    }
    ++counts_.fixes_used;
    return true;
  }
  // Full state: gate the position innovation.
  const double R[4] = {sigma_m * sigma_m, 0.0, 0.0, sigma_m * sigma_m};
  const double H[2][5] = {{1, 0, 0, 0, 0}, {0, 1, 0, 0, 0}};
  const double y[2] = {pos.x - x_[X], pos.y - x_[Y]};
  learn_sigma_scale(y, sigma_m * sigma_m);
  if (!update(y, H, R, 2, config_.gate_chi2)) {
    if (gated_long_enough(t_s)) {
      init_position(t_s, pos, sigma_m);
      P_[PSI][PSI] += 0.25;
    }
    return false;
  }
  last_accepted_fix_t_s_ = t_s;
  first_rejected_t_s_ = -1.0;
  dr_speed_mps_ = -1.0;
  ++counts_.fixes_used;
  if (finite(speed_mps) && (!config_.use_can || moving)) {
    const double Hv[1][5] = {{0, 0, 0, 1, 0}};
    const double Rv[1] = {0.5 * 0.5};
    const double yv[1] = {(reversing_ ? -speed_mps : speed_mps) - x_[V]};
    (void)update(yv, Hv, Rv, 1, 16.0);
  }
  if (moving) {
    // Course over ground is the direction of the Doppler velocity: its sigma is the velocity's
    // across the track over the speed (sigma_vel / speed), with a small floor.
    const double sigma_course =
        config_.course_floor_sigma_rad + config_.gnss_velocity_sigma_mps / speed_mps;
    const double Hc[1][5] = {{0, 0, 1, 0, 0}};
    const double Rc[1] = {sigma_course * sigma_course};
    const double yc[1] = {wrap_pi(course_yaw - x_[PSI])};
    (void)update(yc, Hc, Rc, 1, 16.0);
  }
  return true;
}

void PoseFilter::odometry(double t_s, double speed_mps, double speed_sigma, double yaw_rate_rps,
                          double yaw_sigma) {
  if (!config_.use_can) return;
  if (!finite(t_s)) {
    ++counts_.absurd;
    return;
  }
  const bool speed_ok = finite(speed_mps) && std::fabs(speed_mps) <= config_.max_speed_mps;
  const bool yaw_ok = finite(yaw_rate_rps) && std::fabs(yaw_rate_rps) <= config_.max_yaw_rate_rps;
  if ((!std::isnan(speed_mps) && !speed_ok) || (!std::isnan(yaw_rate_rps) && !yaw_ok))
    ++counts_.absurd;
  if (!speed_ok && !yaw_ok) return;
  if (advance(t_s) == Time::drop) return;
  if (speed_ok) {
    const double H[1][5] = {{0, 0, 0, 1, 0}};
    const double R[1] = {speed_sigma * speed_sigma};
    const double y[1] = {speed_mps - x_[V]};
    (void)update(y, H, R, 1, 0.0);
  }
  if (yaw_ok) {
    const double H[1][5] = {{0, 0, 0, 0, 1}};
    const double R[1] = {yaw_sigma * yaw_sigma};
    const double y[1] = {yaw_rate_rps - x_[W]};
    (void)update(y, H, R, 1, 0.0);
  }
  last_odometry_t_s_ = t_s;
  dr_speed_mps_ = -1.0;
  ++counts_.odometry_used;
}

void PoseFilter::constrain(double t_s, glm::dvec2 pos, const glm::dmat2& cov, double yaw,
                           double yaw_sigma) {
  if (status_ != PoseStatus::tracking || !finite(t_s) || !finite(pos.x) || !finite(pos.y) ||
      !finite(yaw))
    return;
  predict_to(t_s);
  const double R[4] = {cov[0][0], cov[1][0], cov[0][1], cov[1][1]};
  const double H[2][5] = {{1, 0, 0, 0, 0}, {0, 1, 0, 0, 0}};
  const double y[2] = {pos.x - x_[X], pos.y - x_[Y]};
  if (!update(y, H, R, 2, 0.0)) return;
  const double Hc[1][5] = {{0, 0, 1, 0, 0}};
  const double Rc[1] = {yaw_sigma * yaw_sigma};
  const double yc[1] = {wrap_pi(yaw - x_[PSI])};
  (void)update(yc, Hc, Rc, 1, 0.0);
  ++counts_.constraints;
}

void PoseFilter::predict_to(double t_s) {
  if (!finite(t_s) || !have_time_ || t_s <= t_s_ || t_s - t_s_ > config_.clock_jump_s) return;
  predict(t_s - t_s_);
  t_s_ = t_s;
}

FilterState PoseFilter::state() const {
  FilterState s;
  s.t_s = t_s_;
  s.status = status_;
  s.since_fix_s = status_ == PoseStatus::no_fix ? 0.0 : t_s_ - last_accepted_fix_t_s_;
  if (status_ == PoseStatus::tracking && s.since_fix_s > config_.outage_s)
    s.status = PoseStatus::dead_reckoning;
  s.pos_enu = {x_[X], x_[Y]};
  s.yaw_enu_rad = x_[PSI];
  s.speed_mps = x_[V];
  s.yaw_rate_rps = x_[W];
  s.pos_cov_m2 = glm::dmat2(P_[X][X], P_[Y][X], P_[X][Y], P_[Y][Y]);
  s.heading_sigma_rad = std::sqrt(P_[PSI][PSI]);
  s.speed_sigma_mps = std::sqrt(P_[V][V]);
  s.gnss_sigma_scale = std::sqrt(sigma_scale_);
  return s;
}

}  // namespace berann
