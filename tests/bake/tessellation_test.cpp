#include <gtest/gtest.h>

#include <cmath>

#include <berann/panorama/arc_length_curve.hpp>
#include <berann/panorama/bspline.hpp>
#include <berann/panorama/preset.hpp>
#include "bake/bake_pipeline.hpp"
#include "bake/geometry/tessellation.hpp"
#include "support/test_data.hpp"

namespace berann::bake {
namespace {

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
  const double rad_per_px = 50.0 * 3.14159265358979 / 180.0 / 720.0;
  double worst_px = 0.0;
  for (const auto& file : files) {
    auto set = panorama::load_preset_set(file);
    ASSERT_TRUE(set.ok());
    for (const auto& p : set->presets) {
      const double length = p.end_m - p.start_m;
      const panorama::ArcLengthCurve curve(panorama::BSpline(p.control_points), length);
      for (int i = 0; i < 2000; ++i) {
        const double u = length * i / 2000.0;
        const double h = 0.25;
        const double kappa = std::abs(curve.angle(u + h) - curve.angle(u)) / h;
        const double px = sag_m(budget->max_edge_m, kappa) / (p.start_m + u) / rad_per_px;
        worst_px = std::max(worst_px, px);
      }
    }
  }
  EXPECT_LE(worst_px, 0.5 * 1.05);
  EXPECT_GE(worst_px, 0.5 * 0.8);  // and not much stricter than needed
  EXPECT_GT(budget->quantization_m, 0.0);
}

TEST(Tessellation, MissingPresetFileIsAnErrorNamingIt) {
  auto budget = tessellation_budget_from_presets({"/nonexistent/preset.json"});
  ASSERT_FALSE(budget.ok());
  EXPECT_NE(budget.error().message.find("/nonexistent/preset.json"), std::string::npos);
}

}  // namespace
}  // namespace berann::bake
