#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <berann/view/view_policy.hpp>
#include "support/test_data.hpp"

namespace berann {
namespace {

using namespace berann::literals;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string policy_path() {
  return test::source_dir() + "/routes/presets/view_policy.json";
}

PolicyInput cruising(double speed_mps, double next_turn_m = -1.0, std::uint32_t presses = 0) {
  PolicyInput in;
  in.speed_mps = speed_mps;
  in.has_next_turn = next_turn_m >= 0.0;
  in.next_turn_m = next_turn_m;
  in.view_presses = presses;
  return in;
}

TEST(ViewPolicyFile, ShippedFileLoads) {
  auto p = load_view_policy(policy_path());
  ASSERT_TRUE(p.ok()) << p.error().message;
  EXPECT_EQ(p->name, "default");
  EXPECT_EQ(p->initial_mode, ViewMode::automatic);
  EXPECT_EQ(p->automatic.open_road, 20.0_deg);
  EXPECT_EQ(p->automatic.turn, 55.0_deg);
  EXPECT_LT(p->automatic.turn_near_m, p->automatic.turn_far_m);
  EXPECT_LT(p->degressive, p->progressive);
  EXPECT_GT(p->max_rate_deg_s, 0.0);
  ViewAnglePolicy policy(*p);  // its checks hold
  EXPECT_EQ(policy.mode(), ViewMode::automatic);
}

TEST(ViewPolicyFile, AMinimalFileAndTheOptionalLabels) {
  const std::string numbers =
      R"("auto": {"open_road_deg": 10, "slow_deg": 40, "slow_speed_mps": 2,
                  "open_road_speed_mps": 20, "turn_deg": 70, "turn_near_m": 50,
                  "turn_far_m": 300, "turn_hold_s": 0},
         "degressive_deg": 5, "progressive_deg": 85, "max_rate_deg_s": 30, "ease_s": 0)";
  auto bare = parse_view_policy("{" + numbers + "}", "x.json");
  ASSERT_TRUE(bare.ok()) << bare.error().message;
  EXPECT_EQ(bare->name, "");
  EXPECT_EQ(bare->initial_mode, ViewMode::automatic);
  EXPECT_EQ(bare->automatic.slow_speed_mps, 2.0);
  EXPECT_EQ(bare->automatic.turn_hold_s, 0.0);
  EXPECT_EQ(bare->progressive, 85.0_deg);
  EXPECT_EQ(bare->ease_s, 0.0);
  auto labelled = parse_view_policy(
      R"({"name": "n", "description": "d", "initial_mode": "progressive", )" + numbers + "}",
      "x.json");
  ASSERT_TRUE(labelled.ok()) << labelled.error().message;
  EXPECT_EQ(labelled->name, "n");
  EXPECT_EQ(labelled->initial_mode, ViewMode::progressive);
  EXPECT_EQ(ViewAnglePolicy(*labelled).mode(), ViewMode::progressive);
}

struct BadPolicy {
  const char* edit_from;  // replaced in a good file
  const char* edit_to;
  const char* message;  // exactly
};

