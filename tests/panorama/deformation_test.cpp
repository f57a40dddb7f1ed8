#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>

#include <berann/panorama/deformation.hpp>
#include <berann/panorama/preset.hpp>
#include "support/test_data.hpp"

namespace berann::panorama {
namespace {

PanoramaConfig degressive() {
  return {{{0, 0}, {0.3, 0}, {0.6, 0.05}, {0.85, 0.2}, {1.0, 0.45}}, 150.0, 900.0, {}};
}
PanoramaConfig progressive() {
  return {{{0, 0}, {0.35, 0}, {0.7, -0.04}, {0.9, -0.12}, {1.0, -0.2}}, 60.0, 500.0, {}};
}

BendFrame frame_at(const glm::dvec3& cam, double compass_rad = 0.3) {
  return BendFrame::from_compass(cam, compass_rad, 0.0);
}

glm::dvec3 ahead(const BendFrame& f, double d, double l, double h) {
  const glm::dvec2 xy = glm::dvec2(f.camera_enu.x, f.camera_enu.y) + d * f.forward + l * f.right();
  return {xy.x, xy.y, h};
}

bool finite(const glm::dvec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

TEST(Deformation, IdentityBeforeStartAndBehindCamera) {
  for (const PanoramaConfig& cfg : {degressive(), progressive()}) {
    const BendFrame f = frame_at({100.0, -200.0, 80.0});
    const Deformation def(cfg, f);
    ASSERT_TRUE(def.enabled());
    for (double d : {-500.0, -1.0, 0.0, 10.0, cfg.start_m - 1e-6}) {
      for (double h : {0.0, 25.0, -3.0}) {
        const glm::dvec3 p = ahead(f, d, 17.0, h);
        EXPECT_NEAR(glm::length(def.point(p) - p), 0.0, 1e-9) << "d=" << d;
        EXPECT_NEAR(
            glm::length(def.normal(p, {0.3, 0.1, 0.9}) - glm::normalize(glm::dvec3(0.3, 0.1, 0.9))),
            0.0, 1e-12);
      }
    }
  }
}

// Position is C0 everywhere and C1 on the reference plane (h = 0); normals are C0. Above the
// plane the slope changes by h * (curvature jump) at s and e, which is zero only for curves
// whose first and last three control points are collinear.
TEST(Deformation, ContinuousInPositionAndSlopeAtStartAndEnd) {
  for (const PanoramaConfig& cfg : {degressive(), progressive()}) {
    const Deformation def(cfg, frame_at({0, 0, 50}));
    for (double at : {cfg.start_m, cfg.end_m}) {
      const double eps = 1e-4;
      for (double h : {0.0, 40.0}) {
        const glm::dvec2 below = def.bend_plane(at - eps, h), above = def.bend_plane(at + eps, h);
        EXPECT_NEAR(glm::length(below - above), 0.0, 3e-4)
            << "C0 at " << at;  // |dP/dd| <= 1 + h*kappa
        const glm::dvec3 n_below = def.normal(ahead(def.frame(), at - eps, 0, h), {0, 0, 1});
        const glm::dvec3 n_above = def.normal(ahead(def.frame(), at + eps, 0, h), {0, 0, 1});
        EXPECT_NEAR(glm::length(n_below - n_above), 0.0, 1e-3) << "normal C0 at " << at;
      }
      const double step = 0.05;
      const glm::dvec2 slope_below =
          (def.bend_plane(at - eps, 0.0) - def.bend_plane(at - eps - step, 0.0)) / step;
      const glm::dvec2 slope_above =
          (def.bend_plane(at + eps + step, 0.0) - def.bend_plane(at + eps, 0.0)) / step;
      EXPECT_NEAR(glm::length(slope_below - slope_above), 0.0, 1e-3) << "C1 at " << at;
      EXPECT_NEAR(glm::length(slope_below), 1.0, 1e-3);  // unit speed: the sheet does not stretch
    }
  }
}

TEST(Deformation, GroundDistancesAlongTheBendArePreserved) {
  const PanoramaConfig cfg = degressive();
  const Deformation def(cfg, frame_at({0, 0, 50}));
  double walked = 0.0;
  glm::dvec3 prev = def.point(ahead(def.frame(), cfg.start_m, 5.0, 0.0));
  for (double d = cfg.start_m + 1.0; d <= cfg.end_m + 300.0 + 1e-9; d += 1.0) {
    const glm::dvec3 p = def.point(ahead(def.frame(), d, 5.0, 0.0));
    walked += glm::length(p - prev);
    prev = p;
  }
  EXPECT_NEAR(walked, cfg.end_m + 300.0 - cfg.start_m, 1e-3);
  // Lateral offsets are unchanged by the bend.
  const glm::dvec3 a = def.point(ahead(def.frame(), 600.0, -30.0, 10.0));
  const glm::dvec3 b = def.point(ahead(def.frame(), 600.0, 30.0, 10.0));
  EXPECT_NEAR(glm::length(a - b), 60.0, 1e-9);
  // Heights are laid along the curve normal: a vertical edge stays straight and keeps its length.
  const glm::dvec3 foot = def.point(ahead(def.frame(), 700.0, 0.0, 0.0));
  const glm::dvec3 top = def.point(ahead(def.frame(), 700.0, 0.0, 80.0));
  EXPECT_NEAR(glm::length(top - foot), 80.0, 1e-9);
  // Degressive rises, progressive falls.
  EXPECT_GT(foot.z, 1.0);
  const Deformation prog(progressive(), frame_at({0, 0, 50}));
  EXPECT_LT(prog.point(ahead(prog.frame(), 450.0, 0.0, 0.0)).z, -1.0);
}

TEST(Deformation, DegenerateConfigsAreIdentity) {
  const BendFrame f = frame_at({10, 20, 30});
  PanoramaConfig equal = degressive();
  equal.end_m = equal.start_m;
  PanoramaConfig inverted = degressive();
  inverted.end_m = inverted.start_m - 50.0;
  PanoramaConfig nan_start = degressive();
  nan_start.start_m = std::nan("");
  PanoramaConfig no_points = degressive();
  no_points.control_points.clear();
  for (const PanoramaConfig& cfg : {equal, inverted, nan_start, no_points}) {
    const Deformation def(cfg, f);
    EXPECT_FALSE(def.enabled());
    const glm::dvec3 p = ahead(f, 500.0, 3.0, 7.0);
    EXPECT_NEAR(glm::length(def.point(p) - p), 0.0, 1e-9);
  }
  // Negative start is treated as 0.
  PanoramaConfig negative = degressive();
  negative.start_m = -40.0;
  EXPECT_DOUBLE_EQ(Deformation(negative, f).start_m(), 0.0);
  // Non-finite input maps to the camera's ground point.
  const Deformation def(degressive(), f);
  const glm::dvec3 q = def.point({std::nan(""), 0.0, 0.0});
  EXPECT_TRUE(finite(q));
  EXPECT_DOUBLE_EQ(q.x, 10.0);
  EXPECT_DOUBLE_EQ(q.z, 0.0);
  EXPECT_TRUE(finite(def.normal(q, {0, 0, 0})));
}

TEST(Deformation, FarFromTheOriginGivesTheSameBend) {
  const Deformation near(degressive(), frame_at({12.0, -7.0, 60.0}));
  const glm::dvec3 offset(50000.0, -50000.0, 0.0);
  const Deformation far(degressive(), frame_at(glm::dvec3(12.0, -7.0, 60.0) + offset));
  for (double d : {50.0, 300.0, 850.0, 1500.0}) {
    const glm::dvec3 p = ahead(near.frame(), d, 40.0, 25.0);
    EXPECT_NEAR(glm::length((far.point(p + offset) - offset) - near.point(p)), 0.0, 1e-6) << d;
  }
}

// Never NaN or infinity from the mapping, its normals or its inverse, on +-200 km and +-10 km.
TEST(Deformation, NoNanOrInfinityOnASweep) {
  std::size_t checked = 0;
  for (const PanoramaConfig& cfg : {degressive(), progressive()}) {
    for (double heading = -7.0; heading <= 7.0; heading += 1.3) {
      const Deformation def(cfg, frame_at({1e4, -3e3, 120.0}, heading));
      for (double d = -2e5; d <= 2e5; d += 997.0) {
        for (double h : {-1e4, -5.0, 0.0, 30.0, 1e4}) {
          const glm::dvec3 p = ahead(def.frame(), d, 0.37 * d, h);
          ASSERT_TRUE(finite(def.point(p)));
          ASSERT_TRUE(finite(def.normal(p, {0.2, -0.5, 0.7})));
          // The inverse: finite, and a true preimage (point(unbend(q)) == q, 1e-9 relative).
          const glm::dvec3 pre = def.unbend(p);
          ASSERT_TRUE(finite(pre)) << d << " " << h;
          const double scale = glm::length(p - def.frame().camera_enu) + 1.0;
          ASSERT_LT(glm::length(def.point(pre) - p), 1e-9 * scale) << d << " " << h;
          ++checked;
        }
      }
    }
  }
  EXPECT_GT(checked, 10000u);
}

TEST(Deformation, BentBoundsContainEveryBentPoint) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (const PanoramaConfig& cfg : {degressive(), progressive()}) {
    const Deformation def(cfg, frame_at({0, 0, 80}, 0.7));
    for (int box_i = 0; box_i < 300; ++box_i) {
      const glm::dvec3 lo(-1500 + 3000 * u01(rng), -1500 + 3000 * u01(rng), -5 + 10 * u01(rng));
      const glm::dvec3 size(5 + 400 * u01(rng), 5 + 400 * u01(rng), 150 * u01(rng));
      const Aabb box{lo, lo + size};
      const Aabb bent = def.bent_bounds(box);
      for (int k = 0; k < 200; ++k) {
        const glm::dvec3 p = lo + glm::dvec3(u01(rng), u01(rng), u01(rng)) * size;
        const glm::dvec3 q = def.point(p);
        ASSERT_TRUE(q.x >= bent.min.x - 1e-9 && q.x <= bent.max.x + 1e-9 &&
                    q.y >= bent.min.y - 1e-9 && q.y <= bent.max.y + 1e-9 &&
                    q.z >= bent.min.z - 1e-9 && q.z <= bent.max.z + 1e-9)
            << "box " << box_i << " point " << k;
      }
    }
  }
}

// --- The inverse: unbend() ---

double round_trip_error(const Deformation& def, const glm::dvec3& p) {
  return glm::length(def.unbend(def.point(p)) - p);
}

// unbend(point(p)) == p on the shipped presets at view angles 0..90, over the near city, and
// point(unbend(q)) == q for bent points on the sheet and off it (every answer is a preimage).
TEST(DeformationInverse, RoundTripsOnTheShippedPresets) {
  struct Case {
    const char* file;
    double heading_rad;
  };
  const Case cases[] = {
      {"degressive.json", 0.3}, {"progressive.json", -2.1}, {"view_angle_table.json", 4.0}};
  const double alphas[] = {0.0, 10.0, 25.0, 40.0, 55.0, 70.0, 80.0, 90.0};
  const double laterals[] = {-500.0, -137.0, 0.0, 260.0, 500.0};
  const double heights[] = {0.0, 3.0, 25.0, 80.0, 140.0, 200.0};
  double worst_unbend = 0.0, worst_point = 0.0, worst_curvature = 0.0;
  std::size_t checked = 0;
  for (const Case& c : cases) {
    auto set = load_preset_set(test::source_dir() + "/routes/presets/" + c.file);
    ASSERT_TRUE(set.ok()) << c.file;
    for (double alpha : alphas) {
      const BendFrame f = BendFrame::from_compass({2500.0, -1800.0, 47.0}, c.heading_rad, 12.0);
      const Deformation def(interpolate(*set, Degrees(alpha)), f);
      ASSERT_TRUE(def.enabled()) << c.file << " alpha " << alpha;
      worst_curvature = std::max(worst_curvature, def.curve().max_curvature());
      for (double d = 0.0; d <= 3000.0; d += 10.0) {
        for (double l : laterals) {
          for (double h : heights) {
            const glm::dvec3 p = ahead(f, d, l, f.ground_z_m + h);
            const double e = round_trip_error(def, p);
            worst_unbend = std::max(worst_unbend, e);
            ASSERT_LT(e, 1e-6) << c.file << " alpha " << alpha << " d " << d << " l " << l << " h "
                               << h;
            // A bent point on (or, for the f < s, u < 0 part, under) the sheet.
            const glm::dvec3 q = def.point(p) + glm::dvec3(0.0, 0.0, 0.5 * h - 20.0);
            const double back = glm::length(def.point(def.unbend(q)) - q);
            worst_point = std::max(worst_point, back);
            ASSERT_LT(back, 1e-6) << c.file << " alpha " << alpha << " d " << d;
            ++checked;
          }
        }
      }
    }
  }
  std::printf(
      "[ inverse  ] %zu points; worst |unbend(point(p)) - p| = %.3g m, "
      "worst |point(unbend(q)) - q| = %.3g m (max curvature %.3g 1/m)\n",
      checked, worst_unbend, worst_point, worst_curvature);
  RecordProperty("worst_unbend_error_m", std::to_string(worst_unbend));
  RecordProperty("worst_point_error_m", std::to_string(worst_point));
  EXPECT_GT(checked, 100000u);
}

// Near the sheet the inverse is exact also below the ground and well above the roofs (the
// bend radius of the shipped presets is kilometres).
// Near the sheet the inverse is exact also below the ground and well above the roofs: for
// every h on the side of the sheet away from the bend's centre, and up to 0.9 of the bend
// radius towards it (beyond the centre of curvature point() itself folds: no inverse exists).
TEST(DeformationInverse, ExactNearTheSheet) {
  const double heights[] = {-50.0, -10.0, 0.0, 120.0, 250.0, 500.0};
  for (const PanoramaConfig& cfg : {degressive(), progressive()}) {
    const Deformation def(cfg, frame_at({-300.0, 40.0, 90.0}, 1.1));
    const ArcLengthCurve& c = def.curve();
    double up = 0.0, down = 0.0;  // max curvature turning up (centre above) and down
    for (double a = 0.0; a + 1.0 <= c.length(); a += 1.0) {
      up = std::max(up, c.angle(a + 1.0) - c.angle(a));
      down = std::max(down, c.angle(a) - c.angle(a + 1.0));
    }
    double worst = 0.0;
    std::size_t checked = 0;
    for (double h : heights) {
      if (h * up >= 0.9 || -h * down >= 0.9) continue;
      for (double d = -100.0; d <= 3000.0; d += 3.1, ++checked)
        worst = std::max(worst, round_trip_error(def, ahead(def.frame(), d, -42.0, h)));
    }
    EXPECT_LT(worst, 1e-6) << cfg.end_m;
    EXPECT_GE(checked, 5u * 1000u) << cfg.end_m;  // 500 m: only the downward bend
  }
}

// Inside a strongly curved bend (a hook: radius ~100 m, turned ~180 degrees) points far from
// the sheet have several preimages; unbend takes the one with the smallest |h|, the point of
// the sheet's profile nearest to q. Checked against a brute-force distance to the profile.
TEST(DeformationInverse, PicksTheNearestPreimageInAStrongBend) {
  const PanoramaConfig hook{
      {{0, 0}, {0.5, 0}, {1.0, 0.5}, {0.5, 1.0}, {0.0, 1.0}}, 100.0, 400.0, {}};
  const Deformation def(hook, frame_at({0, 0, 0}, 0.0));
  ASSERT_TRUE(def.enabled());
  const ArcLengthCurve& c = def.curve();
  ASSERT_GT(c.max_curvature() * 150.0, 1.0);  // the grid reaches past the centre of curvature
  const glm::dvec2 end_t = c.tangent(c.length()), end_n = c.normal(c.length());
  std::size_t ambiguous = 0;
  for (double f = def.start_m(); f <= def.start_m() + 400.0; f += 9.7) {
    for (double u = -150.0; u <= 400.0; u += 9.3) {
      const glm::dvec2 q(f - def.start_m(), u);
      double nearest = std::numeric_limits<double>::infinity();
      for (double a = 0.0; a <= c.length(); a += 0.25)
        nearest = std::min(nearest, glm::length(q - c.point(a)));
      const double t = glm::dot(q - c.point(c.length()), end_t);
      if (t > 0.0) nearest = std::min(nearest, std::abs(glm::dot(q - c.point(c.length()), end_n)));
      const glm::dvec2 dh = def.unbend_plane(f, u);
      EXPECT_LE(std::abs(dh.y), nearest + 1e-6) << "f " << f << " u " << u;
      EXPECT_LT(glm::length(def.bend_plane(dh.x, dh.y) - glm::dvec2(f, u)), 1e-6)
          << "f " << f << " u " << u;
      if (nearest * c.max_curvature() > 1.0) ++ambiguous;
    }
  }
  EXPECT_GT(ambiguous, 10u);
}

TEST(DeformationInverse, DegenerateCasesAreDefined) {
  const BendFrame f = frame_at({10, 20, 30});
  // Identity deformations invert to the identity, exactly.
  PanoramaConfig equal = degressive();
  equal.end_m = equal.start_m;
  PanoramaConfig nan_end = degressive();
  nan_end.end_m = std::numeric_limits<double>::infinity();
  PanoramaConfig no_points = degressive();
  no_points.control_points.clear();
  for (const Deformation& def : {Deformation(f), Deformation(equal, f), Deformation(nan_end, f),
                                 Deformation(no_points, f)}) {
    ASSERT_FALSE(def.enabled());
    for (double d : {-300.0, 0.0, 155.0, 2000.0}) {
      const glm::dvec3 q = ahead(f, d, -8.0, 33.0);
      EXPECT_EQ(def.unbend(q), q);
      EXPECT_EQ(def.unbend_plane(d, 33.0), glm::dvec2(d, 33.0));
    }
  }
  // Points at or behind the camera, and the rest of the focus zone, are unchanged, exactly.
  const Deformation def(degressive(), f);
  for (double d : {-2e5, -500.0, -1.0, 0.0, 10.0, def.start_m() - 1e-6}) {
    for (double h : {-1e4, -3.0, 0.0, 25.0, 1e4}) {
      const glm::dvec3 q = ahead(f, d, 17.0, h);
      EXPECT_EQ(def.unbend(q), q) << d;
    }
  }
  // Straight above (and below) the bend's start: the start, with h = u.
  EXPECT_NEAR(glm::length(def.unbend_plane(def.start_m(), 40.0) - glm::dvec2(def.start_m(), 40.0)),
              0.0, 1e-9);
  EXPECT_NEAR(
      glm::length(def.unbend_plane(def.start_m(), -40.0) - glm::dvec2(def.start_m(), -40.0)), 0.0,
      1e-9);
  // Coincident control points: the straight ground, so the identity again.
  const Deformation flat({{{0, 0}, {0, 0}, {0, 0}}, 50.0, 300.0, {}}, f);
  for (double d : {60.0, 200.0, 900.0})
    EXPECT_NEAR(glm::length(flat.unbend(ahead(f, d, 5.0, 12.0)) - ahead(f, d, 5.0, 12.0)), 0.0,
                1e-9);
  // Non-finite input maps to the camera's ground point, as point() does.
  const double nan = std::nan(""), inf = std::numeric_limits<double>::infinity();
  for (const glm::dvec3& bad : {glm::dvec3(nan, 0, 0), glm::dvec3(0, inf, 0),
                                glm::dvec3(0, 0, -inf), glm::dvec3(nan, nan, nan)}) {
    EXPECT_EQ(def.unbend(bad), glm::dvec3(10.0, 20.0, 0.0));
    EXPECT_EQ(Deformation(f).unbend(bad), glm::dvec3(10.0, 20.0, 0.0));
  }
  EXPECT_EQ(def.unbend_plane(nan, 1.0), glm::dvec2(0.0));
  EXPECT_EQ(def.unbend_plane(300.0, -inf), glm::dvec2(0.0));
}

}  // namespace
}  // namespace berann::panorama
