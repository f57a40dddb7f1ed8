#include <berann/pose/route_matcher.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <initializer_list>
#include <numbers>
#include <ostream>

#include <glm/geometric.hpp>

namespace berann {
namespace {

constexpr double kPi = std::numbers::pi;

RoutePolyline polyline(std::initializer_list<glm::dvec2> points) {
  RoutePolyline r;
  for (const glm::dvec2 p : points) {
    r.s_m.push_back(r.pos_enu.empty() ? 0.0 : r.s_m.back() + glm::length(p - r.pos_enu.back()));
    r.pos_enu.push_back(p);
  }
  return r;
}

// East 200 m, a left turn, north 200 m, a right turn, east 200 m.
RoutePolyline zigzag() {
  return polyline({{0, 0}, {100, 0}, {200, 0}, {200, 100}, {200, 200}, {300, 200}, {400, 200}});
}

TEST(RouteMatcher, FindsTheTurnsWithTheirDirection) {
  RouteMatcher m(zigzag());
  ASSERT_EQ(m.turns().size(), 2u);
  EXPECT_NEAR(m.turns()[0].s_m, 200.0, 1e-9);
  EXPECT_NEAR(m.turns()[0].angle_rad, kPi / 2.0, 1e-6);  // left
  EXPECT_NEAR(m.turns()[1].s_m, 400.0, 1e-9);
  EXPECT_NEAR(m.turns()[1].angle_rad, -kPi / 2.0, 1e-6);  // right
}

TEST(RouteMatcher, SnapsAndReportsProgress) {
  RouteMatcher m(zigzag());
  const RouteProgress p = m.update({50.0, 4.0}, 0.05, 10.0);
  ASSERT_TRUE(p.matched);
  EXPECT_NEAR(p.pos_enu.x, 50.0, 1e-9);
  EXPECT_NEAR(p.pos_enu.y, 0.0, 1e-9);
  EXPECT_NEAR(p.yaw_enu_rad, 0.0, 1e-9);
  EXPECT_NEAR(p.lateral_m, 4.0, 1e-9);
  EXPECT_NEAR(p.s_m, 50.0, 1e-9);
  EXPECT_NEAR(p.remaining_m, 550.0, 1e-9);
  ASSERT_TRUE(p.has_next_turn);
  EXPECT_NEAR(p.next_turn_m, 150.0, 1e-9);
}

struct MatchCase {
  const char* name;
  glm::dvec2 pos;
  double yaw_enu_rad;
  bool matched;
};

// What gtest prints for a case (instead of its bytes).
void PrintTo(const MatchCase& c, std::ostream* os) {
  *os << c.name;
}

class RouteMatcherEnter : public ::testing::TestWithParam<MatchCase> {};

TEST_P(RouteMatcherEnter, CorridorAndHeadingDecide) {
  RouteMatcher m(zigzag());
  EXPECT_EQ(m.update(GetParam().pos, GetParam().yaw_enu_rad, 10.0).matched, GetParam().matched);
}

INSTANTIATE_TEST_SUITE_P(Cases, RouteMatcherEnter,
                         ::testing::Values(MatchCase{"on_road", {50, 1}, 0.0, true},
                                           MatchCase{"outside_corridor", {50, 20}, 0.0, false},
                                           MatchCase{"wrong_way", {50, 1}, kPi, false},
                                           MatchCase{"crossing", {50, 1}, kPi / 2.0, false},
                                           MatchCase{"second_leg", {201, 150}, kPi / 2.0, true}),
                         [](const ::testing::TestParamInfo<MatchCase>& i) {
                           return std::string(i.param.name);
                         });

TEST(RouteMatcher, HysteresisKeepsTheMatchThroughNoiseWithoutFlicker) {
  RouteMatcher m(zigzag());
  // Lateral wander between 10 and 20 m: outside the enter corridor (12 m) at times, inside
  // the exit corridor (25 m) always. Matched once, it must stay matched.
  ASSERT_TRUE(m.update({10.0, 2.0}, 0.0, 10.0).matched);
  for (int i = 0; i < 18; ++i) {
    const double y = (i % 2) ? 20.0 : 10.0;
    EXPECT_TRUE(m.update({20.0 + 10.0 * i, y}, 0.1, 10.0).matched) << i;
  }
  EXPECT_EQ(m.switches(), 1u);
  EXPECT_FALSE(m.update({190.0, 40.0}, 0.0, 10.0).matched);  // really off the route now
}

TEST(RouteMatcher, DoesNotJumpToAParallelStretchOfTheSameRoute) {
  // Out east along y = 0, back west along y = 15 (a parallel road 15 m away).
  RouteMatcher m(polyline({{0, 0}, {300, 0}, {300, 15}, {0, 15}}));
  ASSERT_TRUE(m.update({10.0, 0.0}, 0.0, 10.0).matched);
  for (double x = 20.0; x < 250.0; x += 10.0) {
    // Drifting towards the other road, but still heading east: stays on the outbound leg.
    const RouteProgress p = m.update({x, 9.0}, 0.0, 10.0);
    EXPECT_TRUE(p.matched);
    EXPECT_NEAR(p.pos_enu.y, 0.0, 1e-9) << x;
    EXPECT_LT(p.s_m, 300.0);
  }
}

TEST(RouteMatcher, StandingStillSkipsTheHeadingTest) {
  RouteMatcher m(zigzag());
  EXPECT_TRUE(m.update({50.0, 1.0}, kPi, 0.0).matched);
}

TEST(RouteMatcher, ANaNPositionIsUnmatchedAndKeepsTheMatch) {
  RouteMatcher m(zigzag());
  ASSERT_TRUE(m.update({50.0, 1.0}, 0.0, 10.0).matched);
  const double nan = std::nan("");
  for (const glm::dvec2 p : {glm::dvec2(nan, 1.0), glm::dvec2(50.0, nan)}) {
    const RouteProgress r = m.update(p, 0.0, 10.0);
    EXPECT_FALSE(r.matched);
    EXPECT_NEAR(r.s_m, 50.0, 1e-9);
  }
  EXPECT_FALSE(m.update({50.0, 1.0}, nan, 10.0).matched);
  const RouteProgress r = m.update({51.0, 1.0}, 0.0, 10.0);
  EXPECT_TRUE(r.matched);
  EXPECT_NEAR(r.s_m, 51.0, 1e-9);
}

TEST(RouteMatcher, UnmatchedSearchTestsOnlyNearbySegmentsOfALongRoute) {
  // 100 km east in 1 m segments: a brute-force search would test 100,000 per update.
  RoutePolyline r;
  for (int i = 0; i <= 100000; ++i) {
    r.pos_enu.push_back({static_cast<double>(i), 0.0});
    r.s_m.push_back(static_cast<double>(i));
  }
  RouteMatcher m(std::move(r));
  for (int i = 0; i < 100; ++i) EXPECT_FALSE(m.update({50000.5, 100.0}, 0.0, 10.0).matched);
  for (int i = 0; i < 100; ++i)
    EXPECT_FALSE(m.update({60000.5, 5.0}, kPi, 10.0).matched);  // wrong way
  EXPECT_LT(m.segments_tested(), 200u * 100u);  // about 50 per call next to the route, 0 away
  const RouteProgress p = m.update({73000.5, 3.0}, 0.0, 10.0);
  ASSERT_TRUE(p.matched);
  EXPECT_NEAR(p.s_m, 73000.5, 1e-6);
  EXPECT_NEAR(p.lateral_m, 3.0, 1e-6);
}

}  // namespace
}  // namespace berann
