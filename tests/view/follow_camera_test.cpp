#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <vector>

#include <glm/geometric.hpp>

#include <berann/view/follow_camera.hpp>

namespace berann {
namespace {

using namespace berann::literals;

constexpr double kPi = std::numbers::pi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Deterministic noise in [-1, 1].
double noise(int i, double phase = 0.0) {
  return std::sin(12.9898 * i + phase) * std::cos(78.233 * i + 2.0 * phase);
}

FollowInput driving(glm::dvec3 at, double yaw_enu_rad, double speed_mps, double alpha_deg = 30.0) {
  FollowInput in;
  in.target_enu = at;
  in.yaw_enu_rad = yaw_enu_rad;
  in.speed_mps = speed_mps;
  in.view_angle = Degrees(alpha_deg);
  return in;
}

glm::dvec2 unit(double yaw_enu_rad) {
  return {std::cos(yaw_enu_rad), std::sin(yaw_enu_rad)};
}

// The camera's heading as ENU yaw, for comparisons with the input.
double camera_yaw(const Camera& c) {
  return yaw_enu_from_compass(c.compass_rad);
}

void expect_same_camera(const Camera& a, const Camera& b, const char* what) {
  EXPECT_EQ(a.position_enu, b.position_enu) << what;
  EXPECT_EQ(a.compass_rad, b.compass_rad) << what;
  EXPECT_EQ(a.view_angle.value, b.view_angle.value) << what;
}

TEST(PlaceFollowCamera, DistanceAndHeightGrowWithTheViewAngle) {
  struct Case {
    double alpha_deg;
    double back_m, height_m;  // behind and above the look-at point
  };
  const Case cases[] = {
      {0.0, 160.0, 12.0},  // the height floor
      {30.0, 290.0 * std::cos(kPi / 6.0), 290.0 * 0.5},
      {90.0, 0.0, 420.0},
      {120.0, 0.0, 420.0},  // clamped
      {kNaN, 160.0, 12.0},  // NaN = 0
  };
  const glm::dvec3 look_at{100.0, 200.0, 5.0};
  for (double compass : {0.0, 0.8, -2.5}) {
    for (const Case& tc : cases) {
      const Camera cam = place_follow_camera(look_at, compass, Degrees(tc.alpha_deg), {640, 480});
      const glm::dvec3 d = cam.position_enu - look_at;
      const glm::dvec2 f = cam.forward();
      EXPECT_NEAR(-(d.x * f.x + d.y * f.y), tc.back_m, 1e-9) << tc.alpha_deg;
      EXPECT_NEAR(d.x * f.y - d.y * f.x, 0.0, 1e-9) << "on the heading's line";
      EXPECT_NEAR(d.z, tc.height_m, 1e-9) << tc.alpha_deg;
      EXPECT_EQ(cam.compass_rad, compass);
      EXPECT_EQ(cam.viewport, glm::ivec2(640, 480));
      if (tc.alpha_deg >= 5.0 && tc.alpha_deg <= 85.0) {  // the look-at point is mid-screen
        const auto px = cam.project(look_at);
        ASSERT_TRUE(px.has_value());
        EXPECT_NEAR(px->x, 320.0, 1e-6);
        EXPECT_NEAR(px->y, 240.0, 1e-6);
      }
    }
  }
}

TEST(FollowCamera, FirstUpdateSnapsToThePlacement) {
  FollowCamera cam;
  EXPECT_FALSE(cam.has_camera());
  const FollowInput in = driving({1500.0, -800.0, 12.0}, 0.7, 0.0, 40.0);
  const Camera c = cam.update(in, 100.0);
  // Placed to look frame_ahead_fraction of the horizontal eye distance ahead of the vehicle.
  const FollowParams p;
  const double back =
      (p.placement.distance_m +
       (p.placement.steep_distance_m - p.placement.distance_m) * std::sin(kPi * 40.0 / 180.0)) *
      std::cos(kPi * 40.0 / 180.0);
  const glm::dvec3 look_at =
      in.target_enu + glm::dvec3(unit(0.7) * (p.frame_ahead_fraction * back), 0.0);
  const Camera expected =
      place_follow_camera(look_at, wrap_pi(compass_from_yaw_enu(0.7)), 40.0_deg, in.viewport);
  EXPECT_LT(glm::length(c.position_enu - expected.position_enu), 1e-9);
  EXPECT_EQ(c.compass_rad, expected.compass_rad);
  EXPECT_EQ(c.view_angle.value, expected.view_angle.value);
  EXPECT_TRUE(cam.has_camera());
  EXPECT_EQ(cam.snaps(), 1u);
  // Moving on the first update: the look-ahead is there at once as well.
  FollowCamera moving;
  moving.update(driving({0.0, 0.0, 0.0}, 0.0, 20.0), 0.0);
  EXPECT_NEAR(moving.look_ahead_m(), 2.5 * (20.0 - 1.5), 1e-12);
}

TEST(FollowCamera, StandstillWithNoisyHeadingDoesNotRotate) {
  struct Case {
    const char* what;
    double speed_noise_mps;  // speed = noise around zero
    double yaw_noise_rad;
    bool heading_valid;
  };
  const Case cases[] = {
      {"quiet", 0.0, 0.0, true},
      {"GNSS heading noise at rest", 0.3, 1.0, true},
      {"speed noise up to walking pace", 1.4, kPi, true},
      {"heading marked invalid", 0.5, kPi, false},
  };
  const glm::dvec3 at{20.0, 30.0, 1.0};
  for (const Case& tc : cases) {
    FollowCamera cam;
    const Camera first = cam.update(driving(at, 1.0, 0.0), 0.0);
    for (int i = 1; i <= 60 * 30; ++i) {
      FollowInput in =
          driving(at, 1.0 + tc.yaw_noise_rad * noise(i), tc.speed_noise_mps * noise(i, 1.0));
      in.heading_valid = tc.heading_valid;
      // No rotation, no look-ahead, no predicted motion below walking speed: not a bit moves.
      const Camera c = cam.update(in, i / 60.0);
      ASSERT_EQ(c.compass_rad, first.compass_rad) << tc.what << " at frame " << i;
      ASSERT_EQ(c.position_enu, first.position_enu) << tc.what << " at frame " << i;
    }
    EXPECT_EQ(cam.look_ahead_m(), 0.0) << tc.what;
  }
}

TEST(FollowCamera, HeadingHoldHasHysteresisAndResumesSmoothly) {
  FollowCamera cam;
  double t = 0.0;
  glm::dvec3 at{0.0};
  cam.update(driving(at, 0.0, 0.0), t);
  // Creeping at 1.8 m/s (between hold and resume) with another heading: still held.
  for (int i = 0; i < 120; ++i) cam.update(driving(at, 1.0, 1.8), t += 1.0 / 60.0);
  EXPECT_NEAR(camera_yaw(cam.camera()), 0.0, 1e-12);
  // From 2 m/s it follows, with the heading lag: no jump in one frame.
  double prev = camera_yaw(cam.camera());
  for (int i = 0; i < 600; ++i) {
    const double yaw = camera_yaw(cam.update(driving(at, 1.0, 2.5), t += 1.0 / 60.0));
    EXPECT_LT(std::abs(wrap_pi(yaw - prev)), 1.0 / 60.0 / 0.6 + 1e-9) << "frame " << i;
    prev = yaw;
  }
  EXPECT_NEAR(prev, 1.0, 1e-6);
  // Slowing to 1.8 keeps following (hysteresis) ...
  for (int i = 0; i < 600; ++i) cam.update(driving(at, 1.2, 1.8), t += 1.0 / 60.0);
  EXPECT_NEAR(camera_yaw(cam.camera()), 1.2, 1e-6);
  // ... and below 1.5 it holds again, whatever the input heading does.
  for (int i = 0; i < 600; ++i) cam.update(driving(at, -2.0 + noise(i), 1.0), t += 1.0 / 60.0);
  EXPECT_NEAR(camera_yaw(cam.camera()), 1.2, 1e-6);
}

TEST(FollowCamera, HeadingTakesTheShortWayAcrossPi) {
  FollowCamera cam;
  double t = 0.0;
  cam.update(driving({0.0, 0.0, 0.0}, kPi - 0.05, 10.0), t);
  double worst = 0.0;
  for (int i = 1; i <= 300; ++i) {
    const double yaw =
        camera_yaw(cam.update(driving({0.0, 0.0, 0.0}, -kPi + 0.05, 10.0), t += 1.0 / 60.0));
    worst = std::max(worst, std::abs(wrap_pi(yaw - kPi)));
  }
  EXPECT_LT(worst, 0.05 + 1e-9) << "never through 0 (the long way round)";
  EXPECT_NEAR(wrap_pi(camera_yaw(cam.camera()) - (-kPi + 0.05)), 0.0, 1e-3);
}

TEST(FollowCamera, LookAheadGrowsWithSpeedAndIsClamped) {
  struct Case {
    double speed_mps;
    double look_ahead_m;  // 2.5 s * (v - 1.5 m/s), within [0, 60]
  };
  const Case cases[] = {{0.0, 0.0},    {1.0, 0.0},    {1.5, 0.0},   {5.0, 8.75},
                        {10.0, 21.25}, {20.0, 46.25}, {25.5, 60.0}, {40.0, 60.0}};
  double prev = -1.0;
  for (const Case& tc : cases) {
    FollowCamera cam;
    const double yaw = 0.4;
    glm::dvec3 at{-300.0, 50.0, 3.0};
    cam.update(driving(at, yaw, 0.0), 0.0);  // start at rest: the look-ahead grows in
    for (int i = 1; i <= 60 * 20; ++i) {
      at += glm::dvec3(unit(yaw) * tc.speed_mps / 60.0, 0.0);
      cam.update(driving(at, yaw, tc.speed_mps), i / 60.0);
    }
    EXPECT_NEAR(cam.look_ahead_m(), tc.look_ahead_m, 1e-6) << tc.speed_mps;
    EXPECT_GE(cam.look_ahead_m(), prev) << "monotonic in speed";
    prev = cam.look_ahead_m();
    // Driving straight at constant speed the position prediction leaves no lag: the camera
    // looks exactly L ahead of the vehicle. Below the resume speed nothing is predicted: the
    // lag is v * tau there (and a frame, as the unpredicted motion enters at each sample).
    const glm::dvec3 expected = at + glm::dvec3(unit(yaw) * tc.look_ahead_m, 0.0);
    const double lag_m =
        tc.speed_mps < 2.0 ? tc.speed_mps / 60.0 / -std::expm1(-1.0 / 60.0 / 0.3) : 0.0;
    EXPECT_NEAR(glm::length(cam.look_at_enu() - expected), lag_m, 1e-6) << tc.speed_mps;
  }
}

// A drive with everything in it: pull away, a turn, a 6 m route re-snap, slowing down and
// stopping, reversing. The path is integrated finely once; each frame rate samples it.
struct DriveSample {
  FollowInput in;
  double t_s;
};

std::vector<DriveSample> drive_path() {
  constexpr int kRate = 1200;
  std::vector<DriveSample> path;
  glm::dvec2 p{0.0};
  double yaw = 0.0;
  for (int i = 0; i <= kRate * 40; ++i) {
    const double t = static_cast<double>(i) / kRate;
    double v = std::min(t, 10.0) * 1.5;  // to 15 m/s
    if (t > 25.0) v = std::max(0.0, 15.0 - 3.0 * (t - 25.0));
    const bool reverse = t >= 33.0;
    if (reverse) v = -std::min(3.0, t - 33.0);
    FollowInput in;
    in.target_enu = {p.x, p.y, 0.5 * std::sin(0.1 * t)};
    if (t >= 18.0) in.target_enu += glm::dvec3(unit(yaw + kPi / 2.0) * 6.0, 0.0);  // re-snap
    in.yaw_enu_rad = yaw;
    in.speed_mps = v;
    in.reversing = reverse;
    in.view_angle = Degrees(20.0 + t);
    path.push_back({in, t});
    const double yaw_rate = (t >= 8.0 && t < 14.0) ? 0.25 : 0.0;
    p += unit(yaw + 0.5 * yaw_rate / kRate) * (v / kRate);
    yaw += yaw_rate / kRate;
  }
  return path;
}

// The camera every 1/30 s, stepped at `fps`.
std::vector<Camera> drive(const std::vector<DriveSample>& path, int fps) {
  FollowCamera cam;
  std::vector<Camera> out;
  const std::size_t stride = 1200 / fps;
  for (std::size_t i = 0; i < path.size(); i += stride) {
    const Camera c = cam.update(path[i].in, path[i].t_s);
    if (i % 40 == 0) out.push_back(c);
  }
  EXPECT_EQ(cam.snaps(), 1u);
  return out;
}

TEST(FollowCamera, ThirtyAndSixtyFpsAgree) {
  const std::vector<DriveSample> path = drive_path();
  const std::vector<Camera> a = drive(path, 30), b = drive(path, 60), c = drive(path, 120);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.size(), c.size());
  double worst_pos = 0.0, worst_heading = 0.0, worst_alpha = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (const Camera* other : {&b[i], &c[i]}) {
      worst_pos = std::max(worst_pos, glm::length(a[i].position_enu - other->position_enu));
      worst_heading =
          std::max(worst_heading, std::abs(wrap_pi(a[i].compass_rad - other->compass_rad)));
      worst_alpha = std::max(worst_alpha, std::abs((a[i].view_angle - other->view_angle).value));
    }
  }
  // Heading and view angle are exact (the lags are integrated exactly, the reverse switch
  // and the re-snap fall on common frames); the position differs by the prediction's
  // trapezoid through the turn, centimetres with the eye ~300 m away.
  EXPECT_LT(worst_pos, 0.05);
  EXPECT_LT(worst_heading, 1e-9);
  EXPECT_LT(worst_alpha, 1e-9);
}

