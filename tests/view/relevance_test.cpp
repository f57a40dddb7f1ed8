#include <berann/view/relevance.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include <glm/geometric.hpp>

#include <berann/panorama/preset.hpp>
#include <berann/view/follow_camera.hpp>

#include "support/test_data.hpp"

namespace berann {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

RelevanceStyle shipped_style() {
  auto style = load_relevance_style(test::source_dir() + "/routes/styles/relevance.json");
  EXPECT_TRUE(style.ok()) << style.error().message;
  return style.ok() ? *style : RelevanceStyle{};
}

SceneFeature building(glm::dvec2 c, double height_m, double area_m2 = 400.0) {
  SceneFeature f;
  f.feature_class = FeatureClass::building;
  f.centroid_enu = glm::vec3(c, 0.0);
  f.height_m = static_cast<float>(height_m);
  f.area_m2 = static_cast<float>(area_m2);
  return f;
}

// Feature 0 is "none"; the others get their index as id.
Scene scene_of(std::vector<SceneFeature> features) {
  Scene scene;
  scene.features.push_back(SceneFeature{});
  for (SceneFeature& f : features) scene.features.push_back(std::move(f));
  for (std::size_t i = 0; i < scene.features.size(); ++i)
    scene.features[i].id = static_cast<std::uint32_t>(i);
  return scene;
}

RoutePolyline polyline(std::vector<glm::dvec2> points) {
  RoutePolyline r;
  r.pos_enu = std::move(points);
  for (std::size_t i = 0; i < r.pos_enu.size(); ++i)
    r.s_m.push_back(i == 0 ? 0.0 : r.s_m.back() + glm::length(r.pos_enu[i] - r.pos_enu[i - 1]));
  return r;
}

// North from (0, 0) for 1 km, a point every 10 m.
RoutePolyline north_route() {
  std::vector<glm::dvec2> points;
  for (int i = 0; i <= 100; ++i) points.emplace_back(0.0, 10.0 * i);
  return polyline(points);
}

// The eye 150 m south of the route's start, 60 m up, looking north at 30 degrees; the bend of
// the view-angle table at that angle (or none).
struct View {
  Camera camera;
  panorama::Deformation bend{panorama::BendFrame{}};
  explicit View(bool bent = false, glm::dvec3 eye = {0.0, -150.0, 60.0}, double alpha = 30.0) {
    camera.position_enu = eye;
    camera.compass_rad = 0.0;
    camera.view_angle = Degrees(alpha);
    bend_for(bent, alpha);
  }
  // The view's follow camera looking north at `look_at` on the ground.
  View(glm::dvec2 look_at, double alpha) {
    camera = place_follow_camera(glm::dvec3(look_at, 0.0), 0.0, Degrees(alpha), {1280, 720});
    bend_for(true, alpha);
  }
  void bend_for(bool bent, double alpha) {
    const auto frame = panorama::BendFrame::from_compass(camera.position_enu, 0.0, 0.0);
    bend.reset_identity(frame);
    if (bent) {
      auto set =
          panorama::load_preset_set(test::source_dir() + "/routes/presets/view_angle_table.json");
      EXPECT_TRUE(set.ok());
      bend.reset(panorama::interpolate(*set, Degrees(alpha)), frame);
    }
  }
};

void expect_all_finite_in_range(const std::vector<FeatureAppearance>& out) {
  for (std::size_t j = 0; j < out.size(); ++j) {
    const FeatureAppearance& a = out[j];
    for (const float v : {a.relevance, a.occluder, a.height_scale, a.fade, a.emphasis}) {
      EXPECT_TRUE(std::isfinite(v)) << "feature " << j;
      EXPECT_GE(v, 0.0f) << "feature " << j;
      EXPECT_LE(v, 1.0f) << "feature " << j;
    }
  }
}

TEST(RelevanceTrapezoid, WeightTable) {
  struct Case {
    std::array<double, 4> u;
    double x, w;
  };
  const Case cases[] = {
      {{0.2, 0.4, 0.6, 0.8}, 0.0, 0.0},   {{0.2, 0.4, 0.6, 0.8}, 0.2, 0.0},
      {{0.2, 0.4, 0.6, 0.8}, 0.3, 0.5},   {{0.2, 0.4, 0.6, 0.8}, 0.4, 1.0},
      {{0.2, 0.4, 0.6, 0.8}, 0.5, 1.0},   {{0.2, 0.4, 0.6, 0.8}, 0.6, 1.0},
      {{0.2, 0.4, 0.6, 0.8}, 0.75, 0.25}, {{0.2, 0.4, 0.6, 0.8}, 0.8, 0.0},
      {{0.2, 0.4, 0.6, 0.8}, 1.0, 0.0},   {{0.0, 0.0, 0.3, 0.7}, 0.0, 1.0},  // plateau from 0
      {{0.0, 0.0, 0.3, 0.7}, 0.5, 0.5},   {{0.5, 1.0, 1.0, 1.0}, 1.0, 1.0},  // plateau at 1
      {{0.5, 1.0, 1.0, 1.0}, 0.75, 0.5},  {{0.5, 0.5, 0.5, 0.5}, 0.5, 1.0},  // a spike
      {{0.5, 0.5, 0.5, 0.5}, 0.49, 0.0},  {{0.5, 0.5, 0.5, 0.5}, 0.51, 0.0},
      {{0.2, 0.4, 0.6, 0.8}, kNaN, 0.0},  {{0.0, 0.0, 1.0, 1.0}, -1.0, 0.0},
  };
  for (const Case& c : cases) {
    EXPECT_DOUBLE_EQ(trapezoid_weight(c.u, c.x), c.w)
        << "[" << c.u[0] << ", " << c.u[1] << ", " << c.u[2] << ", " << c.u[3] << "] at " << c.x;
  }
  // Smooth ramps: the same ends and midpoints, smoothstep between.
  const std::array<double, 4> u{0.0, 0.4, 0.6, 1.0};
  EXPECT_DOUBLE_EQ(trapezoid_weight(u, 0.2, RampShape::smooth), 0.5);
  EXPECT_DOUBLE_EQ(trapezoid_weight(u, 0.1, RampShape::smooth), 0.15625);
  EXPECT_DOUBLE_EQ(trapezoid_weight(u, 0.5, RampShape::smooth), 1.0);
  // A rule mixes low and high with the weight.
  RelevanceRule rule;
  rule.trapezoid = {0.2, 0.4, 0.6, 0.8};
  rule.low = 1.0;
  rule.high = 0.25;
  EXPECT_DOUBLE_EQ(rule.value(0.0), 1.0);
  EXPECT_DOUBLE_EQ(rule.value(0.3), 0.625);
  EXPECT_DOUBLE_EQ(rule.value(0.5), 0.25);
}

TEST(RelevanceStyleFile, ShippedFileLoads) {
  const RelevanceStyle style = shipped_style();
  EXPECT_FALSE(style.rules_for(FeatureClass::building).empty());
  for (const RelevanceRule& r : style.rules_for(FeatureClass::landmark))
    EXPECT_NE(r.property, RelevanceRule::Property::height_scale) << "landmarks are never lowered";
  // The header's defaults are the shipped values.
  const RelevanceParams d, &p = style.params;
  EXPECT_EQ(p.view.weight, d.view.weight);
  EXPECT_EQ(p.view.near_m, d.view.near_m);
  EXPECT_EQ(p.view.far_m, d.view.far_m);
  EXPECT_EQ(p.view.distance_weight_at_0_deg, d.view.distance_weight_at_0_deg);
  EXPECT_EQ(p.view.distance_weight_at_90_deg, d.view.distance_weight_at_90_deg);
  EXPECT_EQ(p.corridor.full_m, d.corridor.full_m);
  EXPECT_EQ(p.corridor.zero_m, d.corridor.zero_m);
  EXPECT_EQ(p.corridor.behind_m, d.corridor.behind_m);
  EXPECT_EQ(p.corridor.ahead_m, d.corridor.ahead_m);
  EXPECT_EQ(p.regions.falloff_m, d.regions.falloff_m);
  EXPECT_EQ(p.regions.destination_radius_m, d.regions.destination_radius_m);
  EXPECT_EQ(p.regions.poi_radius_m, d.regions.poi_radius_m);
  EXPECT_EQ(p.regions.poi_weight, d.regions.poi_weight);
  EXPECT_EQ(p.occlusion.ahead_m, d.occlusion.ahead_m);
  EXPECT_EQ(p.occlusion.samples, d.occlusion.samples);
  EXPECT_EQ(p.occlusion.lateral_margin_m, d.occlusion.lateral_margin_m);
  EXPECT_EQ(p.occlusion.cover_m, d.occlusion.cover_m);
  EXPECT_EQ(p.occlusion.max_range_m, d.occlusion.max_range_m);
  const RegionOfInterest dest = destination_region(style.params, {5.0, 6.0});
  EXPECT_EQ(dest.center_enu, glm::dvec2(5.0, 6.0));
  EXPECT_DOUBLE_EQ(dest.radius_m, 60.0);
  EXPECT_DOUBLE_EQ(poi_region(style.params, {}).weight, 0.7);
}

struct BadStyle {
  const char* json;
  const char* message;  // exactly
};

TEST(RelevanceStyleFile, BadFilesNameFileFieldAndReason) {
  const BadStyle cases[] = {
      {"{",
       "x.json: not valid JSON (parse error at line 1, column 2: syntax error while parsing "
       "object key - unexpected end of input; expected string literal)"},
      {"[]", "x.json: expected an object, found an array"},
      {"{}", "x.json: classes: missing"},
      {R"({"classes": [], "x": 1})",
       "x.json: x: unknown member (expected one of name, "
       "description, relevance, classes)"},
      {R"({"classes": []})", "x.json: classes: expected an object, found an array"},
      {R"({"classes": {"building": {}}})",
       "x.json: classes.building: expected an array, found an object"},
      {R"({"classes": {"building": [3]}})",
       "x.json: classes.building[0]: expected an object, found a number"},
      {R"({"classes": {"building": [{"property": "fade", "input": "relevance",
           "trapezoid": [0, 0, 1, 1], "low": 0, "high": 1, "blnd": "smooth"}]}})",
       "x.json: classes.building[0].blnd: unknown member (expected one of property, input, "
       "trapezoid, low, high, blend)"},
      {R"({"classes": {"building": [{"input": "relevance", "trapezoid": [0, 0, 1, 1],
           "low": 0, "high": 1}]}})",
       "x.json: classes.building[0].property: missing"},
      {R"({"classes": {"building": [{"property": "hight", "input": "relevance",
           "trapezoid": [0, 0, 1, 1], "low": 0, "high": 1}]}})",
       "x.json: classes.building[0].property: expected one of height_scale, fade, emphasis, "
       "found \"hight\""},
      {R"({"classes": {"building": [{"property": "fade", "input": 2,
           "trapezoid": [0, 0, 1, 1], "low": 0, "high": 1}]}})",
       "x.json: classes.building[0].input: expected one of relevance, occluder, found a number"},
      {R"({"classes": {"building": [{"property": "fade", "input": "relevance",
           "trapezoid": [0, 0, 1, 1], "low": 0, "high": 1, "blend": "cubic"}]}})",
       "x.json: classes.building[0].blend: expected one of linear, smooth, found \"cubic\""},
      {R"({"classes": {"building": [{"property": "fade", "input": "relevance",
           "trapezoid": [0, 0, 1], "low": 0, "high": 1}]}})",
       "x.json: classes.building[0].trapezoid: expected 4 values, found 3"},
      {R"({"classes": {"building": [{"property": "fade", "input": "relevance",
           "trapezoid": [0, 0, 1, "1"], "low": 0, "high": 1}]}})",
       "x.json: classes.building[0].trapezoid[3]: expected a number, found a string"},
      {R"({"classes": {"building": [{"property": "fade", "input": "relevance",
           "trapezoid": [0, 0, 1.5, 2], "low": 0, "high": 1}]}})",
       "x.json: classes.building[0].trapezoid[2]: must be in [0, 1], found 1.5"},
      {R"({"classes": {"building": [{"property": "fade", "input": "relevance",
           "trapezoid": [0.5, 0.2, 1, 1], "low": 0, "high": 1}]}})",
       "x.json: classes.building[0].trapezoid: must be ordered u0 <= u1 <= u2 <= u3, found "
       "[0.5, 0.2, 1, 1]"},
      {R"({"classes": {"building": [{"property": "height_scale", "input": "occluder",
           "trapezoid": [0, 0, 1, 1], "low": 1, "high": -0.5}]}})",
       "x.json: classes.building[0].high: must be in [0, 1], found -0.5"},
      {R"({"classes": {"building": [{"property": "fade", "input": "relevance",
           "trapezoid": [0, 0, 1, 1], "low": "none", "high": 1}]}})",
       "x.json: classes.building[0].low: expected a number, found a string"},
      {R"({"classes": {"street": [], "landmark": [{"property": "fade", "input": "relevance",
           "trapezoid": [0, 0, 1, 1], "low": 0}]}})",
       "x.json: classes.landmark[0].high: missing"},
      {R"({"relevance": [], "classes": {}})",
       "x.json: relevance: expected an object, found an array"},
      {R"({"relevance": {"veiw": {}}, "classes": {}})",
       "x.json: relevance.veiw: unknown member (expected one of view, corridor, regions, "
       "occlusion)"},
      {R"({"relevance": {"view": {"near_m": 500, "far_m": 200}}, "classes": {}})",
       "x.json: relevance.view.far_m: must be greater than near_m (200 <= 500)"},
      {R"({"relevance": {"view": {"weight": 1.2}}, "classes": {}})",
       "x.json: relevance.view.weight: must be in [0, 1], found 1.2"},
      {R"({"relevance": {"corridor": {"full_m": 50, "zero_m": 30}}, "classes": {}})",
       "x.json: relevance.corridor.zero_m: must be at least full_m (30 < 50)"},
      {R"({"relevance": {"corridor": {"behind_m": -1}}, "classes": {}})",
       "x.json: relevance.corridor.behind_m: must be in [0, 1000000], found -1"},
      {R"({"relevance": {"occlusion": {"samples": 2.5}}, "classes": {}})",
       "x.json: relevance.occlusion.samples: expected an integer, found 2.5"},
      {R"({"relevance": {"occlusion": {"samples": 0}}, "classes": {}})",
       "x.json: relevance.occlusion.samples: must be in [1, 64], found 0"},
      {R"({"relevance": {"regions": {"poi_weight": true}}, "classes": {}})",
       "x.json: relevance.regions.poi_weight: expected a number, found a boolean"},
  };
  for (const BadStyle& tc : cases) {
    auto r = parse_relevance_style(tc.json, "x.json");
    ASSERT_FALSE(r.ok()) << tc.json;
    EXPECT_EQ(r.error().message, tc.message) << tc.json;
  }
  // Unknown classes list the known ones, from the feature-class table.
  std::string classes;
  for (std::size_t c = 0; c < kFeatureClassCount; ++c)
    classes += (c == 0 ? "" : ", ") + std::string(feature_class_name(static_cast<FeatureClass>(c)));
  auto unknown = parse_relevance_style(R"({"classes": {"bilding": []}})", "x.json");
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.error().message,
            "x.json: classes.bilding: unknown feature class (expected one of " + classes + ")");
  EXPECT_NE(classes.find("none, ground, building, street"), std::string::npos);

  auto missing = load_relevance_style("/nonexistent/relevance.json");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("/nonexistent/relevance.json"), std::string::npos);
  // Defaults: an empty style is valid, neutral and uses the documented parameters.
  auto empty = parse_relevance_style(R"({"classes": {}})", "x.json");
  ASSERT_TRUE(empty.ok()) << empty.error().message;
  EXPECT_DOUBLE_EQ(empty->params.view.far_m, RelevanceParams{}.view.far_m);
}