TEST(ViewPolicyFile, BadFilesNameFileFieldAndReason) {
  const std::string good =
      R"({"name": "x", "initial_mode": "auto",
          "auto": {"open_road_deg": 20, "slow_deg": 45, "slow_speed_mps": 5,
                   "open_road_speed_mps": 15, "turn_deg": 55, "turn_near_m": 80,
                   "turn_far_m": 400, "turn_hold_s": 3},
          "degressive_deg": 25, "progressive_deg": 65, "max_rate_deg_s": 15, "ease_s": 0.5})";
  ASSERT_TRUE(parse_view_policy(good, "p.json").ok());
  const BadPolicy cases[] = {
      // kinds
      {R"("name": "x")", R"("name": 3)", "p.json: name: expected a string, found a number"},
      {R"("auto": {)", R"("auto": [], "was": {)",
       "p.json: auto: expected an object, found an array"},
      {R"("turn_deg": 55)", R"("turn_deg": "55")",
       "p.json: auto.turn_deg: expected a number, found a string"},
      {R"("max_rate_deg_s": 15)", R"("max_rate_deg_s": true)",
       "p.json: max_rate_deg_s: expected a number, found a boolean"},
      {R"("initial_mode": "auto")", R"("initial_mode": "manual")",
       "p.json: initial_mode: expected one of auto, degressive, progressive, found \"manual\""},
      // missing numbers are errors
      {R"("degressive_deg": 25, )", "", "p.json: degressive_deg: missing"},
      {R"("turn_hold_s": 3)", R"("turn_hold": 3)", "p.json: auto.turn_hold_s: missing"},
      {R"("ease_s": 0.5)", R"("ease": 0.5)", "p.json: ease_s: missing"},
      {R"("auto": {)", R"("automatic": {)", "p.json: auto: missing"},
      // ranges
      {R"("open_road_deg": 20)", R"("open_road_deg": -1)",
       "p.json: auto.open_road_deg: must be in [0, 90], found -1"},
      {R"("progressive_deg": 65)", R"("progressive_deg": 90.5)",
       "p.json: progressive_deg: must be in [0, 90], found 90.5"},
      {R"("slow_speed_mps": 5)", R"("slow_speed_mps": -5)",
       "p.json: auto.slow_speed_mps: must be >= 0, found -5"},
      {R"("turn_hold_s": 3)", R"("turn_hold_s": -0.5)",
       "p.json: auto.turn_hold_s: must be >= 0, found -0.5"},
      {R"("max_rate_deg_s": 15)", R"("max_rate_deg_s": 0)",
       "p.json: max_rate_deg_s: must be > 0, found 0"},
      {R"("max_rate_deg_s": 15)", R"("max_rate_deg_s": -2)",
       "p.json: max_rate_deg_s: must be > 0, found -2"},
      {R"("ease_s": 0.5)", R"("ease_s": -1)", "p.json: ease_s: must be >= 0, found -1"},
      // consistency
      {R"("turn_far_m": 400)", R"("turn_far_m": 80)",
       "p.json: auto.turn_far_m: must be greater than turn_near_m (80 <= 80)"},
      {R"("turn_far_m": 400)", R"("turn_far_m": 20)",
       "p.json: auto.turn_far_m: must be greater than turn_near_m (20 <= 80)"},
      {R"("open_road_speed_mps": 15)", R"("open_road_speed_mps": 4)",
       "p.json: auto.open_road_speed_mps: must be greater than slow_speed_mps (4 <= 5)"},
  };
  for (const BadPolicy& tc : cases) {
    std::string text = good;
    const auto at = text.find(tc.edit_from);
    ASSERT_NE(at, std::string::npos) << tc.edit_from;
    text.replace(at, std::string(tc.edit_from).size(), tc.edit_to);
    auto r = parse_view_policy(text, "p.json");
    ASSERT_FALSE(r.ok()) << text;
    EXPECT_EQ(r.error().message, tc.message) << text;
  }
  const struct {
    const char* text;
    const char* message;
  } whole[] = {
      {"[]", "p.json: expected an object, found an array"},
      {"",
       "p.json: not valid JSON (parse error at line 1, column 1: syntax error while parsing "
       "value - unexpected end of input; expected '[', '{', or a literal)"},
  };
  for (const auto& tc : whole) {
    auto r = parse_view_policy(tc.text, "p.json");
    ASSERT_FALSE(r.ok()) << tc.text;
    EXPECT_EQ(r.error().message, tc.message) << tc.text;
  }
  auto missing = load_view_policy("/nonexistent/view_policy.json");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("/nonexistent/view_policy.json"), std::string::npos);
}

// The auto target for one input, from a fresh policy (the first update starts at the target).
double auto_target(const PolicyInput& in) {
  ViewAnglePolicy policy;
  return policy.update(in, 0.0).view_angle.value;
}

TEST(ViewAnglePolicy, AutoTargetsFromSpeedAndTheNextTurn) {
  struct Case {
    double speed_mps, next_turn_m;  // next_turn_m < 0: none
    double alpha_deg;
  };
  const Case cases[] = {
      {0.0, -1.0, 45.0},                          // standstill: slow_deg
      {5.0, -1.0, 45.0},                          // at slow_speed_mps
      {10.0, -1.0, 32.5},                         // halfway: the eased blend is half way too
      {15.0, -1.0, 20.0},                         // open road
      {40.0, -1.0, 20.0},                         // above: still open road
      {-15.0, -1.0, 20.0},                        // reversing speeds count by magnitude
      {15.0, 1000.0, 20.0},                       // a turn beyond turn_far_m does nothing
      {15.0, 400.0, 20.0},  {15.0, 240.0, 37.5},  // half way from far to near
      {15.0, 80.0, 55.0},                         // near: turn_deg
      {15.0, 0.0, 55.0},    {15.0, -0.0, 55.0},
      {0.0, 80.0, 55.0},   // slow and at the turn: the turn wins
      {0.0, 240.0, 50.0},  // slow, half way: between slow_deg and turn_deg
      {15.0, kNaN, 20.0},  // a NaN distance counts as no turn
  };
  for (const Case& tc : cases) {
    PolicyInput in = cruising(tc.speed_mps, tc.next_turn_m);
    if (std::isnan(tc.next_turn_m)) in.has_next_turn = true;
    EXPECT_NEAR(auto_target(in), tc.alpha_deg, 1e-9)
        << "speed " << tc.speed_mps << ", turn " << tc.next_turn_m;
  }
  // A turn ahead on an unmatched route is no turn.
  PoseEstimate pose;
  pose.speed_mps = 15.0;
  pose.route.has_next_turn = true;
  pose.route.next_turn_m = 50.0;
  pose.view_presses = 4;
  EXPECT_FALSE(policy_input(pose).has_next_turn);
  pose.route.matched = true;
  const PolicyInput in = policy_input(pose);
  EXPECT_TRUE(in.has_next_turn);
  EXPECT_EQ(in.next_turn_m, 50.0);
  EXPECT_EQ(in.speed_mps, 15.0);
  EXPECT_EQ(in.view_presses, 4u);
}

