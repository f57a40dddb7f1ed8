#include <berann/pose/gnss_lag.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace berann {

void GnssLagEstimator::can_speed(double t_s, double v_mps) {
  if (!config_.enabled) return;
  can_.push(t_s, std::fabs(v_mps), config_.window_s + 2.0 * config_.search_s + 1.0);
}

double GnssLagEstimator::can_accel_mps2() const {
  if (can_.empty()) return std::nan("");
  const double t = can_.back().t_s;
  return can_.slope(t - 0.5, t);
}

void GnssLagEstimator::gnss_speed(double t_s, double v_mps) {
  if (!config_.enabled || !std::isfinite(t_s) || !std::isfinite(v_mps)) return;
  gnss_.push(t_s, v_mps, config_.window_s + config_.search_s);
  if (applied_t_s_ >= 0.0 && t_s > applied_t_s_) {
    const double now = estimate_s_ + drift_ * (t_s - estimate_t_s_);
    const double most = config_.rate_sps * (t_s - applied_t_s_);
    applied_s_ += std::clamp(std::clamp(now, -config_.max_lag_s, config_.max_lag_s) - applied_s_,
                             -most, most);
  }
  applied_t_s_ = t_s;
  if (t_s < next_fit_t_s_ || can_.empty()) return;
  next_fit_t_s_ = t_s + config_.every_s;
  fit(std::fmin(t_s, can_.back().t_s));
}

void GnssLagEstimator::fit(double now_s) {
  // GNSS speeds old enough that every delay searched has CAN speeds at t - delay.
  const double h = config_.step_s;
  const int half = static_cast<int>(std::ceil(config_.search_s / h));
  const double reach = half * h;
  const double lo = std::fmax(now_s - config_.window_s, can_.first_t_s() + reach);
  const double hi = now_s - reach;
  // The CAN speed on a grid of step h from lo - reach: each delay is a whole number of steps.
  const double t0 = lo - reach;
  const int m = static_cast<int>(std::ceil((hi + reach - t0) / h)) + 2;
  if (m < 4) return;
  std::vector<double> can(static_cast<std::size_t>(m));
  for (int j = 0; j < m; ++j) {
    const double v = can_.at(t0 + j * h);
    can[static_cast<std::size_t>(j)] = std::isnan(v) ? can_.back().v_mps : v;
  }
  // Per delay k (d = (k - half) h): sum x y and x x, x the CAN speed at t_i - d.
  const int nd = 2 * half + 1;
  std::vector<double> sxy(static_cast<std::size_t>(nd), 0.0), sxx(sxy);
  double syy = 0.0;
  int n = 0;
  for (const SpeedSeries::Sample& g : gnss_.samples()) {
    if (g.t_s < lo || g.t_s > hi || g.v_mps < config_.min_speed_mps) continue;
    const double x = (g.t_s - t0) / h;
    const int base = static_cast<int>(std::floor(x));
    const double u = x - base;
    for (int k = 0; k < nd; ++k) {
      const int j = base - (k - half);  // t_i - d on the grid
      if (j < 0 || j + 1 >= m) continue;
      const auto js = static_cast<std::size_t>(j);
      const double c = can[js] + u * (can[js + 1] - can[js]);
      sxy[static_cast<std::size_t>(k)] += c * g.v_mps;
      sxx[static_cast<std::size_t>(k)] += c * c;
    }
    syy += g.v_mps * g.v_mps;
    ++n;
  }
  if (n < config_.min_fixes) return;
  // The residual with the best scale: J = syy - sxy^2 / sxx.
  std::vector<double> J(static_cast<std::size_t>(nd));
  for (int k = 0; k < nd; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    J[ks] = sxx[ks] > 1e-9 ? syy - sxy[ks] * sxy[ks] / sxx[ks] : syy;
  }
  const auto best = static_cast<int>(std::min_element(J.begin(), J.end()) - J.begin());
  // What the window tells of the delay: the residual J ~ J_min + (d - d*)^2 sum a^2, a the CAN
  // acceleration at the fixes' times (the speed changes): var(d*) = s^2 / sum a^2 with s^2
  // the residual variance per fix. Steady speed (a ~ 0) tells nothing, wherever J's noise
  // puts its minimum.
  double sa2 = 0.0;
  for (const SpeedSeries::Sample& g : gnss_.samples()) {
    if (g.t_s < lo || g.t_s > hi || g.v_mps < config_.min_speed_mps) continue;
    const auto j = static_cast<std::size_t>(std::floor((g.t_s - t0) / h)) - (best - half);
    if (j < 1 || j + 1 >= can.size()) continue;
    const double a = (can[j + 1] - can[j - 1]) / (2.0 * h);
    sa2 += a * a;
  }
  const auto bs = static_cast<std::size_t>(best);
  const double s2 = std::fmax(J[bs], 0.0) / std::max(n - 2, 1);
  const double sigma = sa2 > 0.0 ? std::sqrt(s2 / sa2) : std::numeric_limits<double>::infinity();
  if (!(sigma <= config_.max_sigma_s)) {
    ++counts_.steady;
    return;
  }
  double d = (best - half) * h;
  if (best > 0 && best < nd - 1) {
    const double curv = J[bs - 1] - 2.0 * J[bs] + J[bs + 1];
    if (curv > 0.0) d += 0.5 * h * (J[bs - 1] - J[bs + 1]) / curv;
  }
  // One window can be fooled (two speed changes that fit at a wrong delay): a fit far from
  // the estimate (0 to begin with: clocks taken as aligned) counts only when the next ones
  // agree with it.
  if (std::fabs(d - estimate_s_) > config_.jump_s) {
    if (pending_n_ > 0 && std::fabs(d - pending_s_) <= config_.jump_s) {
      ++pending_n_;
    } else {
      pending_n_ = 1;
      pending_s_ = d;
    }
    if (pending_n_ < config_.confirm_fits) {
      ++counts_.outliers;
      return;
    }
  }
  pending_n_ = 0;
  if (std::fabs(d) > config_.max_lag_s) {
    ++counts_.out_of_bound;  // confirmed, but beyond what is believed: not applied
    return;
  }
  ++counts_.fits;
  estimate_s_ = d;
  estimate_t_s_ = 0.5 * (lo + hi);
  sigma_s_ = sigma;
  fits_.push(estimate_t_s_, d, config_.drift_window_s);
  drift_ = 0.0;
  if (static_cast<int>(fits_.size()) >= config_.drift_min_fits &&
      estimate_t_s_ - fits_.first_t_s() >= 0.5 * config_.drift_window_s) {
    const double rate = fits_.slope(fits_.first_t_s(), estimate_t_s_);
    if (std::isfinite(rate)) drift_ = std::clamp(rate, -config_.max_drift, config_.max_drift);
  }
  if (std::fabs(d - counted_s_) > config_.change_s) {
    ++counts_.changes;
    counted_s_ = d;
  }
}

}  // namespace berann
