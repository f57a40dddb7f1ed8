/// @file
/// SpeedSeries: a short history of timed speeds (GNSS speed over ground, CAN wheel speed) for
/// the pose session: the trend of the last fixes before a tunnel (least-squares slope), the
/// speed before braking (the maximum over a span), and the value at any time inside the
/// history (linear interpolation) for comparing two clocks. Samples arrive in time order; one
/// older than the last is ignored. It keeps what lies within the span it is trimmed to.
#pragma once

#include <cstddef>
#include <deque>

namespace berann {

class SpeedSeries {
 public:
  struct Sample {
    double t_s = 0.0;
    double v_mps = 0.0;
  };

  /// Appends (t_s, v) and drops what is older than t_s - keep_s.
  void push(double t_s, double v_mps, double keep_s);
  void clear() { samples_.clear(); }
  bool empty() const { return samples_.empty(); }
  std::size_t size() const { return samples_.size(); }
  const Sample& back() const { return samples_.back(); }
  const std::deque<Sample>& samples() const { return samples_; }
  double first_t_s() const { return samples_.front().t_s; }

  /// The least-squares slope (m/s^2) of the samples in [t0, t1]; NaN with fewer than 3 or
  /// no time spread.
  double slope(double t0_s, double t1_s) const;
  /// The largest speed in [t0, t1]; NaN when none.
  double max(double t0_s, double t1_s) const;
  /// The speed at t_s, linear between samples; NaN outside the history.
  double at(double t_s) const;

 private:
  std::deque<Sample> samples_;
};

}  // namespace berann
