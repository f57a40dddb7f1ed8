#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>

#include <berann/panorama/arc_length_curve.hpp>
#include <berann/panorama/bspline.hpp>
#include <berann/panorama/curve_lut.hpp>

namespace berann::panorama {
namespace {

const std::vector<glm::dvec2> kDegressive = {
    {0, 0}, {0.3, 0}, {0.6, 0.05}, {0.85, 0.2}, {1.0, 0.45}};

TEST(BSpline, ClampedEndsAndStartTangent) {
  BSpline s(kDegressive);
  EXPECT_NEAR(glm::length(s.point(0.0) - kDegressive.front()), 0.0, 1e-12);
  EXPECT_NEAR(glm::length(s.point(1.0) - kDegressive.back()), 0.0, 1e-12);
  const glm::dvec2 d0 = glm::normalize(s.derivative(0.0));
  EXPECT_NEAR(d0.x, 1.0, 1e-12);
  EXPECT_NEAR(d0.y, 0.0, 1e-12);
  // The derivative agrees with finite differences of the points.
  for (double u : {0.1, 0.37, 0.5, 0.81}) {
    const glm::dvec2 fd = (s.point(u + 1e-6) - s.point(u - 1e-6)) / 2e-6;
    EXPECT_NEAR(glm::length(fd - s.derivative(u)), 0.0, 1e-5) << "u=" << u;
  }
}

TEST(ArcLengthCurve, PreservesArcLengthAndShape) {
  const BSpline spline(kDegressive);
  const double length = 750.0;
  ArcLengthCurve c(spline, length);
  EXPECT_DOUBLE_EQ(c.length(), length);
  EXPECT_LT(c.tolerance_rel(), 1e-7);
  // Brute force: the spline's arc length by a fine polyline, then the point at half length.
  const int n = 200000;
  std::vector<double> cum(n + 1, 0.0);
  for (int i = 0; i < n; ++i)
    cum[i + 1] =
        cum[i] + glm::length(spline.point(double(i + 1) / n) - spline.point(double(i) / n));
  const double scale = length / cum[n];
  for (double frac : {0.25, 0.5, 0.9}) {
    const auto it = std::lower_bound(cum.begin(), cum.end(), frac * cum[n]);
    const double u = double(it - cum.begin()) / n;
    const glm::dvec2 expected = scale * spline.point(u);  // starts at (0,0) heading +forward
    // The reference is quantised to 1/200000 of the parameter (about 4 mm here).
    EXPECT_NEAR(glm::length(c.point(frac * length) - expected), 0.0, 6e-3) << frac;
  }
  // Chords of a fine walk along arc length add up to the length (the sheet does not stretch).
  double walked = 0.0;
  for (int i = 0; i < 10000; ++i)
    walked += glm::length(c.point((i + 1) * length / 10000) - c.point(i * length / 10000));
  EXPECT_NEAR(walked, length, 1e-6 * length);
  // Starts at the origin, tangent to the ground; normal is the tangent turned left.
  EXPECT_NEAR(glm::length(c.point(0.0)), 0.0, 1e-12);
  EXPECT_NEAR(c.tangent(0.0).x, 1.0, 1e-12);
  for (double a : {0.0, 100.0, 400.0, 750.0}) {
    EXPECT_NEAR(glm::dot(c.tangent(a), c.normal(a)), 0.0, 1e-12);
    EXPECT_NEAR(glm::length(c.normal(a)), 1.0, 1e-12);
  }
  EXPECT_GT(c.max_curvature(), 0.0);
}

struct DegenerateCase {
  const char* name;
  std::vector<glm::dvec2> points;
  bool straight;
};

TEST(ArcLengthCurve, DegenerateControlPointsAreDefined) {
  const DegenerateCase cases[] = {
      {"all coincident", {{0, 0}, {0, 0}, {0, 0}, {0, 0}}, true},
      {"empty", {}, true},
      {"single", {{0, 0}}, true},
      {"collinear", {{0, 0}, {1, 0}, {2, 0}, {3, 0}}, true},
      {"repeated inner", {{0, 0}, {0.3, 0}, {0.3, 0}, {0.3, 0}, {1, 0.5}}, false},
      {"folds back", {{0, 0}, {1, 0}, {0.5, 0}, {0.2, 0}}, false},
      {"huge", {{0, 0}, {1e9, 0}, {2e9, 1e9}, {3e9, 3e9}}, false},
  };
  for (const DegenerateCase& tc : cases) {
    ArcLengthCurve c(BSpline(tc.points), 500.0);
    for (double a = -10.0; a <= 520.0; a += 7.0) {
      const glm::dvec2 p = c.point(a), n = c.normal(a);
      ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(n.x) &&
                  std::isfinite(n.y))
          << tc.name << " a=" << a;
    }
    if (tc.straight) {
      EXPECT_NEAR(c.point(250.0).x, 250.0, 1e-9) << tc.name;
      EXPECT_NEAR(c.point(250.0).y, 0.0, 1e-9) << tc.name;
    }
  }
  ArcLengthCurve zero(BSpline(kDegressive), 0.0);
  EXPECT_TRUE(std::isfinite(zero.point(1.0).x));
}

TEST(CurveLut, ErrorShrinksWithResolutionAndNodesAreExact) {
  ArcLengthCurve c(BSpline(kDegressive), 750.0);
  double previous = 1e9;
  for (int texels : {4, 16, 64, 256}) {
    const auto lut = build_curve_lut(c, texels);
    ASSERT_EQ(lut.size(), std::size_t(texels));
    double worst = 0.0;
    for (double a = 0.0; a <= 750.0; a += 0.37)
      worst = std::max(worst, glm::length(sample_lut(lut, 750.0, a).point - c.point(a)));
    EXPECT_LT(worst, previous) << texels;
    previous = worst;
    const double node = 750.0 * 1 / (texels - 1);
    EXPECT_NEAR(glm::length(sample_lut(lut, 750.0, node).point - c.point(node)), 0.0, 1e-3);
  }
  EXPECT_LT(previous, 0.05);  // 256 texels over 750 m: centimetres
  const auto arcs = build_arc_pieces(c);
  double worst = 0.0;
  for (double a = 0.0; a <= 750.0; a += 0.37)
    worst = std::max(worst, glm::length(sample_arcs(arcs, 750.0, a).point - c.point(a)));
  EXPECT_LT(worst, 0.5);
}

}  // namespace
}  // namespace berann::panorama