// The scene of most tests, around north_route() and View().
enum Id : std::size_t {
  kOnRoute = 1,  // beside the route 300 m ahead
  kOccluder,     // between the eye and the route's start, tall
  kLowBetween,   // between them, too low to hide anything
  kBehind,       // behind the eye, tall
  kFarOff,       // 600 m west, tall
  kLandmark,     // a landmark building between the eye and the route
  kCount
};

Scene test_scene() {
  SceneFeature landmark = building({3.0, -60.0}, 60.0);
  landmark.landmark = true;
  return scene_of({building({25.0, 300.0}, 20.0), building({0.0, -50.0}, 40.0),
                   building({-3.0, -45.0}, 5.0), building({0.0, -300.0}, 80.0),
                   building({-600.0, 300.0}, 80.0), landmark});
}

TEST(RelevanceModel, RouteAheadIsIconicAndOccludersAreLoweredAndFaded) {
  for (const bool bent : {false, true}) {
    SCOPED_TRACE(bent ? "bent" : "flat");
    RelevanceModel model(test_scene(), shipped_style());
    model.set_route(north_route());
    const View view(bent);
    const auto& out = model.evaluate(view.camera, view.bend, 0.0);
    ASSERT_EQ(out.size(), static_cast<std::size_t>(kCount));
    expect_all_finite_in_range(out);
    EXPECT_GT(model.last_frame().sight_lines, 10);

    // Beside the route ahead: iconic.
    EXPECT_FLOAT_EQ(out[kOnRoute].relevance, 1.0f);
    EXPECT_FLOAT_EQ(out[kOnRoute].occluder, 0.0f);
    EXPECT_FLOAT_EQ(out[kOnRoute].height_scale, 1.0f);
    EXPECT_FLOAT_EQ(out[kOnRoute].fade, 0.0f);
    // Between the eye (60 m up) and the route: the sight line to the route's start passes
    // 20 m up over it, its roof is at 40 m.
    EXPECT_FLOAT_EQ(out[kOccluder].occluder, 1.0f);
    EXPECT_FLOAT_EQ(out[kOccluder].height_scale, 0.25f);
    EXPECT_FLOAT_EQ(out[kOccluder].fade, 0.5f);
    // Too low to hide the route, behind the eye, far off the route: no occluders.
    EXPECT_FLOAT_EQ(out[kLowBetween].occluder, 0.0f);
    EXPECT_FLOAT_EQ(out[kBehind].occluder, 0.0f);
    EXPECT_FLOAT_EQ(out[kFarOff].occluder, 0.0f);
    EXPECT_FLOAT_EQ(out[kLowBetween].height_scale, 1.0f);
    // Far off the route: only view metrics, so faded.
    EXPECT_LT(out[kFarOff].relevance, 0.5f);
    EXPECT_GT(out[kFarOff].fade, 0.2f);
    // A landmark in the way is an occluder but never lowered, and stays emphasised.
    EXPECT_GT(out[kLandmark].occluder, 0.5f);
    EXPECT_FLOAT_EQ(out[kLandmark].height_scale, 1.0f);
    EXPECT_GE(out[kLandmark].emphasis, 0.3f);
    // "none" is neutral.
    EXPECT_FLOAT_EQ(out[0].relevance, 0.0f);
    EXPECT_FLOAT_EQ(out[0].height_scale, 1.0f);
  }
}

