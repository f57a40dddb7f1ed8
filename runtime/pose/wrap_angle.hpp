// wrap_pi: an angle in radians brought into [-pi, pi], for heading differences. The one copy
// the filter, the route matcher and the simulator share. Nothing else.
#pragma once

#include <cmath>
#include <numbers>

namespace berann {

inline double wrap_pi(double a_rad) {
  return std::remainder(a_rad, 2.0 * std::numbers::pi);
}

}  // namespace berann
