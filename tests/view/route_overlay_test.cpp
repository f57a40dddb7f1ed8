#include <berann/view/route_overlay.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include <glm/geometric.hpp>

#include <berann/panorama/preset.hpp>
#include <berann/view/follow_camera.hpp>

#include "support/test_data.hpp"

namespace berann {
namespace {

// A route east along y = 0 for `length` m, then north for 1 km (one right-angle turn).
RoutePolyline l_route(double length) {
  RoutePolyline r;
  for (double x = 0.0; x <= length; x += 50.0) r.pos_enu.emplace_back(x, 0.0);
  for (double y = 50.0; y <= 1000.0; y += 50.0) r.pos_enu.emplace_back(length, y);
  r.s_m.push_back(0.0);
  for (std::size_t i = 1; i < r.pos_enu.size(); ++i)
    r.s_m.push_back(r.s_m.back() + glm::length(r.pos_enu[i] - r.pos_enu[i - 1]));
  return r;
}

struct Fixture {
  panorama::PresetSet presets;
  Camera camera;
  panorama::Deformation deformation{panorama::BendFrame{}};
  explicit Fixture(double alpha_deg, glm::dvec2 vehicle = {500.0, 0.0}) {
    auto set =
        panorama::load_preset_set(test::source_dir() + "/routes/presets/view_angle_table.json");
    EXPECT_TRUE(set.ok());
    presets = *set;
    camera = place_follow_camera({vehicle, 0.0}, compass_from_yaw_enu(0.0), Degrees(alpha_deg),
                                 {1280, 720});
    deformation.reset(
        panorama::interpolate(presets, Degrees(alpha_deg)),
        panorama::BendFrame::from_compass(camera.position_enu, camera.compass_rad, 0.0));
  }
};

RouteOverlayInput input(const RoutePolyline& route, double progress) {
  RouteOverlayInput in;
  in.route = &route;
  in.progress_s_m = progress;
  in.vehicle_valid = true;
  in.vehicle_enu = {progress, 0.0};
  in.vehicle_yaw_enu_rad = 0.0;
  return in;
}

TEST(RouteOverlay, PartsByProgressAndTheNextTwoKilometres) {
  const RoutePolyline route = l_route(4000.0);
  Fixture fx(25.0);
  RouteOverlayMeshes meshes;
  Mesh& mesh = meshes.route;
  RouteOverlayInput in = input(route, 500.0);
  in.has_next_turn = true;
  in.next_turn_s_m = 4000.0;
  const RouteOverlayStyle style;
  const RouteOverlayStats stats = build_route_overlay(in, style, fx.camera, fx.deformation, meshes);
  EXPECT_DOUBLE_EQ(stats.drawn_from_s_m, 500.0 - style.behind_m);
  EXPECT_DOUBLE_EQ(stats.drawn_to_s_m, route.length_m());
  std::map<std::uint32_t, std::pair<double, double>> x_range;  // id -> (min x, max x)
  for (const MeshVertex& v : mesh.vertices) {
    const double x = double(v.position.x) + mesh.origin_enu.x;
    auto [it, fresh] = x_range.try_emplace(v.feature_id, x, x);
    it->second.first = std::min(it->second.first, x);
    it->second.second = std::max(it->second.second, x);
    if (v.feature_id == kRouteTravelledId) {
      EXPECT_EQ(v.feature_class, static_cast<std::uint8_t>(FeatureClass::route_travelled));
    }
    if (v.feature_id == kRouteAheadId) {
      EXPECT_EQ(v.feature_class, static_cast<std::uint8_t>(FeatureClass::route));
    }
  }
  ASSERT_EQ(x_range.count(kRouteTravelledId), 1u);
  ASSERT_EQ(x_range.count(kRouteAheadId), 1u);
  ASSERT_EQ(x_range.count(kRouteBeyondId), 1u);
  ASSERT_EQ(x_range.count(kManoeuvreId), 1u);
  ASSERT_EQ(meshes.vehicle.vertices.size(), 4u);
  for (const MeshVertex& v : meshes.vehicle.vertices) EXPECT_EQ(v.feature_id, kVehicleId);
  // The travelled part ends at the vehicle; the route ahead spans the next 2 km exactly.
  EXPECT_NEAR(x_range[kRouteTravelledId].first, 100.0, 1e-3);
  EXPECT_NEAR(x_range[kRouteTravelledId].second, 500.0, 1e-3);
  EXPECT_NEAR(x_range[kRouteAheadId].first, 500.0, 1e-3);
  EXPECT_NEAR(x_range[kRouteAheadId].second, 2500.0, 1e-3);
  EXPECT_NEAR(x_range[kRouteBeyondId].first, 2500.0, 1e-3);
  // The manoeuvre marker sits on the turn.
  EXPECT_NEAR(0.5 * (x_range[kManoeuvreId].first + x_range[kManoeuvreId].second), 4000.0, 1.0);
  EXPECT_EQ(mesh.indices.size() % 3, 0u);
  for (std::uint32_t i : mesh.indices) ASSERT_LT(i, mesh.vertices.size());
}

TEST(RouteOverlay, WidthInMetresWithAMinimumInPixels) {
  const RoutePolyline route = l_route(6000.0);
  Fixture fx(10.0);
  RouteOverlayMeshes meshes;
  Mesh& mesh = meshes.route;
  const RouteOverlayStyle style;
  build_route_overlay(input(route, 500.0), style, fx.camera, fx.deformation, meshes);
  // Ribbon vertices come in left/right pairs; their distance is the width.
  double near_width = 0.0, far_width = 0.0, far_px = 1e9;
  for (std::size_t i = 0; i + 1 < mesh.vertices.size(); i += 2) {
    const MeshVertex& l = mesh.vertices[i];
    const MeshVertex& r = mesh.vertices[i + 1];
    if (l.feature_id != kRouteAheadId && l.feature_id != kRouteBeyondId) continue;
    const glm::dvec3 a = mesh.origin_enu + glm::dvec3(l.position);
    const glm::dvec3 b = mesh.origin_enu + glm::dvec3(r.position);
    const glm::dvec3 mid = 0.5 * (a + b);
    if (std::fabs(mid.x - 6000.0) < 50.0) continue;  // the corner's miter
    const double width = glm::length(a - b);
    EXPECT_GE(width, style.width_m - 1e-3);
    const double mpp = metres_per_pixel(fx.camera, fx.deformation, mid);
    if (mid.x < 700.0) near_width = std::max(near_width, width);
    if (mid.x > 5000.0 && std::fabs(mid.y) < 1.0) {
      far_width = std::max(far_width, width);
      far_px = std::min(far_px, width / mpp);
    }
  }
  EXPECT_NEAR(near_width, style.width_m, 1e-3);  // near, the metres rule
  EXPECT_GT(far_width, style.width_m);           // far, widened ...
  EXPECT_GE(far_px, style.min_width_px - 0.05);  // ... to the pixel minimum
}

TEST(RouteOverlay, DegenerateRoutesAreDefined) {
  Fixture fx(30.0);
  RouteOverlayMeshes meshes;
  Mesh& mesh = meshes.route;
  const RouteOverlayStyle style;
  // No route: only the vehicle marker.
  RouteOverlayInput none;
  none.vehicle_valid = true;
  none.vehicle_enu = {10.0, 5.0};
  build_route_overlay(none, style, fx.camera, fx.deformation, meshes);
  EXPECT_TRUE(mesh.vertices.empty());
  EXPECT_EQ(meshes.vehicle.vertices.size(), 4u);
  // A one-point route: no ribbon either.
  RoutePolyline one;
  one.pos_enu = {{0.0, 0.0}};
  one.s_m = {0.0};
  RouteOverlayInput single = input(one, 0.0);
  build_route_overlay(single, style, fx.camera, fx.deformation, meshes);
  EXPECT_TRUE(mesh.vertices.empty());
  // NaN progress and a NaN vehicle: the route from its start, no vehicle marker, no NaN.
  const RoutePolyline route = l_route(1000.0);
  RouteOverlayInput bad = input(route, std::nan(""));
  bad.vehicle_enu = {std::nan(""), 0.0};
  build_route_overlay(bad, style, fx.camera, fx.deformation, meshes);
  EXPECT_GT(mesh.vertices.size(), 100u);
  for (const MeshVertex& v : mesh.vertices) {
    ASSERT_TRUE(std::isfinite(v.position.x) && std::isfinite(v.position.y) &&
                std::isfinite(v.position.z));
  }
  EXPECT_TRUE(meshes.vehicle.vertices.empty());
  // A route far from the camera (not on the scene) still builds, with finite widths.
  RoutePolyline far = l_route(1000.0);
  for (glm::dvec2& p : far.pos_enu) p += glm::dvec2(4e5, -3e5);
  build_route_overlay(input(far, 0.0), style, fx.camera, fx.deformation, meshes);
  for (const MeshVertex& v : mesh.vertices) ASSERT_TRUE(std::isfinite(v.position.x));
}

}  // namespace
}  // namespace berann
