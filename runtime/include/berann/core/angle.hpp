/// @file
/// Angles: Degrees and Radians are distinct types that convert only explicitly (.radians(),
/// .degrees()), with the arithmetic a reader expects (sum, difference, scaling, ratio,
/// comparison) and literals (30.0_deg, 0.5_rad in berann::literals). Also the one wrap_pi and
/// the one conversion between the two heading conventions:
///   - yaw_enu_rad: counter-clockwise from east (+x), forward = (cos, sin) — the pose filter's;
///   - compass_rad / bearing_deg: clockwise from north (+y) — the camera's, NMEA course, GPX.
/// Nothing else converts between them.
#pragma once

#include <cmath>
#include <compare>
#include <numbers>

namespace berann {

namespace detail {
/// Shared arithmetic of an angle unit; Unit is the derived type (CRTP).
template <typename Unit>
struct AngleOps {
  friend constexpr Unit operator+(Unit a, Unit b) { return Unit(a.value + b.value); }
  friend constexpr Unit operator-(Unit a, Unit b) { return Unit(a.value - b.value); }
  friend constexpr Unit operator-(Unit a) { return Unit(-a.value); }
  friend constexpr Unit operator*(Unit a, double k) { return Unit(a.value * k); }
  friend constexpr Unit operator*(double k, Unit a) { return Unit(a.value * k); }
  friend constexpr Unit operator/(Unit a, double k) { return Unit(a.value / k); }
  friend constexpr double operator/(Unit a, Unit b) { return a.value / b.value; }
  friend constexpr Unit& operator+=(Unit& a, Unit b) { return a = a + b; }
  friend constexpr Unit& operator-=(Unit& a, Unit b) { return a = a - b; }
  friend constexpr bool operator==(Unit a, Unit b) { return a.value == b.value; }
  friend constexpr auto operator<=>(Unit a, Unit b) { return a.value <=> b.value; }
};
}  // namespace detail

struct Radians;

struct Degrees : detail::AngleOps<Degrees> {
  double value = 0.0;
  constexpr explicit Degrees(double v = 0.0) : value(v) {}
  constexpr Radians radians() const;
};

struct Radians : detail::AngleOps<Radians> {
  double value = 0.0;
  constexpr explicit Radians(double v = 0.0) : value(v) {}
  constexpr Degrees degrees() const { return Degrees(value * 180.0 / std::numbers::pi); }
};

constexpr Radians Degrees::radians() const {
  return Radians(value * std::numbers::pi / 180.0);
}

namespace literals {
constexpr Degrees operator""_deg(long double v) {
  return Degrees(static_cast<double>(v));
}
constexpr Degrees operator""_deg(unsigned long long v) {
  return Degrees(static_cast<double>(v));
}
constexpr Radians operator""_rad(long double v) {
  return Radians(static_cast<double>(v));
}
}  // namespace literals

/// An angle in radians brought into [-pi, pi], for heading differences.
inline double wrap_pi(double a_rad) {
  return std::remainder(a_rad, 2.0 * std::numbers::pi);
}

/// The two heading conventions (see the top of this file). The formula is its own inverse;
/// the two names say which way a call site converts.
constexpr double compass_from_yaw_enu(double yaw_enu_rad) {
  return std::numbers::pi / 2.0 - yaw_enu_rad;
}
constexpr double yaw_enu_from_compass(double compass_rad) {
  return std::numbers::pi / 2.0 - compass_rad;
}

}  // namespace berann