TEST(FollowCamera, ReversingLooksBackAlongTheTravelAndRaisesTheView) {
  struct Case {
    const char* what;
    double speed_mps;
    bool reversing;
    bool backwards;  // the reverse view expected
  };
  const Case cases[] = {
      {"reverse gear, signed speed", -4.0, true, true},
      {"reverse gear, unsigned speed source", 4.0, true, true},
      {"rolling back without the gear", -4.0, false, true},
      {"creeping back at walking pace", -1.0, false, false},
      {"forward", 4.0, false, false},
  };
  const double yaw = 2.0;
  for (const Case& tc : cases) {
    FollowCamera cam;
    glm::dvec3 at{10.0, 10.0, 0.0};
    cam.update(driving(at, yaw, 0.0, 25.0), 0.0);
    double prev_alpha = cam.camera().view_angle.value;
    const double travel = tc.reversing ? -std::abs(tc.speed_mps) : tc.speed_mps;
    for (int i = 1; i <= 60 * 8; ++i) {
      at += glm::dvec3(unit(yaw) * travel / 60.0, 0.0);
      FollowInput in = driving(at, yaw, tc.speed_mps, 25.0);
      in.reversing = tc.reversing;
      const Camera c = cam.update(in, i / 60.0);
      // The heading stays the vehicle's (the map does not turn round) ...
      ASSERT_NEAR(wrap_pi(camera_yaw(c) - yaw), 0.0, 1e-12) << tc.what;
      // ... and the view angle blends, never jumps.
      ASSERT_LT(std::abs(c.view_angle.value - prev_alpha), 35.0 / 60.0 / 0.8 + 1e-9) << tc.what;
      prev_alpha = c.view_angle.value;
    }
    const double l = 2.5 * (std::abs(tc.speed_mps) - 1.5);
    if (tc.backwards) {
      EXPECT_NEAR(cam.look_ahead_m(), -std::min(l, 15.0), 0.01) << tc.what;
      EXPECT_NEAR(cam.camera().view_angle.value, 60.0, 0.01) << tc.what;
      EXPECT_LT(glm::dot(glm::dvec2(cam.look_at_enu() - at), unit(yaw)), 0.0) << "behind";
    } else {
      EXPECT_NEAR(cam.look_ahead_m(), std::max(l, 0.0), 0.01) << tc.what;
      EXPECT_EQ(cam.camera().view_angle.value, 25.0) << tc.what;
    }
  }
  // A view angle already above the reverse angle stays where it is.
  FollowCamera steep;
  FollowInput in = driving({0.0, 0.0, 0.0}, 0.0, -3.0, 75.0);
  in.reversing = true;
  EXPECT_EQ(steep.update(in, 0.0).view_angle.value, 75.0);
}