// Driving at 15 m/s (open road: 20 degrees) through a turn at 1050 m (at t = 70 s), the next
// one 2 km after it; alpha per frame.
constexpr double kTurnAt_s = 70.0;

std::vector<double> approach(int fps, double seconds = 100.0) {
  ViewAnglePolicy policy;
  std::vector<double> alpha;
  for (int i = 0; i <= static_cast<int>(seconds * fps); ++i) {
    const double t = static_cast<double>(i) / fps;
    const double s = 15.0 * t;
    const double next = s <= 1050.0 ? 1050.0 - s : 3050.0 - s;
    alpha.push_back(policy.update(cruising(15.0, next), t).view_angle.value);
  }
  return alpha;
}

TEST(ViewAnglePolicy, ApproachAndLeaveATurnRateLimitedAndEased) {
  const int fps = 60;
  const std::vector<double> a = approach(fps);
  const double dt = 1.0 / fps;
  double worst_step = 0.0, worst_accel = 0.0, peak = 0.0;
  for (std::size_t i = 1; i < a.size(); ++i) {
    worst_step = std::max(worst_step, std::abs(a[i] - a[i - 1]));
    if (i >= 2) worst_accel = std::max(worst_accel, std::abs(a[i] - 2.0 * a[i - 1] + a[i - 2]));
    peak = std::max(peak, a[i]);
  }
  EXPECT_LE(worst_step, 15.0 * dt + 1e-9) << "rate-limited to max_rate_deg_s";
  EXPECT_GT(worst_step, 14.0 * dt) << "the limit is reached (a test that can fail)";
  // Eased: the speed changes gradually (a bare rate limiter would jump from 0 to 15 deg/s,
  // a second difference of 0.25 degrees at 60 fps).
  EXPECT_LT(worst_accel, 0.05) << "degrees per frame per frame";
  const auto at = [&](double t) { return a[static_cast<std::size_t>(std::lround(t * fps))]; };
  EXPECT_EQ(at(10.0), 20.0) << "open road, the turn far";
  EXPECT_NEAR(at(40.0), 20.0, 1e-9) << "the turn 450 m ahead: not yet";
  EXPECT_GT(at(50.0), 25.0) << "the turn 300 m ahead: rising";
  EXPECT_NEAR(at(kTurnAt_s), 55.0, 0.01) << "at the turn";
  EXPECT_NEAR(peak, 55.0, 0.01) << "no overshoot";
  // After the turn the next one is 2 km away: alpha is held for turn_hold_s, then eases down.
  EXPECT_NEAR(at(kTurnAt_s + 3.0), 55.0, 1e-6);
  EXPECT_LT(at(kTurnAt_s + 4.0), 55.0 - 5.0);
  EXPECT_NEAR(at(kTurnAt_s + 12.0), 20.0, 1e-3);
}

TEST(ViewAnglePolicy, ThirtyAndSixtyFpsAgree) {
  const std::vector<double> a = approach(30), b = approach(60);
  double worst = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(a[i] - b[2 * i]));
  // Degrees: the target rises continuously on the approach, sampled at different times.
  EXPECT_LT(worst, 0.05);
}

TEST(ViewAnglePolicy, RateLimitOnlyWithoutEasing) {
  ViewAnglePolicyConfig config;
  config.ease_s = 0.0;
  ViewAnglePolicy policy(config);
  policy.update(cruising(15.0), 0.0);  // 20 degrees
  for (int i = 1; i <= 30; ++i) {
    // The turn's target is taken at t = 0.1 and followed from then on.
    const double alpha = policy.update(cruising(15.0, 0.0), i * 0.1).view_angle.value;
    EXPECT_NEAR(alpha, std::min(20.0 + 1.5 * (i - 1), 55.0), 1e-9) << i;
  }
}