TEST(RelevanceModel, RelevanceFormulaOffTheRoute) {
  // r = weight * (1 - k(alpha) (1 - v_dist)) away from the route and regions; k(30) = 0.8.
  RelevanceModel model(test_scene(), shipped_style());
  const View view;
  const auto& out = model.evaluate(view.camera, view.bend, 0.0);
  const double d = glm::length(glm::dvec2(-600.0, 450.0));
  const double v_dist = (1500.0 - d) / (1500.0 - 150.0);
  EXPECT_NEAR(out[kFarOff].relevance, 0.6 * (1.0 - 0.8 * (1.0 - v_dist)), 1e-6);
  // Steeper views weight distance less: the far feature gains relevance.
  const View steep(false, {0.0, -150.0, 60.0}, 80.0);
  const float at_30 = out[kFarOff].relevance;
  EXPECT_GT(model.evaluate(steep.camera, steep.bend, 0.0)[kFarOff].relevance, at_30 + 0.05f);
  // Near the eye is more relevant than far from it.
  EXPECT_GT(model.evaluate(view.camera, view.bend, 0.0)[kBehind].relevance, at_30);
}

TEST(RelevanceModel, RegionOfInterestRaisesRelevance) {
  RelevanceModel model(test_scene(), shipped_style());
  const View view;
  const float before = model.evaluate(view.camera, view.bend, 0.0)[kFarOff].relevance;
  model.set_regions_of_interest({{{-600.0, 300.0}, 30.0, 1.0}});
  const auto& inside = model.evaluate(view.camera, view.bend, 0.0);
  EXPECT_LT(before, 0.5f);
  EXPECT_FLOAT_EQ(inside[kFarOff].relevance, 1.0f);
  EXPECT_FLOAT_EQ(inside[kFarOff].fade, 0.0f);
  // Half a falloff beyond the footprint at weight 0.5: e = 0.25, the view fills in the rest.
  const double rho = std::sqrt(400.0 / std::acos(-1.0));
  model.set_regions_of_interest({{{-600.0 + 30.0 + rho + 30.0, 300.0}, 30.0, 0.5}});
  const float e = 0.25f;
  EXPECT_NEAR(model.evaluate(view.camera, view.bend, 0.0)[kFarOff].relevance,
              e + (1.0f - e) * before, 1e-5);
  // Bad regions are dropped or clamped, never NaN.
  model.set_regions_of_interest({{{kNaN, 0.0}, 30.0, 1.0}, {{-600.0, 300.0}, kNaN, 7.0}});
  const auto& clamped = model.evaluate(view.camera, view.bend, 0.0);
  expect_all_finite_in_range(clamped);
  EXPECT_FLOAT_EQ(clamped[kFarOff].relevance, 1.0f);  // radius 0, but inside the footprint
}

