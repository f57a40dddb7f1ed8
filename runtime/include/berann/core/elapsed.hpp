/// @file
/// Wall time of a step, in milliseconds, on the steady clock: the frame statistics and the
/// benchmarks time their steps with it.
#pragma once

#include <chrono>

namespace berann {

using SteadyClock = std::chrono::steady_clock;

/// Milliseconds from `t0` to now.
inline double ms_since(SteadyClock::time_point t0) {
  return std::chrono::duration<double, std::milli>(SteadyClock::now() - t0).count();
}

}  // namespace berann
