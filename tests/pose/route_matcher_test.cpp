#include <berann/pose/route_matcher.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <initializer_list>
#include <numbers>
#include <ostream>
#include <vector>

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
  const RouteProgress p = m.update(0.0, {50.0, 4.0}, 0.05, 10.0);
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
  EXPECT_EQ(m.update(0.0, GetParam().pos, GetParam().yaw_enu_rad, 10.0).matched,
            GetParam().matched);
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
  ASSERT_TRUE(m.update(0.0, {10.0, 2.0}, 0.0, 10.0).matched);
  for (int i = 0; i < 18; ++i) {
    const double y = (i % 2) ? 20.0 : 10.0;
    EXPECT_TRUE(m.update(1.0 + i, {20.0 + 10.0 * i, y}, 0.1, 10.0).matched) << i;
  }
  EXPECT_EQ(m.switches(), 1u);
  // Really off the route now: not snapped at once, off route once it has lasted 3 s.
  const RouteProgress away = m.update(19.0, {190.0, 40.0}, 0.0, 10.0);
  EXPECT_FALSE(away.matched);
  EXPECT_EQ(away.state, RouteState::on_route);
  EXPECT_EQ(m.update(21.9, {190.0, 40.0}, 0.0, 10.0).state, RouteState::on_route);
  EXPECT_EQ(m.update(22.0, {190.0, 40.0}, 0.0, 10.0).state, RouteState::off_route);
  EXPECT_EQ(m.off_route_events(), 1u);
}

// A car driving a polyline at 10 m/s, sampled at 10 Hz: (t, position, heading).
struct Sample {
  double t_s;
  glm::dvec2 pos;
  double yaw_enu_rad;
};
std::vector<Sample> drive(std::initializer_list<glm::dvec2> corners, double t0_s = 0.0) {
  std::vector<Sample> out;
  const std::vector<glm::dvec2> c(corners);
  double t = t0_s;
  for (std::size_t i = 0; i + 1 < c.size(); ++i) {
    const glm::dvec2 d = c[i + 1] - c[i];
    const double len = glm::length(d);
    for (double u = 0.0; u < len; u += 1.0, t += 0.1)
      out.push_back({t, c[i] + d * (u / len), std::atan2(d.y, d.x)});
  }
  return out;
}

TEST(RouteMatcher, AWrongTurnGoesOffRouteWithinSecondsAndComesBack) {
  // The route turns left (north) at (200, 0); the car turns right (south), drives 150 m,
  // turns round, comes back to the junction and takes the route north.
  RouteMatcher m(zigzag());
  const std::vector<Sample> path = drive({{0, 0}, {200, 0}, {200, -150}, {201, -150}, {201, 150}});
  double off_at = -1.0, back_at = -1.0;
  const double turn_t = 20.0;  // at (200, 0)
  for (const Sample& s : path) {
    const RouteProgress p = m.update(s.t_s, s.pos, s.yaw_enu_rad, 10.0);
    if (p.state == RouteState::off_route && off_at < 0.0) off_at = s.t_s;
    if (off_at >= 0.0 && back_at < 0.0 && p.state == RouteState::on_route) back_at = s.t_s;
    if (p.state == RouteState::off_route) {
      EXPECT_FALSE(p.matched) << s.t_s;  // nothing snapped while off route
      EXPECT_EQ(p.pos_enu, s.pos) << s.t_s;
    }
    if (s.t_s < turn_t) {
      EXPECT_TRUE(p.matched) << s.t_s;
    }
    if (back_at >= 0.0 && s.pos.y > 40.0) {
      EXPECT_TRUE(p.matched) << s.t_s;
      EXPECT_NEAR(p.s_m, 200.0 + s.pos.y, 1.5) << s.t_s;
    }
  }
  // Off: the heading disagrees from the turn on, held 3 s.
  EXPECT_NEAR(off_at, turn_t + 3.0, 0.05);
  // Back: 2 s after it came inside the enter corridor heading north, at y = -11 (t = 49 s:
  // 15 s south, 0.1 s turning round, 13.9 s north).
  EXPECT_NEAR(back_at, 49.0 + 2.0, 0.05);
  EXPECT_EQ(m.off_route_events(), 1u);
}

TEST(RouteMatcher, ABriefExcursionIsNotOffRoute) {
  // 2 s beyond the exit corridor (a GNSS glitch the filter followed): still on route.
  RouteMatcher m(zigzag());
  for (const Sample& s : drive({{0, 0}, {190, 0}})) {
    const bool glitch = s.t_s >= 8.0 && s.t_s < 10.0;
    const RouteProgress p =
        m.update(s.t_s, s.pos + glm::dvec2(0.0, glitch ? 30.0 : 0.0), s.yaw_enu_rad, 10.0);
    EXPECT_EQ(p.state, RouteState::on_route) << s.t_s;
    EXPECT_EQ(p.matched, !glitch) << s.t_s;
  }
  EXPECT_EQ(m.off_route_events(), 0u);
}