TEST(FollowCamera, TeleportSnapsAndSmallJumpsEase) {
  struct Case {
    double jump_m;
    bool snaps;
  };
  for (const Case tc :
       {Case{500.0, true}, Case{201.0, true}, Case{150.0, false}, Case{6.0, false}}) {
    FollowCamera cam;
    glm::dvec3 at{0.0, 0.0, 0.0};
    double t = 0.0;
    for (int i = 0; i < 120; ++i, t += 1.0 / 60.0) {
      at.x += 10.0 / 60.0;
      cam.update(driving(at, 0.0, 10.0), t);
    }
    const double before = cam.look_at_enu().y;
    at.y += tc.jump_m;
    cam.update(driving(at, 0.0, 10.0), t);
    if (tc.snaps) {
      EXPECT_EQ(cam.snaps(), 2u) << tc.jump_m;
      EXPECT_NEAR(cam.look_at_enu().y - before, tc.jump_m, 1e-9) << "all at once";
    } else {
      // The jump is a step at its frame's time: the camera eases toward it from then on.
      EXPECT_EQ(cam.snaps(), 1u) << tc.jump_m;
      EXPECT_NEAR(cam.look_at_enu().y - before, 0.0, 1e-9) << tc.jump_m;
      for (int i = 1; i <= 3; ++i) {
        at.x += 10.0 / 60.0;
        cam.update(driving(at, 0.0, 10.0), t += 1.0 / 60.0);
        EXPECT_NEAR(at.y - cam.look_at_enu().y, tc.jump_m * std::exp(-i / 60.0 / 0.3), 1e-6)
            << tc.jump_m;
      }
    }
  }
  // Time running backwards (a replay seek) snaps as well.
  FollowCamera cam;
  cam.update(driving({0.0, 0.0, 0.0}, 0.0, 10.0), 5.0);
  cam.update(driving({50.0, 0.0, 0.0}, 1.0, 10.0), 4.0);
  EXPECT_EQ(cam.snaps(), 2u);
  EXPECT_NEAR(camera_yaw(cam.camera()), 1.0, 1e-12);
}