TEST(RelevanceModel, NoRouteEmptyRouteAndRouteOffTheSceneGiveViewMetricsOnly) {
  const View view;
  RelevanceModel none(test_scene(), shipped_style());
  const std::vector<FeatureAppearance> reference = none.evaluate(view.camera, view.bend, 0.0);
  expect_all_finite_in_range(reference);
  for (const FeatureAppearance& a : reference) EXPECT_FLOAT_EQ(a.occluder, 0.0f);
  EXPECT_LE(reference[kOnRoute].relevance, 0.6f);  // no route, no corridor
  EXPECT_EQ(none.last_frame().sight_lines, 0);

  std::vector<glm::dvec2> far_points;
  for (int i = 0; i <= 100; ++i) far_points.emplace_back(1e5, 1e5 + 10.0 * i);
  const RoutePolyline routes[] = {RoutePolyline{}, polyline(far_points),
                                  polyline({{kNaN, 0.0}, {0.0, kNaN}})};
  const char* names[] = {"empty route", "route 100 km away", "route of NaN points"};
  for (std::size_t i = 0; i < std::size(routes); ++i) {
    SCOPED_TRACE(names[i]);
    RelevanceModel model(test_scene(), shipped_style());
    model.set_route(routes[i]);
    for (const double progress : {0.0, 500.0, -1e9, kNaN}) {
      const auto& out = model.evaluate(view.camera, view.bend, progress);
      ASSERT_EQ(out.size(), reference.size());
      for (std::size_t j = 0; j < out.size(); ++j) {
        EXPECT_EQ(out[j].relevance, reference[j].relevance) << j;
        EXPECT_EQ(out[j].occluder, 0.0f) << j;
        EXPECT_EQ(out[j].height_scale, reference[j].height_scale) << j;
        EXPECT_EQ(out[j].fade, reference[j].fade) << j;
      }
    }
  }
  // Clearing a route returns to the same values.
  RelevanceModel model(test_scene(), shipped_style());
  model.set_route(north_route());
  EXPECT_FLOAT_EQ(model.evaluate(view.camera, view.bend, 0.0)[kOnRoute].relevance, 1.0f);
  model.clear_route();
  EXPECT_EQ(model.evaluate(view.camera, view.bend, 0.0)[kOnRoute].relevance,
            reference[kOnRoute].relevance);
}