TEST(RouteMatcher, ARouteThatDoublesBackKeepsItsDirection) {
  // Out east 300 m and back west on the same road (the same points both ways).
  RouteMatcher m(polyline({{0, 0}, {150, 0}, {300, 0}, {150, 0}, {0, 0}}));
  double last_s = 0.0;
  for (const Sample& s : drive({{0, 0}, {299, 0}, {299, 1}, {290, 1}})) {
    const RouteProgress p = m.update(s.t_s, s.pos, s.yaw_enu_rad, 10.0);
    if (!p.matched) continue;  // turning round: neither direction fits
    EXPECT_GE(p.s_m, last_s - 1e-9) << s.t_s;
    last_s = p.s_m;
  }
  EXPECT_NEAR(last_s, 309.0, 1e-6);
  // Stopped on the way back, 10 m from the turning point, the heading is noise: a tie of
  // distance between the two directions must not flip it to the way out.
  for (int i = 0; i < 100; ++i) {
    const double noisy_yaw = (i % 2 ? 1.0 : -1.0) * 0.3 * i;
    const RouteProgress p = m.update(60.0 + 0.1 * i, {290.0, 0.5}, noisy_yaw, 0.0);
    ASSERT_TRUE(p.matched) << i;
    EXPECT_NEAR(p.s_m, 310.0, 1.0) << i;
  }
  EXPECT_GT(m.direction_holds(), 0u);  // the way out was refused while coming back
  EXPECT_EQ(m.state(), RouteState::on_route);
}

TEST(RouteMatcher, AlongPlacesTheCarOnTheRouteAndKeepsTheMatchThere) {
  RouteMatcher m(zigzag());
  ASSERT_TRUE(m.update(0.0, {50.0, 1.0}, 0.0, 10.0).matched);
  EXPECT_NEAR(m.along(1e9).s_m, 600.0, 1e-9);  // clamped at the end
  EXPECT_FALSE(m.along(std::nan("")).matched);
  const RouteProgress p = m.along(250.0);
  EXPECT_TRUE(p.matched);
  EXPECT_NEAR(p.pos_enu.x, 200.0, 1e-9);
  EXPECT_NEAR(p.pos_enu.y, 50.0, 1e-9);
  EXPECT_NEAR(p.yaw_enu_rad, kPi / 2.0, 1e-9);
  EXPECT_NEAR(p.next_turn_m, 150.0, 1e-9);
  // The window follows: a pose near the placed one matches there, not back at s = 50.
  EXPECT_NEAR(m.update(1.0, {201.0, 560.0 - 400.0}, kPi / 2.0, 10.0).s_m, 360.0, 1e-9);
}

TEST(RouteMatcher, DoesNotJumpToAParallelStretchOfTheSameRoute) {
  // Out east along y = 0, back west along y = 15 (a parallel road 15 m away).
  RouteMatcher m(polyline({{0, 0}, {300, 0}, {300, 15}, {0, 15}}));
  ASSERT_TRUE(m.update(0.0, {10.0, 0.0}, 0.0, 10.0).matched);
  for (double x = 20.0; x < 250.0; x += 10.0) {
    // Drifting towards the other road, but still heading east: stays on the outbound leg.
    const RouteProgress p = m.update(0.0, {x, 9.0}, 0.0, 10.0);
    EXPECT_TRUE(p.matched);
    EXPECT_NEAR(p.pos_enu.y, 0.0, 1e-9) << x;
    EXPECT_LT(p.s_m, 300.0);
  }
}

TEST(RouteMatcher, StandingStillSkipsTheHeadingTest) {
  RouteMatcher m(zigzag());
  EXPECT_TRUE(m.update(0.0, {50.0, 1.0}, kPi, 0.0).matched);
}

TEST(RouteMatcher, ANaNPositionIsUnmatchedAndKeepsTheMatch) {
  RouteMatcher m(zigzag());
  ASSERT_TRUE(m.update(0.0, {50.0, 1.0}, 0.0, 10.0).matched);
  const double nan = std::nan("");
  for (const glm::dvec2 p : {glm::dvec2(nan, 1.0), glm::dvec2(50.0, nan)}) {
    const RouteProgress r = m.update(0.0, p, 0.0, 10.0);
    EXPECT_FALSE(r.matched);
    EXPECT_NEAR(r.s_m, 50.0, 1e-9);
  }
  EXPECT_FALSE(m.update(0.0, {50.0, 1.0}, nan, 10.0).matched);
  const RouteProgress r = m.update(0.0, {51.0, 1.0}, 0.0, 10.0);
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
  for (int i = 0; i < 100; ++i) EXPECT_FALSE(m.update(0.0, {50000.5, 100.0}, 0.0, 10.0).matched);
  for (int i = 0; i < 100; ++i)
    EXPECT_FALSE(m.update(0.0, {60000.5, 5.0}, kPi, 10.0).matched);  // wrong way
  EXPECT_LT(m.segments_tested(), 200u * 100u);  // about 50 per call next to the route, 0 away
  const RouteProgress p = m.update(0.0, {73000.5, 3.0}, 0.0, 10.0);
  ASSERT_TRUE(p.matched);
  EXPECT_NEAR(p.s_m, 73000.5, 1e-6);
  EXPECT_NEAR(p.lateral_m, 3.0, 1e-6);
}

}  // namespace
}  // namespace berann
