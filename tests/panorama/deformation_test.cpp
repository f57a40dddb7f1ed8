#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>
#include <random>

#include "panorama/deformation.hpp"

namespace berann::panorama {
namespace {

PanoramaConfig degressive() {
  return {{{0, 0}, {0.3, 0}, {0.6, 0.05}, {0.85, 0.2}, {1.0, 0.45}}, 150.0, 900.0};
}
PanoramaConfig progressive() {
  return {{{0, 0}, {0.35, 0}, {0.7, -0.04}, {0.9, -0.12}, {1.0, -0.2}}, 60.0, 500.0};
}

BendFrame frame_at(const glm::dvec3& cam, double heading_rad = 0.3) {
  return BendFrame::from_heading(cam, heading_rad, 0.0);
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

}  // namespace
}  // namespace berann::panorama
