#include <berann/pose/speed_series.hpp>

#include <algorithm>
#include <cmath>

namespace berann {

void SpeedSeries::push(double t_s, double v_mps, double keep_s) {
  if (!std::isfinite(t_s) || !std::isfinite(v_mps)) return;
  if (!samples_.empty() && t_s <= samples_.back().t_s) return;
  samples_.push_back({t_s, v_mps});
  while (samples_.size() > 2 && samples_.front().t_s < t_s - keep_s) samples_.pop_front();
}

double SpeedSeries::slope(double t0_s, double t1_s) const {
  double n = 0.0, st = 0.0, sv = 0.0;
  for (const Sample& s : samples_)
    if (s.t_s >= t0_s && s.t_s <= t1_s) {
      n += 1.0;
      st += s.t_s;
      sv += s.v_mps;
    }
  if (n < 3.0) return std::nan("");
  const double tm = st / n, vm = sv / n;
  double stt = 0.0, stv = 0.0;
  for (const Sample& s : samples_)
    if (s.t_s >= t0_s && s.t_s <= t1_s) {
      stt += (s.t_s - tm) * (s.t_s - tm);
      stv += (s.t_s - tm) * (s.v_mps - vm);
    }
  return stt > 1e-9 ? stv / stt : std::nan("");
}

double SpeedSeries::max(double t0_s, double t1_s) const {
  double m = std::nan("");
  for (const Sample& s : samples_)
    if (s.t_s >= t0_s && s.t_s <= t1_s && !(s.v_mps <= m)) m = s.v_mps;
  return m;
}

double SpeedSeries::at(double t_s) const {
  if (samples_.empty() || !(t_s >= samples_.front().t_s) || !(t_s <= samples_.back().t_s))
    return std::nan("");
  const auto it = std::lower_bound(samples_.begin(), samples_.end(), t_s,
                                   [](const Sample& s, double t) { return s.t_s < t; });
  if (it == samples_.begin()) return it->v_mps;
  const Sample& b = *it;
  const Sample& a = *(it - 1);
  const double u = (t_s - a.t_s) / (b.t_s - a.t_s);
  return a.v_mps + u * (b.v_mps - a.v_mps);
}

}  // namespace berann