TEST(ViewAnglePolicy, TheButtonCyclesModes) {
  struct Step {
    std::uint32_t presses;
    ViewMode mode;
  };
  const Step steps[] = {
      {7, ViewMode::automatic},     // the first counter value is where the count starts
      {7, ViewMode::automatic},     //
      {8, ViewMode::degressive},    // one press
      {9, ViewMode::progressive},   //
      {10, ViewMode::automatic},    // round again
      {12, ViewMode::progressive},  // two presses between frames
      {16, ViewMode::automatic},    // four: once round and one more
      {3, ViewMode::automatic},     // the counter went down (a reset): no cycle
      {4, ViewMode::degressive},    // and counts on from there
  };
  ViewAnglePolicy policy;
  double t = 0.0;
  for (const Step& s : steps) {
    const PolicyOutput out = policy.update(cruising(15.0, -1.0, s.presses), t += 0.1);
    EXPECT_EQ(out.mode, s.mode) << s.presses;
    EXPECT_EQ(policy.mode(), s.mode) << s.presses;
  }
  // Each mode's target, reached without a jump.
  for (const auto& [presses, target] : {std::pair{5u, 65.0},     // progressive
                                        std::pair{6u, 20.0},     // auto, open road
                                        std::pair{7u, 25.0}}) {  // degressive
    double prev = policy.alpha().value;
    for (int i = 0; i < 600; ++i) {
      const double alpha =
          policy.update(cruising(15.0, -1.0, presses), t += 1.0 / 60.0).view_angle.value;
      ASSERT_LE(std::abs(alpha - prev), 15.0 / 60.0 + 1e-9);
      prev = alpha;
    }
    EXPECT_NEAR(prev, target, 1e-3) << to_string(policy.mode());
  }
  EXPECT_STREQ(to_string(ViewMode::automatic), "auto");
}

TEST(ViewAnglePolicy, AnOverrideWinsAndTheViewEasesBackAfterIt) {
  ViewAnglePolicy policy;
  policy.update(cruising(15.0), 0.0);
  policy.set_fixed(33.0_deg);
  for (double t : {0.1, 0.2, 5.0}) {
    const PolicyOutput out = policy.update(cruising(0.0, 10.0), t);  // the policy wants 55
    EXPECT_EQ(out.view_angle, 33.0_deg);
    EXPECT_TRUE(out.overridden);
  }
  policy.set_fixed(Degrees(120.0));
  EXPECT_EQ(policy.update(cruising(15.0), 5.1).view_angle, 90.0_deg) << "clamped";
  // A sweep: exact at every frame, held at its ends.
  policy.set_sweep(0.0_deg, 90.0_deg, 10.0, 9.0);
  const struct {
    double t_s, alpha_deg;
  } sweep[] = {{9.0, 0.0}, {10.0, 0.0}, {11.0, 10.0}, {14.5, 45.0}, {19.0, 90.0}, {25.0, 90.0}};
  for (const auto& s : sweep) {
    EXPECT_NEAR(policy.update(cruising(15.0), s.t_s).view_angle.value, s.alpha_deg, 1e-9) << s.t_s;
  }
  // Button presses under an override still cycle the mode beneath it.
  EXPECT_EQ(policy.update(cruising(15.0, -1.0, 1), 25.1).mode, ViewMode::degressive);
  EXPECT_EQ(policy.alpha(), 90.0_deg);
  // Cleared: alpha leaves 90 at the rate limit, no jump to the mode's 25.
  policy.clear_override();
  EXPECT_FALSE(policy.overridden());
  const double alpha = policy.update(cruising(15.0, -1.0, 1), 25.2).view_angle.value;
  EXPECT_LT(alpha, 90.0);
  EXPECT_GE(alpha, 90.0 - 15.0 * 0.1 - 1e-9);
}

TEST(ViewAnglePolicy, NonFiniteInputsAndTimeSteps) {
  ViewAnglePolicy policy;
  EXPECT_EQ(policy.update(cruising(15.0), 0.0).view_angle, 20.0_deg);
  // A NaN time moves nothing; a NaN speed keeps the target.
  EXPECT_EQ(policy.update(cruising(0.0), kNaN).view_angle, 20.0_deg);
  policy.update(cruising(kNaN), 1.0);
  EXPECT_EQ(policy.target(), 20.0_deg);
  EXPECT_EQ(policy.alpha(), 20.0_deg);
  // Time stepping back or standing still moves nothing, but the target is taken.
  policy.update(cruising(0.0), 0.5);
  EXPECT_EQ(policy.alpha(), 20.0_deg);
  EXPECT_EQ(policy.target(), 45.0_deg);
  policy.update(cruising(0.0), 0.5);
  EXPECT_EQ(policy.alpha(), 20.0_deg);
  EXPECT_GT(policy.update(cruising(0.0), 0.6).view_angle, 20.0_deg);
}

}  // namespace
}  // namespace berann