TEST(FollowCamera, NonFiniteInputsKeepTheLastCamera) {
  const std::function<void(FollowInput&, double&)> corrupt[] = {
      [](FollowInput& in, double&) { in.target_enu.x = kNaN; },
      [](FollowInput& in, double&) { in.target_enu.z = kInf; },
      [](FollowInput& in, double&) { in.yaw_enu_rad = kNaN; },
      [](FollowInput& in, double&) { in.speed_mps = -kInf; },
      [](FollowInput& in, double&) { in.view_angle = Degrees(kNaN); },
      [](FollowInput&, double& t) { t = kNaN; },
  };
  for (std::size_t k = 0; k < std::size(corrupt); ++k) {
    FollowCamera cam;
    FollowInput in = driving({0.0, 0.0, 0.0}, 0.3, 12.0);
    cam.update(in, 0.0);
    const Camera before = cam.update(in, 0.1);
    double t = 0.2;
    FollowInput bad = in;
    corrupt[k](bad, t);
    expect_same_camera(cam.update(bad, t), before, "non-finite input");
    expect_same_camera(cam.camera(), before, "kept");
    EXPECT_EQ(cam.rejected(), 1u) << k;
    const Camera after = cam.update(in, 0.2);
    EXPECT_TRUE(std::isfinite(after.position_enu.x) && std::isfinite(after.compass_rad)) << k;
    EXPECT_EQ(cam.snaps(), 1u) << "the next good input continues, no snap";
  }
  // Before any good input there is nothing to keep: the default camera, and still no state.
  FollowCamera fresh;
  expect_same_camera(fresh.update(driving({kNaN, 0.0, 0.0}, 0.0, 0.0), 0.0), Camera{}, "fresh");
  EXPECT_FALSE(fresh.has_camera());
  // A NaN yaw marked invalid is not an input at all.
  FollowInput no_heading = driving({0.0, 0.0, 0.0}, kNaN, 0.0);
  no_heading.heading_valid = false;
  EXPECT_TRUE(std::isfinite(fresh.update(no_heading, 0.0).compass_rad));
  EXPECT_EQ(fresh.camera().compass_rad, 0.0) << "no heading ever known: north";
}

