#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include <berann/panorama/arc_length_curve.hpp>
#include <berann/panorama/bspline.hpp>
#include <berann/panorama/preset.hpp>
#include "bake/bake_pipeline.hpp"
#include "bake/geometry/tessellation.hpp"
#include "support/test_data.hpp"

namespace berann::bake {
namespace {

// The largest sag (px at 720 px, 50 deg vfov) of a chord `edge_m` anywhere on the preset's
// bend from `nearest_m` ahead on, checked at a finer step than the budget's.
double worst_sag_px(const panorama::Preset& p, double edge_m, double nearest_m = 0.0) {
  const double rad_per_px = 50.0 * 3.14159265358979 / 180.0 / 720.0;
  const double length = p.end_m - p.start_m;
  const panorama::ArcLengthCurve curve(panorama::BSpline(p.control_points), length);
  double worst = 0.0;
  for (int i = 0; i < 2000; ++i) {
    const double u = length * i / 2000.0;
    if (p.start_m + u < nearest_m) continue;
    const double h = 0.25;
    const double kappa = std::abs(curve.angle(u + h) - curve.angle(u)) / h;
    worst = std::max(worst, sag_m(edge_m, kappa) / (p.start_m + u) / rad_per_px);
  }
  return worst;
}

TEST(Tessellation, SagOfAChordOnACircle) {
  // Exact sag of a chord a on radius R: R - sqrt(R^2 - a^2/4); a^2/(8R) is its first term.
  for (double radius : {50.0, 200.0, 1000.0}) {
    for (double chord : {1.0, 5.0, 20.0}) {
      const double exact = radius - std::sqrt(radius * radius - chord * chord / 4.0);
      // a / R <= 0.4 here: the first term is within 2%.
      EXPECT_NEAR(sag_m(chord, 1.0 / radius), exact, 0.02 * exact) << radius << " " << chord;
    }
  }
}

// The budget from the shipped presets keeps every chord of max_edge_m under 0.5 px wherever
// it lies on any shipped bend (checked against the curve at a finer step than the budget's).
TEST(Tessellation, ShippedPresetBudgetKeepsSagUnderHalfAPixel) {
  const auto files = shipped_preset_paths(test::source_dir());
  auto budget = tessellation_budget_from_presets(files);
  ASSERT_TRUE(budget.ok()) << budget.error().message;
  ASSERT_GT(budget->max_edge_m, 1.0);
  ASSERT_LT(budget->max_edge_m, 200.0);
  double worst_px = 0.0;
  for (const auto& file : files) {
    auto set = panorama::load_preset_set(file);
    ASSERT_TRUE(set.ok());
    for (const auto& p : set->presets)
      worst_px = std::max(worst_px, worst_sag_px(p, budget->max_edge_m));
  }
  EXPECT_LE(worst_px, 0.5 * 1.05);
  EXPECT_GE(worst_px, 0.5 * 0.8);  // and not much stricter than needed
  EXPECT_GT(budget->quantization_m, 0.0);
}

// The LoAs the shipped zones draw only from some distance on (G1, G2) get the budget of the
// bend from there: every chord of their max edge still sags under half a pixel wherever the
// LoA can be drawn (its zone start minus the blend, on every shipped preset), and the edge is
// longer than the global one, the farther LoA's the longest.
TEST(Tessellation, ZonedLoasGetTheBudgetOfWhereTheyAreDrawn) {
  const auto files = shipped_preset_paths(test::source_dir());
  auto budget = tessellation_budget_from_presets(files);
  ASSERT_TRUE(budget.ok()) << budget.error().message;
  ASSERT_EQ(budget->loa_edges.size(), 2u);
  EXPECT_EQ(budget->max_edge_for("G0"), budget->max_edge_m);
  const auto& g1 = budget->loa_edges[0];
  const auto& g2 = budget->loa_edges[1];
  EXPECT_EQ(g1.loa, "G1");
  EXPECT_EQ(g2.loa, "G2");
  EXPECT_GT(g1.max_edge_m, 1.2 * budget->max_edge_m);
  EXPECT_TRUE(g2.max_edge_m == 0.0 || g2.max_edge_m >= g1.max_edge_m);
  EXPECT_LT(g1.nearest_m, g2.nearest_m);
  for (const auto& e : budget->loa_edges) {
    if (e.max_edge_m == 0.0) continue;
    double worst_px = 0.0;
    for (const auto& file : files) {
      auto set = panorama::load_preset_set(file);
      ASSERT_TRUE(set.ok());
      for (const auto& p : set->presets) {
        if (!set->zone_loas.empty() && p.zone_tags.size() + 1 == set->zone_loas.size()) {
          const std::size_t k = e.loa == "G1" ? 0 : 1;  // the tag the LoA's zone starts at
          EXPECT_GE(p.start_m + (p.zone_tags[k].t - p.zone_tags[k].delta) * (p.end_m - p.start_m),
                    e.nearest_m - 1e-6);
        }
        worst_px = std::max(worst_px, worst_sag_px(p, e.max_edge_m, e.nearest_m));
      }
    }
    EXPECT_LE(worst_px, 0.5 * 1.05) << e.loa;
    std::printf(
        "[ tessellation ] %s from %.0f m ahead: max edge %.2f m (global %.2f m), worst sag %.3f "
        "px\n",
        e.loa.c_str(), e.nearest_m, e.max_edge_m, budget->max_edge_m, worst_px);
  }
}

TEST(Tessellation, MissingPresetFileIsAnErrorNamingIt) {
  auto budget = tessellation_budget_from_presets({"/nonexistent/preset.json"});
  ASSERT_FALSE(budget.ok());
  EXPECT_NE(budget.error().message.find("/nonexistent/preset.json"), std::string::npos);
}

}  // namespace
}  // namespace berann::bake
