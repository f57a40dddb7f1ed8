// Degrees and Radians: distinct types that convert only explicitly.
#pragma once

#include <numbers>

namespace berann {

struct Radians;

struct Degrees {
  double value = 0.0;
  constexpr explicit Degrees(double v = 0.0) : value(v) {}
  constexpr Radians radians() const;
};

struct Radians {
  double value = 0.0;
  constexpr explicit Radians(double v = 0.0) : value(v) {}
  constexpr Degrees degrees() const { return Degrees(value * 180.0 / std::numbers::pi); }
};

constexpr Radians Degrees::radians() const {
  return Radians(value * std::numbers::pi / 180.0);
}

}  // namespace berann