TEST(FollowCamera, InputFromAPose) {
  PoseEstimate pose;
  pose.status = PoseStatus::tracking;
  pose.pos_enu = {10.0, 20.0};
  pose.route.matched = true;
  pose.route.pos_enu = {11.0, 19.0};
  pose.yaw_enu_rad = 0.5;
  pose.speed_mps = -2.0;
  pose.reversing = true;
  FollowInput in = follow_input(pose, 7.0, 33.0_deg, {800, 600});
  EXPECT_EQ(in.target_enu, glm::dvec3(11.0, 19.0, 7.0));
  EXPECT_EQ(in.yaw_enu_rad, 0.5);
  EXPECT_EQ(in.speed_mps, -2.0);
  EXPECT_TRUE(in.reversing);
  EXPECT_TRUE(in.heading_valid);
  EXPECT_EQ(in.view_angle, 33.0_deg);
  EXPECT_EQ(in.viewport, glm::ivec2(800, 600));
  for (PoseStatus s : {PoseStatus::no_fix, PoseStatus::position_only}) {
    pose.status = s;
    EXPECT_FALSE(follow_input(pose, 0.0, 0.0_deg, {1, 1}).heading_valid) << to_string(s);
  }
  pose.status = PoseStatus::dead_reckoning;
  EXPECT_TRUE(follow_input(pose, 0.0, 0.0_deg, {1, 1}).heading_valid);
}

}  // namespace
}  // namespace berann
