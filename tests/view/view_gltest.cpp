// The navigation view on real scenes (EGL surfaceless): picking in deformed space finds the
// drawn feature and its undeformed surface point, and the route, the manoeuvre and the vehicle
// reach the screen with the metrics counting them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <unordered_map>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>

#include <berann/panorama/preset.hpp>
#include <berann/render/image.hpp>
#include <berann/view/navigation_view.hpp>
#include "../bake/bake_test_support.hpp"
#include "bake/bake_pipeline.hpp"
#include "bake/synth/synth_city.hpp"
#include "citymodel/delft_variants.hpp"
#include "render/gl_fixture.hpp"
#include "support/temp_dir.hpp"
#include "support/test_data.hpp"

namespace berann::test {
namespace {

// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
glm::dvec3 closest_on_triangle(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b,
                               const glm::dvec3& c) {
  const glm::dvec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const glm::dvec3 bp = p - b;
  const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const glm::dvec3 cp = p - c;
  const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

// The triangles of every feature of the drawn layers of a decoded pack (`loa` empty: every
// LoA, as the zones draw them; the view streams, its scene() is the index), for distance checks.
class FeatureTriangles {
 public:
  FeatureTriangles(const Scene& scene, const std::string& loa) {
    for (const SceneTile& tile : scene.tiles) {
      if (!tile.loaded || (tile.layer != kBaseLayer && !loa.empty() && tile.layer != loa)) continue;
      const Mesh& m = tile.mesh;
      for (std::size_t i = 0; i + 2 < m.indices.size(); i += 3) {
        const MeshVertex& v0 = m.vertices[m.indices[i]];
        auto& list = by_id_[v0.feature_id];
        for (int k = 0; k < 3; ++k)
          list.push_back(m.origin_enu + glm::dvec3(m.vertices[m.indices[i + k]].position));
      }
    }
  }
  // Distance of p to the nearest triangle of the feature; infinity when it has none.
  double distance(std::uint32_t id, const glm::dvec3& p) const {
    const auto it = by_id_.find(id);
    if (it == by_id_.end()) return INFINITY;
    double best = INFINITY;
    const auto& t = it->second;
    for (std::size_t i = 0; i + 2 < t.size(); i += 3)
      best = std::min(best, glm::length(p - closest_on_triangle(p, t[i], t[i + 1], t[i + 2])));
    return best;
  }

 private:
  std::unordered_map<std::uint32_t, std::vector<glm::dvec3>> by_id_;
};

// Pixels of the last frame that show a building.
std::size_t building_pixels(const NavigationView& view) {
  std::size_t n = 0;
  for (std::uint32_t id : view.read_feature_ids())
    n += id < view.scene().features.size() &&
         view.scene().features[id].feature_class == FeatureClass::building;
  return n;
}

class ViewGlTest : public GlTest {
 protected:
  std::unique_ptr<NavigationView> make_view(const std::string& presets, glm::ivec2 size) {
    ViewOptions o;
    o.size = size;
    auto set = panorama::load_preset_set(source_dir() + "/routes/presets/" + presets);
    EXPECT_TRUE(set.ok());
    if (!set.ok()) return nullptr;
    o.presets = *set;
    o.tiles.synchronous = true;  // each frame shows every tile it wants
    auto view = NavigationView::create(*device_, o);
    EXPECT_TRUE(view.ok()) << (view.ok() ? "" : view.error().message);
    return view.ok() ? std::move(view).value() : nullptr;
  }
  std::string bake_pack(bake::BakeInputs in, const std::string& name) {
    in.no_labels = true;
    in.preset_paths = bake::shipped_preset_paths(source_dir());
    in.out_dir = fresh_temp_dir(name + "_pack");
    auto baked = bake::bake(in);
    EXPECT_TRUE(baked.ok()) << (baked.ok() ? "" : baked.error().message);
    return in.out_dir;
  }
};

// >= 10,000 pixels of Monaco at four view angles: the picked id is the G-buffer's, and the
// undeformed position lies on that feature's surface (within 0.5 m) and bends back onto the
// pixel it was picked at.
TEST_F(ViewGlTest, PickFindsTheDrawnFeatureAndItsUndeformedSurface) {
  BERANN_REQUIRE_DATA(osm, "osm/monaco_2023-11-21.osm.pbf");
  bake::BakeInputs in;
  in.osm_path = osm;
  const std::string pack = bake_pack(in, "view_pick_monaco");
  auto view = make_view("view_angle_table.json", {640, 360});
  ASSERT_TRUE(view);
  ASSERT_TRUE(view->load_scene_pack(pack).ok());
  LoadReport report;
  auto decoded = load_scene_pack(pack, report);
  ASSERT_TRUE(decoded.ok());
  const FeatureTriangles triangles(*decoded, "");  // the zones draw every LoA
  const LocalFrame local(*view->origin());
  const glm::dvec3 at = local.to_enu({43.7340, 7.4210, 0.0});
  std::size_t samples = 0, id_match = 0, on_surface = 0, reprojected = 0, sky = 0;
  double worst_m = 0.0;
  for (const double alpha : {10.0, 35.0, 60.0, 85.0}) {
    view->set_target({glm::dvec2(at), view->ground_height_at(glm::dvec2(at))}, 0.9, 0.0);
    view->set_view_angle_override(Degrees(alpha));
    auto stats = view->render_frame(0.0);
    ASSERT_TRUE(stats.ok()) << stats.error().message;
    const std::vector<std::uint32_t> ids = view->read_feature_ids();
    const Camera& cam = stats->camera;
    for (int y = 2; y < 360; y += 7) {
      for (int x = 3; x < 640; x += 11) {
        const PickResult pick = view->pick(x, y);
        const std::uint32_t drawn = ids[std::size_t(y) * 640 + x];
        if (!pick.hit) {
          sky += drawn == 0;
          continue;
        }
        ++samples;
        id_match += pick.feature_id == drawn;
        const double d = triangles.distance(pick.feature_id, pick.position_enu);
        on_surface += d <= 0.5;
        if (std::isfinite(d)) worst_m = std::max(worst_m, d);
        const auto px = cam.project(view->deformation().point(pick.position_enu));
        reprojected +=
            px && std::fabs(px->x - (x + 0.5)) < 1.0 && std::fabs(px->y - (y + 0.5)) < 1.0;
        EXPECT_TRUE(pick.position_wgs84.has_value());
      }
    }
  }
  std::printf(
      "[ pick ] %zu samples (+%zu sky): id %zu, on the surface (<= 0.5 m) %zu, worst "
      "%.3f m, reprojected %zu\n",
      samples, sky, id_match, on_surface, worst_m, reprojected);
  ASSERT_GE(samples, 10000u);
  EXPECT_GE(double(id_match) / samples, 0.999);
  EXPECT_GE(double(on_surface) / samples, 0.999);
  EXPECT_GE(double(reprojected) / samples, 0.999);
  // A sensible start: among the buildings, not the middle of the bounds (out at sea here).
  const glm::dvec3 start = view->suggested_start_enu();
  double nearest = INFINITY;
  for (const SceneFeature& f : view->scene().features)
    if (f.feature_class == FeatureClass::building)
      nearest = std::min(nearest, glm::length(glm::dvec2(f.centroid_enu) - glm::dvec2(start)));
  EXPECT_LT(nearest, 100.0);
  view->set_target(start, 0.0, 0.0);
  view->set_view_angle_override(Degrees(30.0));
  ASSERT_TRUE(view->render_frame(0.0).ok());
  EXPECT_GT(building_pixels(*view), 640u * 360u / 10u) << "the start shows the city";
  // Outside the viewport: no hit, never a crash.
  EXPECT_FALSE(view->pick(-1, 5).hit);
  EXPECT_FALSE(view->pick(640, 5).hit);
  EXPECT_FALSE(view->pick(5, 100000).hit);
}

// The default city with its route: a pose on the route shows the ribbon ahead, the vehicle and
// the manoeuvre; the panorama shows more of the route than plain perspective at the same camera.
TEST_F(ViewGlTest, RouteAndVehicleReachTheScreen) {
  auto files = bake::write_synth_city(fresh_temp_dir("view_default_src"));
  ASSERT_TRUE(files.ok());
  const std::string pack = bake_pack(bake::synth_city_bake_inputs(*files), "view_default");
  auto route = load_route(files->route_path);
  ASSERT_TRUE(route.ok());
  std::size_t route_px[3] = {0, 0, 0};  // panorama, plain perspective, panorama + relevance
  const std::string png_dir = fresh_temp_dir("view_route");
  auto style = load_relevance_style(source_dir() + "/routes/styles/relevance.json");
  ASSERT_TRUE(style.ok()) << style.error().message;
  for (const int k : {0, 1, 2}) {
    const BendMode mode = k == 1 ? BendMode::off : BendMode::lut;
    ViewOptions o;
    o.size = {1280, 720};
    o.mode = mode;
    if (k == 2) o.relevance = *style;
    o.tiles.synchronous = true;
    o.presets = *panorama::load_preset_set(source_dir() + "/routes/presets/view_angle_table.json");
    auto created = NavigationView::create(*device_, o);
    ASSERT_TRUE(created.ok());
    NavigationView& view = **created;
    ASSERT_TRUE(view.load_scene_pack(pack).ok());
    ASSERT_TRUE(view.set_route(*route).ok());
    const RoutePolyline& line = *view.route();
    const double s = 0.25 * line.length_m();
    std::size_t seg = 0;
    while (seg + 2 < line.s_m.size() && line.s_m[seg + 1] < s) ++seg;
    const glm::dvec2 dir = glm::normalize(line.pos_enu[seg + 1] - line.pos_enu[seg]);
    PoseEstimate pose;
    pose.status = PoseStatus::tracking;
    pose.pos_enu = glm::mix(line.pos_enu[seg], line.pos_enu[seg + 1],
                            (s - line.s_m[seg]) / (line.s_m[seg + 1] - line.s_m[seg]));
    pose.yaw_enu_rad = std::atan2(dir.y, dir.x);
    pose.speed_mps = 12.0;
    pose.route.matched = true;
    pose.route.s_m = s;
    pose.route.pos_enu = pose.pos_enu;
    view.set_pose(pose);
    view.set_view_angle_override(Degrees(25.0));
    auto stats = view.render_frame(0.0);
    ASSERT_TRUE(stats.ok()) << stats.error().message;
    std::size_t vehicle = 0, travelled = 0;
    for (std::uint32_t id : view.read_feature_ids()) {
      vehicle += id == kVehicleId;
      travelled += id == kRouteTravelledId;
    }
    route_px[k] = stats->metrics.route_visible_px;
    EXPECT_GT(vehicle, 100u) << "vehicle marker, mode " << k;
    EXPECT_GT(stats->metrics.route_visible_px, 2000u) << "mode " << k;
    EXPECT_GT(stats->metrics.sky_share, -1e-9);
    const char* names[] = {"/panorama.png", "/plain.png", "/relevance.png"};
    const std::string png = png_dir + names[k];
    EXPECT_TRUE(write_png(png, view.read_color()).ok());
    std::printf(
        "[ route ] %s: route ahead %zu px, travelled %zu px, vehicle %zu px, sky %.3f, "
        "occluders %zu; view CPU %.2f ms (bend %.2f, relevance %.2f, overlay %.2f), draw list "
        "%.2f ms -> %s\n",
        names[k] + 1, stats->metrics.route_visible_px, travelled, vehicle, stats->metrics.sky_share,
        stats->occluders, stats->view_cpu_ms, stats->bend_ms, stats->relevance_ms,
        stats->overlay_ms, stats->render.draw_list_ms, png.c_str());
    // On the street surface, never under it: the ribbon 10..60 m ahead of the vehicle is
    // what the pixels there show (the street it lies on must not win the depth test).
    const std::vector<std::uint32_t> ids = view.read_feature_ids();
    int ahead_checked = 0, ahead_route = 0;
    for (double ahead = 10.0; ahead <= 60.0; ahead += 5.0) {
      const glm::dvec2 q = pose.pos_enu + ahead * dir;
      const auto px =
          stats->camera.project(view.deformation().point({q, view.ground_height_at(q)}));
      if (!px || px->x < 0 || px->y < 0 || px->x >= 1280 || px->y >= 720) continue;
      ++ahead_checked;
      ahead_route += ids[std::size_t(px->y) * 1280 + std::size_t(px->x)] == kRouteAheadId;
    }
    EXPECT_GE(ahead_checked, 8) << "mode " << k;
    EXPECT_EQ(ahead_route, ahead_checked) << "the route just ahead is hidden, mode " << k;
    // Picking the vehicle names it.
    // (inside the chevron: a little ahead and to the left of its centre, off its middle edge)
    const glm::dvec2 inside = pose.pos_enu + 1.0 * dir + 0.8 * glm::dvec2(-dir.y, dir.x);
    const auto vehicle_px = stats->camera.project(
        view.deformation().point({inside, view.ground_height_at(inside) + 0.5}));
    ASSERT_TRUE(vehicle_px.has_value());
    const PickResult picked = view.pick(int(vehicle_px->x), int(vehicle_px->y));
    EXPECT_EQ(picked.feature_id, kVehicleId);
    EXPECT_EQ(picked.kind, "vehicle");
  }
  EXPECT_GT(route_px[0], route_px[1]) << "the panorama shows more of the route ahead";
  EXPECT_GE(route_px[2], route_px[0]) << "relevance never hides more of the route";
}

// A scene without streets (a city model: buildings on flat ground): the route lies on the
// ground, the vehicle on it, and both reach the screen.
TEST_F(ViewGlTest, SceneWithoutStreetsStillShowsTheRoute) {
  BERANN_REQUIRE_DATA(delft, "citymodel/delft.city.json");
  bake::BakeInputs in;
  in.city_model_paths = {delft};
  const std::string pack = bake_pack(in, "view_delft");
  auto view = make_view("view_angle_table.json", {640, 360});
  ASSERT_TRUE(view);
  ASSERT_TRUE(view->load_scene_pack(pack).ok());
  for (const SceneFeature& f : view->scene().features)
    ASSERT_NE(f.feature_class, FeatureClass::street) << "the test wants a scene without streets";
  const LocalFrame local(*view->origin());
  const glm::dvec3 centre = view->suggested_start_enu();
  Route route;
  route.name = "across Delft";
  route.points = {local.to_geo(centre - glm::dvec3(0.0, 400.0, 0.0)),
                  local.to_geo(centre + glm::dvec3(0.0, 600.0, 0.0))};
  ASSERT_TRUE(view->set_route(route).ok());
  PoseEstimate pose;
  pose.status = PoseStatus::tracking;
  pose.pos_enu = glm::dvec2(centre) - glm::dvec2(0.0, 200.0);
  pose.yaw_enu_rad = yaw_enu_from_compass(0.0);
  pose.speed_mps = 8.0;
  pose.route.matched = true;
  pose.route.s_m = 200.0;
  pose.route.pos_enu = pose.pos_enu;
  view->set_pose(pose);
  view->set_view_angle_override(Degrees(30.0));
  auto stats = view->render_frame(0.0);
  ASSERT_TRUE(stats.ok()) << stats.error().message;
  std::size_t vehicle = 0;
  for (std::uint32_t id : view->read_feature_ids()) vehicle += id == kVehicleId;
  EXPECT_GT(stats->metrics.route_visible_px, 500u);
  EXPECT_GT(vehicle, 20u);
  const std::string png = fresh_temp_dir("view_delft_frame") + "/delft_route.png";
  EXPECT_TRUE(write_png(png, view->read_color()).ok());
  std::printf("[ delft ] route ahead %zu px, vehicle %zu px -> %s\n",
              stats->metrics.route_visible_px, vehicle, png.c_str());
}

// berann-nav on a pack without a drive: 300 m south of the suggested start, driving north.
// Two city models no shipped file is, made from Delft: raised to 550 m and baked without a DEM
// (the ground used to stay at 0 m, the frame empty), and eight buildings spread over 10 km
// (the median of their centroids stands 2 km from the nearest one). Both show buildings.
TEST_F(ViewGlTest, UnseenCityModelsShowBuildingsInTheFirstView) {
  BERANN_REQUIRE_DATA(delft, "citymodel/delft.city.json");
  const nlohmann::json model = read_delft(delft);
  TempDir dir("unseen_view");
  const std::vector<glm::dvec2> offsets = {{0, 0},       {10000, 0},   {0, 10000},   {10000, 10000},
                                           {5000, 2000}, {2000, 7000}, {7000, 6000}, {3000, 9000}};
  // Building pixels at least: the raised town fills part of the frame; the start among the
  // spread buildings shows one small building 300 m ahead (81 px here; from the median of the
  // centroids, where the view used to start, none at all).
  struct Case {
    const char* name;
    nlohmann::json doc;
    std::size_t min_px;
  };
  const Case cases[] = {{"raised", raised(model, 550.0), 640u * 360u / 200u},
                        {"spread", spread(model, offsets), 40u}};
  for (const auto& [name, doc, min_px] : cases) {
    bake::BakeInputs in;
    in.city_model_paths = {dir.write(std::string(name) + ".city.json", doc.dump())};
    const std::string pack = bake_pack(in, std::string("view_unseen_") + name);
    auto view = make_view("view_angle_table.json", {640, 360});
    ASSERT_TRUE(view);
    ASSERT_TRUE(view->load_scene_pack(pack).ok());
    view->set_target(view->suggested_start_enu() - glm::dvec3(0.0, 300.0, 0.0), 0.0, 10.0);
    view->set_view_angle_override(Degrees(30.0));
    ASSERT_TRUE(view->render_frame(0.0).ok());
    const std::size_t building_px = building_pixels(*view);
    const std::string png = fresh_temp_dir(std::string("view_unseen_frame_") + name) + "/frame.png";
    EXPECT_TRUE(write_png(png, view->read_color()).ok());
    std::printf("[ %s ] building pixels %zu of %d -> %s\n", name, building_px, 640 * 360,
                png.c_str());
    EXPECT_GT(building_px, min_px) << name << ": the first view shows buildings";
  }
}

TEST_F(ViewGlTest, BadRoutesAreClearErrors) {
  auto files = bake::write_synth_city(fresh_temp_dir("view_bad_src"));
  ASSERT_TRUE(files.ok());
  bake::BakeInputs in;
  in.osm_path = files->osm_path;
  in.route_path = files->route_path;
  const std::string pack = bake_pack(in, "view_bad");
  auto view = make_view("degressive.json", {160, 90});
  ASSERT_TRUE(view);
  Route elsewhere;
  elsewhere.name = "elsewhere";
  elsewhere.points = {{48.85, 2.35, 0.0}, {48.86, 2.36, 0.0}};
  // Before a scene with an origin is loaded.
  view->load_procedural_city(1);
  EXPECT_EQ(view->set_route(elsewhere).error().message,
            "set_route: the scene has no geographic origin (load a scene pack first)");
  ASSERT_TRUE(view->load_scene_pack(pack).ok());
  EXPECT_EQ(view->set_route(elsewhere).error().message,
            "set_route: route \"elsewhere\" does not pass through the scene (2 points, no "
            "stretch inside its bounds)");
  Route one;
  one.name = "one";
  one.points = {{43.7, 7.4, 0.0}};
  EXPECT_EQ(view->set_route(one).error().message,
            "set_route: route \"one\" has fewer than 2 distinct points");
  EXPECT_EQ(view->route(), nullptr);
  // A frame without a route, a pose or a fix still renders.
  PoseEstimate no_fix;
  view->set_pose(no_fix);
  EXPECT_TRUE(view->render_frame(0.0).ok());
  EXPECT_FALSE(view->pick(-5, -5).hit);
}

// Day and night: a view switched on at night draws dark from its first frame; switching to
// day fades over DayNightConfig::fade_s, frame by frame, never in one frame; ids are untouched.
// Stylization zones on the default synthetic city: each pixel of a building shows the LoA
// whose zone covers the undeformed surface it is the bend of (G0 near, G1 block cells, G2
// coarse cells; only within a blend both), the blend mixes both LoAs, and driving on changes
// the LoA of few pixels per frame (no popping).
TEST_F(ViewGlTest, ZonesDrawEachLoaWhereItsZoneIs) {
  auto files = bake::write_synth_city(fresh_temp_dir("view_zones_src"));
  ASSERT_TRUE(files.ok());
  const std::string pack = bake_pack(bake::synth_city_bake_inputs(*files), "view_zones");
  auto view = make_view("view_angle_table.json", {640, 360});
  ASSERT_TRUE(view);
  ASSERT_TRUE(view->load_scene_pack(pack).ok());
  LoadReport report;
  auto decoded = load_scene_pack(pack, report);  // the view streams: its scene() is the index
  ASSERT_TRUE(decoded.ok());
  const Scene& scene = *decoded;
  std::vector<int> layer_of(scene.features.size(), -1);  // -2: in several LoAs (landmarks)
  for (const SceneTile& tile : scene.tiles) {
    if (!tile.loaded || is_base_layer(tile.layer)) continue;
    const int loa = tile.layer == "G0" ? 0 : tile.layer == "G1" ? 1 : 2;
    for (const MeshVertex& v : tile.mesh.vertices) {
      int& l = layer_of[v.feature_id];
      l = (l == -1 || l == loa) ? loa : -2;
    }
  }
  const double alpha = 20.0;
  view->set_view_angle_override(Degrees(alpha));
  const glm::dvec3 start = view->suggested_start_enu();
  auto classes = [&]() {
    std::vector<int> c;
    for (std::uint32_t id : view->read_feature_ids())
      c.push_back(id < layer_of.size() ? layer_of[id] : -1);
    return c;
  };
  view->set_target(start, 0.0, 0.0);
  auto stats = view->render_frame(0.0);
  ASSERT_TRUE(stats.ok()) << stats.error().message;
  EXPECT_EQ(stats->zones, 3);
  const panorama::StylizationZones z =
      panorama::interpolate(
          *panorama::load_preset_set(source_dir() + "/routes/presets/view_angle_table.json"),
          Degrees(alpha))
          .zones;
  const std::vector<int> c0 = classes();
  std::size_t per_loa[3] = {0, 0, 0}, checked = 0, in_blend[2][2] = {{0, 0}, {0, 0}};
  const Camera& cam = view->renderer().last_camera();
  const glm::dvec2 forward = view->deformation().frame().forward;
  for (std::size_t i = 0; i < c0.size(); i += 7) {
    if (c0[i] < 0) continue;
    ++per_loa[c0[i]];
    const int x = int(i % 640), y = int(i / 640);
    const auto bent = view->renderer().bent_point_at(x, y);
    if (!bent) continue;
    const glm::dvec3 p = view->deformation().unbend(*bent);
    const double d = glm::dot(glm::dvec2(p - cam.position_enu), forward);
    const double slack = 2.0;  // depth read-back precision, far away
    ++checked;
    // The nearest and farthest distance at which each LoA may show.
    const double lo[3] = {-INFINITY, z.edge_m[0] - z.half_blend_m[0],
                          z.edge_m[1] - z.half_blend_m[1]};
    const double hi[3] = {z.edge_m[0] + z.half_blend_m[0], z.edge_m[1] + z.half_blend_m[1],
                          INFINITY};
    EXPECT_GT(d, lo[c0[i]] - slack) << "LoA " << c0[i] << " at " << x << "," << y;
    EXPECT_LT(d, hi[c0[i]] + slack) << "LoA " << c0[i] << " at " << x << "," << y;
    for (int k = 0; k < 2; ++k)
      if (std::fabs(d - z.edge_m[k]) < z.half_blend_m[k] && (c0[i] == k || c0[i] == k + 1))
        ++in_blend[k][c0[i] - k];
  }
  std::printf(
      "[ zones ] G0 %zu, G1 %zu, G2 %zu sampled px (%zu checked); blend 0: %zu/%zu, "
      "blend 1: %zu/%zu; %zu tiles uploaded of %zu\n",
      per_loa[0], per_loa[1], per_loa[2], checked, in_blend[0][0], in_blend[0][1], in_blend[1][0],
      in_blend[1][1], stats->tiles_uploaded, scene.tiles.size());
  for (int k = 0; k < 3; ++k) EXPECT_GT(per_loa[k], 50u) << "LoA " << k;
  EXPECT_GT(in_blend[0][0], 5u);  // both LoAs inside the first blend
  EXPECT_GT(in_blend[0][1], 5u);
  EXPECT_LT(stats->tiles_uploaded, scene.tiles.size());  // far tiles never uploaded G0

  // Driving on 1 m a frame: few pixels change LoA (the zones move with the camera).
  std::vector<int> prev = c0;
  double worst = 0.0;
  for (int f = 1; f <= 10; ++f) {
    view->set_target(start + glm::dvec3(0.0, f * 1.0, 0.0), 0.0, 0.0);
    ASSERT_TRUE(view->render_frame(f / 30.0).ok());
    const std::vector<int> c = classes();
    std::size_t building = 0, changed = 0;
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (c[i] < 0 || prev[i] < 0) continue;
      ++building;
      changed += c[i] != prev[i];
    }
    worst = std::max(worst, double(changed) / double(std::max<std::size_t>(building, 1)));
    prev = c;
  }
  std::printf("[ zones ] driving 1 m a frame: at most %.2f %% of building pixels change LoA\n",
              100.0 * worst);
  EXPECT_LT(worst, 0.05);
}

TEST_F(ViewGlTest, NightPaletteFadesInAndOut) {
  auto view = make_view("view_angle_table.json", {320, 180});
  ASSERT_TRUE(view);
  view->load_procedural_city(1);
  view->set_target({-600.0, -52.0, 0.0}, 1.5707963267948966, 0.0);  // standing: one camera
  auto mean_luma = [&] {
    const Image img = view->read_color();
    double sum = 0.0;
    for (std::size_t i = 0; i + 3 < img.rgba.size(); i += 4)
      sum += 0.2126 * img.rgba[i] + 0.7152 * img.rgba[i + 1] + 0.0722 * img.rgba[i + 2];
    return sum / double(img.width * img.height);
  };
  view->set_night_override(true);
  auto night = view->render_frame(0.0);
  ASSERT_TRUE(night.ok());
  EXPECT_EQ(night->night, 1.0);
  EXPECT_EQ(night->night_source, DayNightSource::override_);
  const double night_luma = mean_luma();
  const std::vector<std::uint32_t> night_ids = view->read_feature_ids();
  view->set_night_override(false);
  std::vector<double> luma{night_luma};
  double t = 0.0;
  for (int i = 0; i < 4 * 30; ++i) {  // 4 s at 30 fps; the default fade is 3 s
    t += 1.0 / 30.0;
    auto stats = view->render_frame(t);
    ASSERT_TRUE(stats.ok());
    luma.push_back(mean_luma());
  }
  const double day_luma = luma.back();
  std::printf("[ night ] mean luma night %.1f, day %.1f\n", night_luma, day_luma);
  EXPECT_LT(night_luma, 0.5 * day_luma);
  double biggest_step = 0.0;
  for (std::size_t i = 1; i < luma.size(); ++i) {
    EXPECT_GE(luma[i], luma[i - 1] - 0.5) << "frame " << i;
    biggest_step = std::max(biggest_step, luma[i] - luma[i - 1]);
  }
  EXPECT_LT(biggest_step, 0.05 * (day_luma - night_luma)) << "a fade, not a cut";
  EXPECT_EQ(view->read_feature_ids(), night_ids) << "the palette changes colours, not ids";
}

}  // namespace
}  // namespace berann::test
