#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>

#include <berann/panorama/deformation.hpp>
#include <berann/panorama/preset.hpp>
#include "support/test_data.hpp"

namespace berann::panorama {
namespace {

std::string preset_path(const char* name) {
  return test::source_dir() + "/routes/presets/" + name;
}

TEST(PresetSet, ShippedFilesLoad) {
  for (const char* name : {"degressive.json", "progressive.json", "view_angle_table.json"}) {
    auto set = load_preset_set(preset_path(name));
    ASSERT_TRUE(set.ok()) << set.error().message;
    EXPECT_FALSE(set->presets.empty());
    EXPECT_GT(set->max_curvature_per_m(), 1e-4) << name;
    EXPECT_LT(set->max_curvature_per_m(), 0.05) << name;
  }
}

TEST(PresetSet, InterpolationExactAtPresetsAndContinuousBetween) {
  auto set = load_preset_set(preset_path("view_angle_table.json"));
  ASSERT_TRUE(set.ok());
  for (const Preset& p : set->presets) {
    const PanoramaConfig c = interpolate(*set, p.view_angle);
    EXPECT_DOUBLE_EQ(c.start_m, p.start_m);
    EXPECT_DOUBLE_EQ(c.end_m, p.end_m);
    for (std::size_t k = 0; k < p.control_points.size(); ++k) {
      EXPECT_DOUBLE_EQ(c.control_points[k].x, p.control_points[k].x);
      EXPECT_DOUBLE_EQ(c.control_points[k].y, p.control_points[k].y);
    }
  }
  // Continuity: the far point moves in proportion to the change of alpha (no jump): the
  // worst move per step shrinks tenfold with a tenfold smaller step.
  const BendFrame f = BendFrame::from_compass({0, 0, 100}, 0.0, 0.0);
  auto worst_move = [&](double step) {
    glm::dvec3 prev = Deformation(interpolate(*set, Degrees(0.0)), f).point({0, 1200, 0});
    double worst = 0.0;
    for (double a = step; a <= 90.0; a += step) {
      const glm::dvec3 p = Deformation(interpolate(*set, Degrees(a)), f).point({0, 1200, 0});
      worst = std::max(worst, glm::length(p - prev));
      prev = p;
    }
    return worst;
  };
  const double coarse = worst_move(0.05), fine = worst_move(0.005);
  EXPECT_GT(coarse, 0.0);
  EXPECT_LT(fine, 0.15 * coarse) << "coarse " << coarse << " m, fine " << fine << " m";
  EXPECT_LT(coarse, 5.0);
  // Halfway between two presets is the mean.
  const Degrees halfway(0.5 *
                        (set->presets[0].view_angle.value + set->presets[1].view_angle.value));
  const PanoramaConfig mid = interpolate(*set, halfway);
  EXPECT_DOUBLE_EQ(mid.start_m, 0.5 * (set->presets[0].start_m + set->presets[1].start_m));
}

TEST(PresetSet, ViewAnglesOutsideTheTableClamp) {
  auto set = load_preset_set(preset_path("progressive.json"));
  ASSERT_TRUE(set.ok());
  const auto& first = set->presets.front();
  const auto& last = set->presets.back();
  EXPECT_DOUBLE_EQ(interpolate(*set, Degrees(0.0)).start_m, first.start_m);
  EXPECT_DOUBLE_EQ(interpolate(*set, Degrees(-30.0)).start_m, first.start_m);
  EXPECT_DOUBLE_EQ(interpolate(*set, Degrees(90.0)).start_m, last.start_m);
  EXPECT_DOUBLE_EQ(interpolate(*set, Degrees(720.0)).start_m, last.start_m);
  EXPECT_DOUBLE_EQ(interpolate(*set, Degrees(std::nan(""))).start_m, first.start_m);
  EXPECT_TRUE(interpolate(PresetSet{}, Degrees(10.0)).control_points.empty());
}

struct BadPreset {
  const char* json;
  const char* message;  // exactly
};

TEST(PresetSet, BadFilesNameFileFieldAndReason) {
  const BadPreset cases[] = {
      {"{",
       "x.json: not valid JSON (parse error at line 1, column 2: syntax error while parsing object "
       "key - unexpected end of input; expected string literal)"},
      {"[]", "x.json: expected an object, found an array"},
      {R"({"presets": []})", "x.json: presets: expected at least 1 value, found 0"},
      {R"({"presets": {}})", "x.json: presets: expected an array, found an object"},
      {R"({"presets": [7]})", "x.json: presets[0]: expected an object, found a number"},
      {R"({"presets": [{"start_m": 1, "end_m": 2, "curve": [[0,0],[1,0]]}]})",
       "x.json: presets[0].view_angle_deg: missing"},
      {R"({"presets": [{"view_angle_deg": "ten", "start_m": 1, "end_m": 2}]})",
       "x.json: presets[0].view_angle_deg: expected a number, found a string"},
      {R"({"presets": [{"view_angle_deg": 95, "start_m": 1, "end_m": 2}]})",
       "x.json: presets[0].view_angle_deg: must be in [0, 90], found 95"},
      {R"({"presets": [{"view_angle_deg": 10, "start_m": 60, "end_m": 40}]})",
       "x.json: presets[0].end_m: must be greater than start_m (40 <= 60)"},
      {R"({"presets": [{"view_angle_deg": 10, "start_m": 60, "end_m": 60}]})",
       "x.json: presets[0].end_m: must be greater than start_m (60 <= 60)"},
      {R"({"presets": [{"view_angle_deg": 10, "start_m": -5, "end_m": 60}]})",
       "x.json: presets[0].start_m: must be >= 0, found -5"},
      {R"({"presets": [{"view_angle_deg": 10, "start_m": 5, "end_m": 60}]})",
       "x.json: presets[0].curve: missing"},
      {R"({"presets": [{"view_angle_deg": 10, "start_m": 5, "end_m": 60, "curve": [[0,0]]}]})",
       "x.json: presets[0].curve: expected 2 to 16 values, found 1"},
      {R"({"presets": [{"view_angle_deg": 10, "start_m": 5, "end_m": 60, "curve": [[0,0],[1]]}]})",
       "x.json: presets[0].curve[1]: expected 2 values, found 1"},
      {R"({"presets": [{"view_angle_deg": 10, "start_m": 5, "end_m": 60, "curve": [[0,0],[1,"up"]]}]})",
       "x.json: presets[0].curve[1][1]: expected a number, found a string"},
      {R"({"presets": [{"view_angle_deg": 10, "start_m": 5, "end_m": 60, "curve": [[1,0],[2,0]]}]})",
       "x.json: presets[0].curve[0]: must be [0, 0] (the bend starts on the ground at s)"},
      {R"({"presets": [{"view_angle_deg": 10, "start_m": 5, "end_m": 60, "curve": [[0,0],[1,0.3]]}]})",
       "x.json: presets[0].curve[1]: must be [f > 0, 0] so the curve starts tangent to the ground, "
       "got [1, 0.3]"},
      {R"({"presets": [{"view_angle_deg": 30, "start_m": 5, "end_m": 60, "curve": [[0,0],[1,0]]},
                       {"view_angle_deg": 20, "start_m": 5, "end_m": 60, "curve": [[0,0],[1,0]]}]})",
       "x.json: presets[1].view_angle_deg: must increase (20 after 30)"},
      {R"({"presets": [{"view_angle_deg": 10, "start_m": 5, "end_m": 60, "curve": [[0,0],[1,0]]},
                       {"view_angle_deg": 20, "start_m": 5, "end_m": 60, "curve": [[0,0],[1,0],[2,1]]}]})",
       "x.json: presets[1].curve: 3 points, but presets[0] has 2 (presets of one set interpolate "
       "point by point)"},
      {R"({"name": 3, "presets": []})", "x.json: name: expected a string, found a number"},
  };
  for (const BadPreset& tc : cases) {
    auto r = parse_preset_set(tc.json, "x.json");
    ASSERT_FALSE(r.ok()) << tc.json;
    EXPECT_EQ(r.error().message, tc.message) << tc.json;
  }
  auto missing = load_preset_set("/nonexistent/presets.json");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("/nonexistent/presets.json"), std::string::npos);
}

}  // namespace
}  // namespace berann::panorama