TEST(RelevanceModel, OnePointRouteIsAPointWithOneSightLine) {
  RelevanceModel model(scene_of({building({10.0, 0.0}, 10.0), building({0.0, -50.0}, 40.0)}),
                       shipped_style());
  RoutePolyline route;
  route.pos_enu = {{0.0, 0.0}};
  route.s_m = {0.0};
  model.set_route(route);
  const View view;
  const auto& out = model.evaluate(view.camera, view.bend, 0.0);
  expect_all_finite_in_range(out);
  EXPECT_EQ(model.last_frame().sight_lines, 1);
  EXPECT_FLOAT_EQ(out[1].relevance, 1.0f);  // 10 m from the point
  EXPECT_FLOAT_EQ(out[2].occluder, 1.0f);   // hides it
  // Past its end the point leaves the corridor window [s - 40, s + 4000], but it is still the
  // one sample ahead.
  const auto& later = model.evaluate(view.camera, view.bend, 1000.0);
  EXPECT_LT(later[1].relevance, 1.0f);
  EXPECT_EQ(model.last_frame().sight_lines, 1);
}

TEST(RelevanceModel, CorridorFollowsProgressAndMatchesABruteForceScan) {
  // A zigzag route and scattered features; with the view weight 0 the relevance is exactly
  // the corridor term, checked against a scan of every segment clipped to the window.
  auto style = parse_relevance_style(
      R"({"relevance": {"view": {"weight": 0}, "corridor": {"full_m": 10, "zero_m": 60,
          "behind_m": 40, "ahead_m": 800}}, "classes": {}})",
      "x.json");
  ASSERT_TRUE(style.ok()) << style.error().message;
  std::vector<glm::dvec2> points;
  for (int i = 0; i <= 60; ++i) points.emplace_back(25.0 * i, i % 2 == 0 ? 0.0 : 40.0);
  const RoutePolyline route = polyline(points);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> x(-100.0, 1600.0), y(-120.0, 160.0), a(0.0, 900.0);
  std::vector<SceneFeature> features;
  for (int i = 0; i < 400; ++i) features.push_back(building({x(rng), y(rng)}, 10.0, a(rng)));
  const Scene scene = scene_of(features);
  RelevanceModel model(scene, *style);
  model.set_route(route);
  const View view(true, {700.0, -300.0, 80.0});
  for (const double s : {0.0, 300.0, 1234.5, 1800.0}) {
    const auto& out = model.evaluate(view.camera, view.bend, s);
    const double lo = s - 40.0, hi = s + 800.0;
    for (std::size_t j = 1; j < scene.features.size(); ++j) {
      const glm::dvec2 c(scene.features[j].centroid_enu);
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t k = 0; k + 1 < points.size(); ++k) {
        const double s0 = route.s_m[k], s1 = route.s_m[k + 1];
        if (s1 < lo || s0 > hi) continue;
        const double t0 = std::max((lo - s0) / (s1 - s0), 0.0);
        const double t1 = std::min((hi - s0) / (s1 - s0), 1.0);
        const glm::dvec2 ab = points[k + 1] - points[k];
        const double t = std::clamp(glm::dot(c - points[k], ab) / glm::dot(ab, ab), t0, t1);
        best = std::min(best, glm::length(c - (points[k] + t * ab)));
      }
      const double gap =
          std::max(best - std::sqrt(double(scene.features[j].area_m2) / std::acos(-1.0)), 0.0);
      const double want = std::clamp((60.0 - gap) / 50.0, 0.0, 1.0);
      EXPECT_NEAR(out[j].relevance, want, 1e-5) << "feature " << j << " at s " << s;
    }
  }
  // Without s_m (or with one that does not fit the points) the distances are recomputed.
  RoutePolyline no_s = route;
  no_s.s_m.pop_back();
  RelevanceModel recomputed(scene, *style);
  recomputed.set_route(no_s);
  const auto& without_s = recomputed.evaluate(view.camera, view.bend, 300.0);
  const auto& with_s = model.evaluate(view.camera, view.bend, 300.0);
  for (std::size_t j = 0; j < with_s.size(); ++j)
    EXPECT_FLOAT_EQ(without_s[j].relevance, with_s[j].relevance) << "feature " << j;
}

