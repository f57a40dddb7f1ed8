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
  // worst move per step shrinks tenfold with a tenfold smaller step (0.1 deg, 0.01 deg).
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
  const double coarse = worst_move(0.1), fine = worst_move(0.01);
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
  std::string json;
  std::string message;  // exactly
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

// One preset with zones: s = 100, e = 500 (t 0.25 = 200 m ahead).
std::string zoned(const std::string& zones) {
  return R"({"presets": [{"view_angle_deg": 10, "start_m": 100, "end_m": 500,
                          "curve": [[0,0],[1,0]], "zones": )" +
         zones + "}]}";
}

TEST(StylizationZones, ShippedPresetsCarryG0NearAndCoarserFar) {
  for (const char* name : {"degressive.json", "progressive.json", "view_angle_table.json"}) {
    auto set = load_preset_set(preset_path(name));
    ASSERT_TRUE(set.ok()) << set.error().message;
    EXPECT_EQ(set->zone_loas, (std::vector<std::string>{"G0", "G1", "G2"})) << name;
    for (const double alpha : {0.0, 10.0, 25.0, 45.0, 80.0}) {
      const StylizationZones z = interpolate(*set, Degrees(alpha)).zones;
      ASSERT_EQ(z.count, 3);
      EXPECT_GT(z.edge_m[0] - z.half_blend_m[0], 30.0) << name << " at " << alpha;  // G0 near
      EXPECT_LT(z.edge_m[0] + z.half_blend_m[0], z.edge_m[1] - z.half_blend_m[1]);
      EXPECT_EQ(z.coordinate(0.0), 0.0);
      EXPECT_EQ(z.coordinate(1e6), 2.0);
    }
  }
}

// The zone coordinate ramps linearly across each blend and is flat inside the zones; the tags
// interpolate with alpha like the curve (in metres through s and e).
TEST(StylizationZones, CoordinateRampsAcrossBlendsAndTagsInterpolate) {
  auto set = parse_preset_set(
      R"({"presets": [
        {"view_angle_deg": 0, "start_m": 100, "end_m": 500, "curve": [[0,0],[1,0]],
         "zones": [{"to": [0.25, 0.05], "loa": "G0"}, {"from": [0.25, 0.05], "loa": "G1"}]},
        {"view_angle_deg": 40, "start_m": 100, "end_m": 500, "curve": [[0,0],[1,0]],
         "zones": [{"to": [0.75, 0.0], "loa": "G0"}, {"from": [0.75, 0.0], "loa": "G1"}]}]})",
      "z.json");
  ASSERT_TRUE(set.ok()) << set.error().message;
  const StylizationZones z0 = interpolate(*set, Degrees(0.0)).zones;
  EXPECT_DOUBLE_EQ(z0.edge_m[0], 200.0);
  EXPECT_DOUBLE_EQ(z0.half_blend_m[0], 20.0);
  EXPECT_EQ(z0.coordinate(179.0), 0.0);
  EXPECT_DOUBLE_EQ(z0.coordinate(190.0), 0.25);
  EXPECT_DOUBLE_EQ(z0.coordinate(200.0), 0.5);
  EXPECT_EQ(z0.coordinate(221.0), 1.0);
  EXPECT_TRUE(z0.reaches(0, 0.0, 185.0));
  EXPECT_FALSE(z0.reaches(1, 0.0, 180.0));
  EXPECT_TRUE(z0.reaches(1, 0.0, 181.0));  // the blend into G1 starts at 180 m
  EXPECT_TRUE(z0.inside_core(0, 0.0, 180.0));
  EXPECT_FALSE(z0.inside_core(0, 0.0, 181.0));
  EXPECT_TRUE(z0.inside_core(1, 220.0, 900.0));
  EXPECT_EQ(z0.coordinate(NAN), 0.0);  // defined: the first zone
  EXPECT_EQ(z0.coordinate(-INFINITY), 0.0);
  EXPECT_EQ(z0.coordinate(INFINITY), 1.0);
  EXPECT_TRUE(z0.reaches(1, 0.0, INFINITY));
  const StylizationZones z20 = interpolate(*set, Degrees(20.0)).zones;
  EXPECT_DOUBLE_EQ(z20.edge_m[0], 300.0);  // t 0.5
  EXPECT_DOUBLE_EQ(z20.half_blend_m[0], 10.0);
  const StylizationZones z40 = interpolate(*set, Degrees(40.0)).zones;  // delta 0: a step
  EXPECT_EQ(z40.coordinate(399.9), 0.0);
  EXPECT_EQ(z40.coordinate(400.0), 1.0);
  // Continuous in alpha while the blend has a width: no popping as the view angle changes
  // (0.01 degrees moves the edge 0.25 m; the blend is >= 5 m wide up to 30 degrees).
  double worst = 0.0;
  for (double a = 0.0; a < 30.0; a += 0.01) {
    const StylizationZones za = interpolate(*set, Degrees(a)).zones;
    const StylizationZones zb = interpolate(*set, Degrees(a + 0.01)).zones;
    for (double d = 150.0; d < 450.0; d += 2.5)
      worst = std::max(worst, std::fabs(zb.coordinate(d) - za.coordinate(d)));
  }
  EXPECT_LT(worst, 0.05);
}

