#include <berann/core/stats.hpp>

#include <algorithm>
#include <cmath>

namespace berann {

double percentile(std::vector<double> samples, double q) {
  if (samples.empty()) return 0.0;
  const double pos = std::clamp(q, 0.0, 100.0) / 100.0 * double(samples.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  // The lo-th and (lo+1)-th smallest in linear time (a 290k-feature scene's median centroid
  // at load): selection, then the smallest of what lies above.
  const auto at = samples.begin() + static_cast<std::ptrdiff_t>(lo);
  std::nth_element(samples.begin(), at, samples.end());
  const double low = *at;
  const double high = lo + 1 < samples.size() ? *std::min_element(at + 1, samples.end()) : low;
  return low + (pos - double(lo)) * (high - low);
}

}  // namespace berann
