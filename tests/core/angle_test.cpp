#include <berann/core/angle.hpp>

#include <gtest/gtest.h>

#include <numbers>

namespace berann {
namespace {

using namespace berann::literals;
constexpr double kPi = std::numbers::pi;

TEST(Angle, ArithmeticStaysInItsUnit) {
  static_assert((30.0_deg + 15_deg).value == 45.0);
  static_assert((90_deg - 30_deg) * 0.5 == 30_deg);
  static_assert(2.0 * 10_deg == 20_deg);
  static_assert(-(10_deg) == Degrees(-10.0));
  static_assert(60_deg / 2.0 == 30_deg);
  static_assert(60_deg / 30_deg == 2.0);
  static_assert(10_deg < 20_deg && 20_deg >= 20_deg);
  Degrees a = 10_deg;
  a += 5_deg;
  a -= 1_deg;
  EXPECT_EQ(a, 14_deg);
  Radians r = 0.5_rad;
  r += Radians(0.25);
  EXPECT_DOUBLE_EQ(r.value, 0.75);
}

TEST(Angle, ConvertsOnlyExplicitly) {
  EXPECT_DOUBLE_EQ((180_deg).radians().value, kPi);
  EXPECT_DOUBLE_EQ(Radians(kPi / 2.0).degrees().value, 90.0);
  EXPECT_DOUBLE_EQ((37.5_deg).radians().degrees().value, 37.5);
}

struct WrapCase {
  double in, out;
};

TEST(Angle, WrapPiBringsAnglesIntoMinusPiPi) {
  const WrapCase cases[] = {{0.0, 0.0},
                            {kPi / 2, kPi / 2},
                            {3 * kPi / 2, -kPi / 2},
                            {-3 * kPi / 2, kPi / 2},
                            {7 * kPi, kPi},
                            {1e6, std::remainder(1e6, 2 * kPi)}};
  for (const WrapCase& c : cases) {
    EXPECT_NEAR(std::fabs(wrap_pi(c.in)), std::fabs(c.out), 1e-9) << c.in;
    EXPECT_LE(std::fabs(wrap_pi(c.in)), kPi + 1e-12) << c.in;
  }
}

struct HeadingCase {
  const char* direction;
  double compass_deg;  // clockwise from north
  double yaw_enu_deg;  // counter-clockwise from east
};

TEST(Angle, CompassAndEnuYawConvertInOnePlace) {
  const HeadingCase cases[] = {
      {"north", 0, 90}, {"east", 90, 0}, {"south", 180, -90}, {"west", 270, -180}, {"NE", 45, 45}};
  for (const HeadingCase& c : cases) {
    const double yaw = yaw_enu_from_compass(Degrees(c.compass_deg).radians().value);
    EXPECT_NEAR(wrap_pi(yaw - Degrees(c.yaw_enu_deg).radians().value), 0.0, 1e-12) << c.direction;
    EXPECT_NEAR(compass_from_yaw_enu(yaw), Degrees(c.compass_deg).radians().value, 1e-12)
        << c.direction;
  }
}

}  // namespace
}  // namespace berann