// The occluder term by its definition (relevance.hpp), with the exact bend and every feature
// against every sight line: the reference for the grid walk and the bend table.
std::vector<double> occluders_by_scan(const Scene& scene, const RoutePolyline& route,
                                      const RelevanceParams::Occlusion& p, const View& view,
                                      double progress) {
  const panorama::BendFrame& frame = view.bend.frame();
  const glm::dvec2 origin(frame.camera_enu), fwd = frame.forward, right = frame.right();
  const auto to_frame = [&](glm::dvec2 enu) {
    return glm::dvec2(glm::dot(enu - origin, fwd), glm::dot(enu - origin, right));
  };
  const auto route_at = [&](double s) {
    std::size_t i = 0;
    while (i + 2 < route.s_m.size() && route.s_m[i + 1] <= s) ++i;
    const double t = std::clamp((s - route.s_m[i]) / (route.s_m[i + 1] - route.s_m[i]), 0.0, 1.0);
    return route.pos_enu[i] + t * (route.pos_enu[i + 1] - route.pos_enu[i]);
  };
  const glm::dvec3 eye = view.camera.position_enu;
  const glm::dvec2 e = to_frame(glm::dvec2(eye));
  std::vector<double> occ(scene.features.size(), 0.0);
  const double step = p.ahead_m / (p.samples - 1);
  for (int k = 0; k < p.samples; ++k) {
    const double s = progress + k * step;
    if (k > 0 && s > route.length_m()) break;
    const glm::dvec2 enu = route_at(std::clamp(s, 0.0, route.length_m()));
    const glm::dvec2 g = to_frame(enu);
    if (g.x - e.x < 1.0 || glm::length(g - e) > p.max_range_m) continue;
    const auto px = view.camera.project(view.bend.point(glm::dvec3(enu, 0.0)));
    if (!px || px->x < -128 || px->x > 1408 || px->y < -72 || px->y > 792) continue;
    const glm::dvec2 sample_fu = view.bend.bend_plane(g.x, 0.0);
    const glm::dvec2 dir(sample_fu.x - e.x, g.y - e.y);
    for (std::size_t j = 1; j < scene.features.size(); ++j) {
      const SceneFeature& f = scene.features[j];
      const glm::dvec2 c = to_frame(glm::dvec2(f.centroid_enu));
      const glm::dvec2 roof = view.bend.bend_plane(c.x, f.height_m);
      const glm::dvec2 v(roof.x - e.x, c.y - e.y);
      const double t = glm::dot(v, dir) / glm::dot(dir, dir);
      if (!(t > 0.0 && t < 1.0)) continue;
      const double rho = std::sqrt(double(f.area_m2) / std::acos(-1.0));
      const double gap =
          std::max(std::abs(v.x * dir.y - v.y * dir.x) / glm::length(dir) - rho, 0.0);
      const double excess = roof.y - (eye.z + t * (sample_fu.y - eye.z));
      if (gap >= p.lateral_margin_m || excess <= 0.0) continue;
      occ[j] =
          std::max(occ[j], (1.0 - gap / p.lateral_margin_m) * std::min(excess / p.cover_m, 1.0));
    }
  }
  return occ;
}

