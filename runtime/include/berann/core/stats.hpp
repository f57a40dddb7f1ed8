/// @file
/// Summary statistics of timing samples (median, percentiles) for frame logs and benchmarks.
#pragma once

#include <vector>

namespace berann {

/// Linear-interpolated percentile q in [0, 100] of the samples (copied and sorted); 0 if empty.
double percentile(std::vector<double> samples, double q);
inline double median(const std::vector<double>& samples) {
  return percentile(samples, 50.0);
}

}  // namespace berann