TEST(StylizationZones, BadZonesNameFileFieldAndReason) {
  const BadPreset cases[] = {
      {zoned(R"([{"to": [0.2, 0.05], "loa": "G0"}, {"from": [0.3, 0.05], "loa": "G1"}])"),
       "x.json: presets[0].zones[1].from: leaves a gap: starts at t 0.3 but the zone before ends "
       "at 0.2"},
      {zoned(R"([{"to": [0.4, 0.05], "loa": "G0"}, {"from": [0.3, 0.05], "loa": "G1"}])"),
       "x.json: presets[0].zones[1].from: overlaps the zone before: starts at t 0.3, before its "
       "end 0.4"},
      {zoned(R"([{"to": [0.2, 0.05], "loa": "G0"}, {"from": [0.2, 0.1], "loa": "G1"}])"),
       "x.json: presets[0].zones[1].from: blend delta 0.1 differs from the zone before's 0.05 at "
       "their shared tag"},
      {zoned(R"([{"to": [0.25, 0.125], "loa": "G0"},
                 {"from": [0.25, 0.125], "to": [0.5, 0.25], "loa": "G1"},
                 {"from": [0.5, 0.25], "loa": "G2"}])"),
       "x.json: presets[0].zones[1]: its blends (delta 0.125 + 0.25) are larger than the zone "
       "(0.25 in t)"},
      {zoned(
           R"([{"to": [0.2, 0.05], "loa": "G0"}, {"from": [0.2, 0.05], "to": [0.1, 0.0], "loa": "G1"},
                 {"from": [0.1, 0.0], "loa": "G2"}])"),
       "x.json: presets[0].zones[1].to: must lie beyond \"from\" (t 0.1 <= 0.2)"},
      {zoned(
           R"([{"from": [0, 0], "to": [0.2, 0.05], "loa": "G0"}, {"from": [0.2, 0.05], "loa": "G1"}])"),
       "x.json: presets[0].zones[0].from: the first zone starts at the camera: no \"from\""},
      {zoned(
           R"([{"to": [0.2, 0.05], "loa": "G0"}, {"from": [0.2, 0.05], "to": [0.5, 0], "loa": "G1"}])"),
       "x.json: presets[0].zones[1].to: the last zone runs to the horizon: no \"to\""},
      {zoned(R"([{"to": [0.2, -0.05], "loa": "G0"}, {"from": [0.2, -0.05], "loa": "G1"}])"),
       "x.json: presets[0].zones[0].to[1]: blend half width delta must be >= 0, got -0.05"},
      {zoned(R"([{"to": [-0.5, 0], "loa": "G0"}, {"from": [-0.5, 0], "loa": "G1"}])"),
       "x.json: presets[0].zones[0].to[0]: t -0.5 puts the tag -100 m ahead, behind the camera"},
      {zoned(R"([{"to": [0.2, 0.05]}, {"from": [0.2, 0.05], "loa": "G1"}])"),
       "x.json: presets[0].zones[0].loa: missing"},
      {zoned(R"([])"), "x.json: presets[0].zones: expected 1 to 6 values, found 0"},
      {R"({"presets": [{"view_angle_deg": 10, "start_m": 100, "end_m": 500, "curve": [[0,0],[1,0]],
                        "zones": [{"loa": "G0"}]},
                       {"view_angle_deg": 20, "start_m": 100, "end_m": 500, "curve": [[0,0],[1,0]],
                        "zones": [{"loa": "G1"}]}]})",
       "x.json: presets[1].zones: LoAs differ from presets[0]'s (the zones of a set interpolate "
       "tag "
       "by tag)"},
      {R"({"presets": [{"view_angle_deg": 10, "start_m": 100, "end_m": 500, "curve": [[0,0],[1,0]],
                        "zones": [{"loa": "G0"}]},
                       {"view_angle_deg": 20, "start_m": 100, "end_m": 500, "curve": [[0,0],[1,0]]}]})",
       "x.json: presets[1]: every preset of a set has zones, or none has (presets[0] has them)"},
  };
  for (const BadPreset& tc : cases) {
    auto r = parse_preset_set(tc.json, "x.json");
    ASSERT_FALSE(r.ok()) << tc.json;
    EXPECT_EQ(r.error().message, tc.message) << tc.json;
  }
}

}  // namespace
}  // namespace berann::panorama
