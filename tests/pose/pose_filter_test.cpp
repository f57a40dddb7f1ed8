// The filter's defined behaviour, each case driven by injected times (no sleeps).
#include <berann/pose/pose_filter.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <ostream>

namespace berann {
namespace {

constexpr double kPi = std::numbers::pi;
const double kNaN = std::nan("");

// Drives straight east at 10 m/s with CAN at 50 Hz and GNSS at 1 Hz (offset north by
// gnss_offset_m) until t_end; times are exact multiples of 20 ms.
struct Straight {
  PoseFilter f;
  int tick = 0;  // 20 ms ticks done
  double gnss_offset_m = 0.0;
  explicit Straight(const PoseFilterConfig& c = {}) : f(c) {}
  void run(double t_end, bool gnss = true) {
    for (; tick * 0.02 <= t_end + 1e-9; ++tick) {
      const double t = tick * 0.02;
      f.odometry(t, 10.0, 0.1, 0.0, 0.01);
      if (gnss && tick % 50 == 0) (void)f.gnss(t, {10.0 * t, gnss_offset_m}, 2.0, 10.0, kPi / 2.0);
    }
  }
};

TEST(PoseFilter, NoFixYetIsNoFix) {
  PoseFilter f;
  f.odometry(0.0, 5.0, 0.1, 0.0, 0.01);
  f.predict_to(1.0);
  EXPECT_EQ(f.state().status, PoseStatus::no_fix);
}

TEST(PoseFilter, FirstFixGivesPositionThenCourseGivesHeading) {
  PoseFilter f;
  ASSERT_TRUE(f.gnss(0.0, {5.0, 5.0}, 2.0, 0.0, kNaN));
  EXPECT_EQ(f.state().status, PoseStatus::position_only);
  EXPECT_NEAR(f.state().pos_enu.x, 5.0, 1e-9);
  // Moving north-east (course 45 deg clockwise from north = ENU yaw 45 deg).
  ASSERT_TRUE(f.gnss(1.0, {12.0, 12.0}, 2.0, 10.0, kPi / 4.0));
  EXPECT_EQ(f.state().status, PoseStatus::tracking);
  EXPECT_NEAR(f.state().yaw_enu_rad, kPi / 4.0, 1e-9);
}

TEST(PoseFilter, TracksAStraightDrive) {
  Straight s;
  s.run(20.0);
  const FilterState st = s.f.state();
  EXPECT_EQ(st.status, PoseStatus::tracking);
  EXPECT_NEAR(st.pos_enu.x, 200.0, 1.5);
  EXPECT_NEAR(st.pos_enu.y, 0.0, 1.5);
  EXPECT_NEAR(st.yaw_enu_rad, 0.0, 0.02);
  EXPECT_NEAR(st.speed_mps, 10.0, 0.2);
}

TEST(PoseFilter, RejectsA50mMultipathJumpButFollowsARealTurn) {
  Straight s;
  s.run(20.0);
  EXPECT_FALSE(s.f.gnss(20.5, {205.0, 50.0}, 2.0, 10.0, kPi / 2.0));
  EXPECT_EQ(s.f.counts().fixes_gated, 1u);
  EXPECT_NEAR(s.f.state().pos_enu.y, 0.0, 2.0);
  // A real left turn: 90 degrees in 6 s at 10 m/s (R ~ 38 m), CAN yaw rate and GNSS agree.
  const double w = (kPi / 2.0) / 6.0;
  const double r = 10.0 / w;
  const double t0 = 21.0;
  for (double t = t0; t <= t0 + 6.0 + 1e-9; t += 0.02) {
    s.f.odometry(t, 10.0, 0.1, w, 0.01);
    if (std::fabs(t - std::round(t)) < 1e-6) {
      const double a = w * (t - t0);
      const glm::dvec2 p(210.0 + r * std::sin(a), r * (1.0 - std::cos(a)));
      EXPECT_TRUE(s.f.gnss(t, p, 2.0, 10.0, kPi / 2.0 - a)) << "t " << t;
    }
  }
  EXPECT_NEAR(s.f.state().yaw_enu_rad, kPi / 2.0, 0.05);
  EXPECT_EQ(s.f.counts().fixes_gated, 1u);
}

TEST(PoseFilter, DeadReckonsWithGrowingCovarianceThroughAnOutage) {
  Straight s;
  s.run(20.0);
  const double var0 = s.f.state().pos_cov_m2[0][0] + s.f.state().pos_cov_m2[1][1];
  s.run(30.0, /*gnss=*/false);
  const FilterState st = s.f.state();
  EXPECT_EQ(st.status, PoseStatus::dead_reckoning);
  EXPECT_NEAR(st.since_fix_s, 10.0, 0.05);
  EXPECT_GT(st.pos_cov_m2[0][0] + st.pos_cov_m2[1][1], 2.0 * var0);
  EXPECT_NEAR(st.pos_enu.x, 300.0, 3.0);  // CAN odometry carried it
}

TEST(PoseFilter, ACanSignalThatStopsLetsSpeedUncertaintyGrow) {
  Straight s;
  s.run(10.0);
  const double sigma0 = s.f.state().speed_sigma_mps;
  for (int k = 11; k <= 20; ++k) (void)s.f.gnss(k, {10.0 * k, 0.0}, 2.0, 10.0, kPi / 2.0);
  EXPECT_GT(s.f.state().speed_sigma_mps, sigma0);
  EXPECT_EQ(s.f.state().status, PoseStatus::tracking);  // GNSS alone carries on
  EXPECT_NEAR(s.f.state().pos_enu.x, 200.0, 3.0);
}

TEST(PoseFilter, OutOfOrderAndDuplicateMeasurementsAreDroppedAndCounted) {
  Straight s;
  s.run(10.0);
  const FilterState before = s.f.state();
  EXPECT_FALSE(s.f.gnss(9.5, {95.0, 30.0}, 2.0, 10.0, kPi / 2.0));  // older than the filter
  s.f.odometry(9.9, 50.0, 0.1, 1.0, 0.01);
  EXPECT_FALSE(s.f.gnss(10.0, {100.0, 0.0}, 2.0, 10.0, kPi / 2.0));  // the same fix again
  EXPECT_EQ(s.f.counts().out_of_order, 2u);
  EXPECT_EQ(s.f.counts().fixes_duplicate, 1u);
  EXPECT_DOUBLE_EQ(s.f.state().pos_enu.x, before.pos_enu.x);
  EXPECT_DOUBLE_EQ(s.f.state().speed_mps, before.speed_mps);
}

// A stream's first epoch is closed by the next one, after that epoch's CAN frames: with no
// position yet, the fix is taken (at the filter's time, its sigma grown by the 0.18 s driven).
TEST(PoseFilter, AFirstFixBehindTheOdometryIsTakenNotOutOfOrder) {
  PoseFilter f;
  for (int tick = 0; tick <= 9; ++tick) f.odometry(tick * 0.02, 10.0, 0.1, 0.0, 0.01);
  ASSERT_TRUE(f.gnss(0.0, {5.0, 5.0}, 2.0, kNaN, kNaN));
  EXPECT_EQ(f.counts().out_of_order, 0u);
  EXPECT_EQ(f.counts().fixes_used, 1u);
  EXPECT_EQ(f.state().status, PoseStatus::position_only);
  EXPECT_NEAR(f.state().pos_enu.x, 5.0, 1e-9);
  EXPECT_NEAR(std::sqrt(f.state().pos_cov_m2[0][0]), std::hypot(2.0, 10.0 * 0.18), 1e-6);
  // Once there is a position, a fix older than the filter is out of order as before.
  f.odometry(0.5, 10.0, 0.1, 0.0, 0.01);
  EXPECT_FALSE(f.gnss(0.2, {7.0, 5.0}, 2.0, 10.0, kPi / 2.0));
  EXPECT_EQ(f.counts().out_of_order, 1u);
}

TEST(PoseFilter, ClockJumpsReAnchorWithoutLosingThePosition) {
  for (const double jump : {-3600.0, 3600.0}) {
    Straight s;
    s.run(10.0);
    const double t = 10.02 + jump;
    s.f.odometry(t, 10.0, 0.1, 0.0, 0.01);
    EXPECT_EQ(s.f.counts().clock_jumps, 1u) << jump;
    EXPECT_NEAR(s.f.state().pos_enu.x, 100.0, 2.0) << jump;
    EXPECT_GT(s.f.state().pos_cov_m2[0][0], 1000.0) << jump;  // distrusted until the next fix
    EXPECT_TRUE(s.f.gnss(t + 1.0, {110.0, 0.0}, 2.0, 10.0, kPi / 2.0)) << jump;
    EXPECT_LT(s.f.state().pos_cov_m2[0][0], 10.0) << jump;
  }
}

struct AbsurdCase {
  const char* name;
  double speed_mps, yaw_rps;
  glm::dvec2 fix;
  double fix_speed;
};

// What gtest prints for a case (instead of its bytes).
void PrintTo(const AbsurdCase& c, std::ostream* os) {
  *os << c.name;
}

class PoseFilterAbsurd : public ::testing::TestWithParam<AbsurdCase> {};

TEST_P(PoseFilterAbsurd, NaNAndAbsurdValuesAreRejectedAndCounted) {
  const AbsurdCase& c = GetParam();
  Straight s;
  s.run(10.0);
  const FilterState before = s.f.state();
  s.f.odometry(10.03, c.speed_mps, 0.1, c.yaw_rps, 0.01);
  (void)s.f.gnss(10.04, c.fix, 2.0, c.fix_speed, kPi / 2.0);
  EXPECT_GE(s.f.counts().absurd, 1u);
  const FilterState st = s.f.state();
  EXPECT_TRUE(std::isfinite(st.pos_enu.x) && std::isfinite(st.yaw_enu_rad) &&
              std::isfinite(st.speed_mps));
  EXPECT_NEAR(st.speed_mps, before.speed_mps, 0.5);
  EXPECT_NEAR(st.pos_enu.y, 0.0, 2.0);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, PoseFilterAbsurd,
    ::testing::Values(AbsurdCase{"can_speed_900kmh", 250.0, 0.0, {100.4, 0.0}, 10.0},
                      AbsurdCase{"can_nan", kNaN, 50.0, {100.4, 0.0}, 10.0},
                      AbsurdCase{"gnss_speed_900kmh", 10.0, 0.0, {100.4, 0.0}, 250.0},
                      AbsurdCase{"gnss_nan_position", 10.0, 0.0, {kNaN, 0.0}, 10.0}),
    [](const ::testing::TestParamInfo<AbsurdCase>& i) { return std::string(i.param.name); });

TEST(PoseFilter, ReversingFollowsNegativeSpeedAndFlipsTheGnssCourse) {
  PoseFilter f;
  f.set_reversing(true);
  // Backing up westwards while facing east: course over ground 270 deg (west).
  double t = 0.0;
  for (; t <= 10.0 + 1e-9; t += 0.02) {
    f.odometry(t, -3.0, 0.1, 0.0, 0.01);
    if (std::fabs(t - std::round(t)) < 1e-6) (void)f.gnss(t, {-3.0 * t, 0.0}, 1.0, 3.0, 1.5 * kPi);
  }
  const FilterState st = f.state();
  EXPECT_EQ(st.status, PoseStatus::tracking);
  EXPECT_NEAR(st.yaw_enu_rad, 0.0, 0.05);  // still facing east
  EXPECT_NEAR(st.speed_mps, -3.0, 0.2);
  EXPECT_NEAR(st.pos_enu.x, -30.0, 1.5);
}

TEST(PoseFilter, AConsistentStreamOfOutliersReAnchors) {
  Straight s;
  s.run(10.0);
  // The receiver was right all along: a 60 m offset that persists while CAN keeps the
  // filter confident. After 5 s of rejections it re-anchors on the fixes.
  s.gnss_offset_m = 60.0;
  s.run(20.0);
  EXPECT_EQ(s.f.counts().resets, 1u);
  EXPECT_GE(s.f.counts().fixes_gated, 5u);
  EXPECT_NEAR(s.f.state().pos_enu.y, 60.0, 3.0);
}

TEST(PoseFilter, A50mJumpBeforeTheHeadingIsKnownIsGatedUntilTheReceiverInsists) {
  PoseFilter f;
  ASSERT_TRUE(f.gnss(0.0, {0.0, 0.0}, 2.0, 0.0, kNaN));
  ASSERT_TRUE(f.gnss(1.0, {0.5, 0.0}, 2.0, 0.0, kNaN));
  EXPECT_FALSE(f.gnss(2.0, {50.0, 0.0}, 2.0, 0.0, kNaN));  // multipath, standing still
  EXPECT_EQ(f.state().status, PoseStatus::position_only);
  EXPECT_LT(f.state().pos_enu.x, 2.0);
  EXPECT_EQ(f.counts().fixes_gated, 1u);
  EXPECT_EQ(f.counts().fixes_used, 2u);
  EXPECT_TRUE(f.gnss(3.0, {0.4, 0.0}, 2.0, 0.0, kNaN));
  // A receiver that keeps saying 80 m is believed after reset_after_rejected_s (5 s).
  for (int t = 4; t <= 10; ++t) (void)f.gnss(t, {80.0, 0.0}, 2.0, 0.0, kNaN);
  EXPECT_EQ(f.counts().resets, 1u);
  EXPECT_EQ(f.counts().fixes_gated, 1u + 6u);  // t = 4..9 gated, 9 re-anchors, 10 is taken
  EXPECT_NEAR(f.state().pos_enu.x, 80.0, 1.0);
}

}  // namespace
}  // namespace berann
