/// @file
/// GnssLagEstimator: how far the GNSS clock runs behind the CAN clock (positive: a fix stamped
/// t describes the car at t - lag), from speed. Over a sliding window it fits the delay that
/// best lines the GNSS speed over ground up with the CAN wheel speed history (least squares
/// over a grid of delays with a free scale, so a wheel-radius error does not read as a delay,
/// refined by a parabola). Only speed changes carry the delay: a window whose fit is less
/// certain than max_sigma_s (steady speed, standing still) leaves the estimate where it was.
/// Between fits the estimate moves on at the drift rate the recent fits show. A best delay beyond
/// max_lag_s is not taken, nor a fit that jumps far from the estimate until confirm_fits in a row
/// agree with it. The lag it reports (what the session applies to the fixes) follows the estimate
/// at no more than rate_sps. Everything is counted. Without CAN speeds it reports 0.
#pragma once

#include <cstdint>

#include <berann/pose/speed_series.hpp>

namespace berann {

struct GnssLagConfig {
  bool enabled = true;
  double window_s = 20.0;      ///< GNSS speeds compared over this
  double max_lag_s = 2.0;      ///< a best delay beyond +-this is not taken
  double search_s = 3.0;       ///< delays searched (beyond max_lag_s: out of bound)
  double step_s = 0.1;         ///< their grid (refined by a parabola)
  double every_s = 1.0;        ///< a fit this often
  double max_sigma_s = 0.02;   ///< a fit less certain than this is not taken
  double rate_sps = 0.1;       ///< the applied lag moves at most this fast (s per s)
  double change_s = 0.1;       ///< the estimate moving further than this is counted
  double jump_s = 0.25;        ///< a fit further than this from the estimate waits for
  int confirm_fits = 3;        ///< this many in a row that agree
  int min_fixes = 10;          ///< in the window
  double min_speed_mps = 1.0;  ///< slower fixes are left out (standing, the receiver's speed
                               ///< is noise clipped at 0)
  /// Clocks drift: the fits of the last drift_window_s (at least drift_min_fits over half of
  /// it) give the drift rate (bounded by max_drift), and the estimate moves on by it between
  /// fits (a long steady stretch, and the window's centre seconds behind now).
  double drift_window_s = 90.0;
  int drift_min_fits = 5;
  double max_drift = 0.01;  ///< s per s
};

struct GnssLagCounts {
  std::uint64_t fits = 0;          ///< windows whose delay was taken
  std::uint64_t steady = 0;        ///< windows without the speed changes to tell: held
  std::uint64_t out_of_bound = 0;  ///< confirmed delays beyond max_lag_s: not taken
  std::uint64_t outliers = 0;      ///< fits far from the estimate, not (yet) confirmed
  std::uint64_t changes = 0;       ///< the estimate moved by more than change_s since counted
};

class GnssLagEstimator {
 public:
  explicit GnssLagEstimator(const GnssLagConfig& config = {}) : config_(config) {}

  /// Unsigned speeds, each stream in time order.
  void can_speed(double t_s, double v_mps);
  void gnss_speed(double t_s, double v_mps);

  double lag_s() const { return applied_s_; }        // what to apply to the fixes
  double estimate_s() const { return estimate_s_; }  // the last fit taken, at its centre
  double drift() const { return drift_; }            // its rate of change (s per s)
  double sigma_s() const { return sigma_s_; }        // its uncertainty
  /// The CAN acceleration over the last half second (NaN without CAN speeds).
  double can_accel_mps2() const;
  const GnssLagCounts& counts() const { return counts_; }

 private:
  void fit(double now_s);

  GnssLagConfig config_;
  SpeedSeries can_;
  SpeedSeries gnss_;
  double estimate_s_ = 0.0;
  double estimate_t_s_ = 0.0;  ///< the centre of the window it was fitted over
  double drift_ = 0.0;
  SpeedSeries fits_;  ///< (window centre, lag) of the fits taken: the drift
  double sigma_s_ = 0.0;
  double counted_s_ = 0.0;  ///< the estimate when a change was last counted
  double applied_s_ = 0.0;
  double applied_t_s_ = -1.0;
  double next_fit_t_s_ = -1e300;
  double pending_s_ = 0.0;  ///< a far fit waiting for confirmation
  int pending_n_ = 0;
  GnssLagCounts counts_;
};

}  // namespace berann