TEST(RelevanceModel, OccludersMatchAScanOfEverySightLineThroughTheBend) {
  // A route north then east, 3000 buildings up to 120 m tall around it, degressive (30 deg)
  // and progressive (70 deg) bends: roofs in the bent zone lean back or forward.
  std::vector<glm::dvec2> points;
  for (int i = 0; i <= 20; ++i) points.emplace_back(0.0, 10.0 * i);
  for (int i = 1; i <= 80; ++i) points.emplace_back(10.0 * i, 200.0);
  const RoutePolyline route = polyline(points);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> x(-300.0, 900.0), y(-400.0, 900.0), h(1.0, 120.0),
      a(0.0, 2500.0);
  std::vector<SceneFeature> features;
  for (int i = 0; i < 3000; ++i) features.push_back(building({x(rng), y(rng)}, h(rng), a(rng)));
  const Scene scene = scene_of(features);
  const RelevanceStyle style = shipped_style();
  RelevanceModel model(scene, style);
  model.set_route(route);
  for (const double alpha : {30.0, 70.0}) {
    for (const double progress : {0.0, 150.0}) {
      SCOPED_TRACE(testing::Message() << "alpha " << alpha << ", s " << progress);
      const View view(glm::dvec2(0.0, progress), alpha);
      const auto& out = model.evaluate(view.camera, view.bend, progress);
      const std::vector<double> want =
          occluders_by_scan(scene, route, style.params.occlusion, view, progress);
      int occluders = 0;
      for (std::size_t j = 1; j < want.size(); ++j) {
        occluders += want[j] > 0.0 ? 1 : 0;
        EXPECT_NEAR(out[j].occluder, want[j], 0.01) << "feature " << j;
      }
      EXPECT_GT(occluders, 10);
      EXPECT_LT(model.last_frame().occluder_candidates, 3000u * 21u / 4u);
    }
  }
}

TEST(RelevanceModel, OccludersComeFromTheGridNotAScan) {
  // 10,000 tall buildings 2 km east of the sight lines, and one in the way.
  std::vector<SceneFeature> features{building({0.0, -50.0}, 40.0)};
  for (int i = 0; i < 100; ++i)
    for (int k = 0; k < 100; ++k) features.push_back(building({2000.0 + 20.0 * i, 20.0 * k}, 60.0));
  RelevanceModel model(scene_of(features), shipped_style());
  model.set_route(north_route());
  const View view(true);
  const auto& out = model.evaluate(view.camera, view.bend, 0.0);
  EXPECT_FLOAT_EQ(out[1].occluder, 1.0f);
  EXPECT_EQ(model.last_frame().occluders, 1u);
  // Per sight line, only the building in the way was looked at.
  EXPECT_GT(model.last_frame().sight_lines, 0);
  EXPECT_EQ(model.last_frame().occluder_candidates,
            static_cast<std::size_t>(model.last_frame().sight_lines));
}

TEST(RelevanceModel, DegenerateScenesAndInputsStayFinite) {
  // No features at all, only "none", and features with odd numbers.
  {
    RelevanceModel empty(Scene{}, shipped_style());
    empty.set_route(north_route());
    const View view(true);
    EXPECT_TRUE(empty.evaluate(view.camera, view.bend, 0.0).empty());
  }
  SceneFeature nan_centroid = building({kNaN, 0.0}, 30.0);
  SceneFeature odd = building({0.0, -40.0}, kNaN, kNaN);
  SceneFeature negative = building({5.0, -30.0}, -10.0, -100.0);
  SceneFeature huge = building({0.0, -80.0}, 1e9, 1e30);
  SceneFeature far = building({1e300, -1e300}, 50.0);
  SceneFeature point = building({0.0, 0.0}, 0.0, 0.0);  // zero area, on the route
  point.feature_class = FeatureClass::street;
  SceneFeature bad_class = building({0.0, 10.0}, 10.0);
  bad_class.feature_class = static_cast<FeatureClass>(200);
  const Scene scene = scene_of({nan_centroid, odd, negative, huge, far, point, bad_class,
                                building({0.0, -150.0}, 100.0)});  // under the eye
  RelevanceModel model(scene, shipped_style());
  RoutePolyline route = north_route();
  route.pos_enu.insert(route.pos_enu.begin() + 50, {{1e300, 0.0}, {-1e300, 1e300}});
  route.s_m.insert(route.s_m.begin() + 50, {1e300, -1e300});  // dropped, s_m recomputed
  model.set_route(route);
  model.set_regions_of_interest({{{0.0, 0.0}, 0.0, 1.0}});
  const double nan = kNaN, inf = std::numeric_limits<double>::infinity();
  const glm::dvec3 eyes[] = {
      {0.0, -150.0, 60.0}, {0.0, -150.0, -5.0}, {nan, 0.0, 0.0}, {0.0, 0.0, inf}};
  for (const glm::dvec3& eye : eyes) {
    for (const double alpha : {0.0, 45.0, 90.0, nan, -30.0, 400.0}) {
      for (const bool bent : {false, true}) {
        View view(bent, eye, alpha);
        for (const double s : {0.0, 999.0, 5000.0, -inf, nan}) {
          const auto& out = model.evaluate(view.camera, view.bend, s);
          ASSERT_EQ(out.size(), scene.features.size());
          expect_all_finite_in_range(out);
        }
      }
    }
  }
  // A bend frame that is not finite: defined, no sight lines.
  View view;
  view.bend.reset_identity(panorama::BendFrame::from_compass({nan, nan, nan}, nan, nan));
  expect_all_finite_in_range(model.evaluate(view.camera, view.bend, 0.0));
  EXPECT_EQ(model.last_frame().sight_lines, 0);
}

}  // namespace
}  // namespace berann
