// NavigationView's state and its per-frame steps (private to the runtime): the one definition
// the view's two sources share, navigation_view.cpp (the frame, picking, the setters) and
// navigation_view_scene.cpp (loading scenes, the route, the start).
#pragma once

#include <algorithm>
#include <berann/core/elapsed.hpp>
#include <berann/core/log.hpp>
#include <berann/core/stats.hpp>
#include <berann/scene/height_field.hpp>
#include <berann/scene/procedural_city.hpp>
#include <berann/view/navigation_view.hpp>
#include <chrono>
#include <cmath>
#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <initializer_list>
#include "view/frame_change.hpp"
#include "view/scene_tiles.hpp"
#include "view/touch_pick.hpp"
#include "view/view_labels.hpp"
#include "view/view_metrics.hpp"

namespace berann {

using Clock = SteadyClock;

struct NavigationView::Impl {
  GpuDevice& device;
  ViewOptions options;
  std::unique_ptr<Renderer> renderer;
  Scene scene;
  double ground_z_m = 0.0;
  std::optional<LocalFrame> frame;
  std::optional<RoutePolyline> route;
  std::size_t route_slot = 0, vehicle_slot = 0;
  RouteOverlayMeshes overlay;
  FollowCamera follow;
  ViewAnglePolicy policy;
  PoseEstimate pose;
  bool has_pose = false;
  glm::dvec3 target_enu{0.0};
  double target_compass_rad = 0.0;
  double target_speed_mps = 0.0;
  panorama::Deformation deformation{panorama::BendFrame{}};
  ViewMetricsCounter metrics;
  std::vector<std::uint32_t> ids;  // the metrics' id read-back, kept between frames
  std::optional<RelevanceModel> relevance;
  std::vector<FeatureStyle> styles;  // per feature id, from the relevance values
  DayNight day_night;
  const Palette day_palette, night_palette;  // with the map style, if any
  double palette_night = 0.0;                // the blend the renderer's palette was last set to
  glm::dvec3 start_enu{0.0};                 // suggested_start_enu() of the loaded scene
  panorama::PanoramaConfig config;           // the preset interpolated for this frame

  SceneTiles tiles;  // the pack's tiles, streamed: base, and the LoAs the zones want

  ViewFaultCounts faults;
  ViewFrameCounts frame_counts;
  std::optional<FrameInputs> last_drawn;  // what the last frame drawn showed
  FrameInputs next_inputs;                // ... and this frame's, once it is drawn
  std::uint64_t generation = 0;           // host changes that redraw (FrameInputs)
  bool last_skipped = false;
  mutable std::vector<std::uint32_t> pick_ids;  // pick()'s window, kept between taps
  std::optional<double> last_frame_s;
  std::string pose_status;  // ViewFrameStats::pose_status points into it

  // A frame time that is finite; counts steps back and jumps ahead of the last frame.
  double frame_time(double t_s) {
    if (!std::isfinite(t_s)) {
      ++faults.non_finite;
      return last_frame_s.value_or(0.0);
    }
    if (last_frame_s && t_s < *last_frame_s) ++faults.clock_back;
    if (last_frame_s && t_s - *last_frame_s > ViewFaultCounts::kClockJumpS) ++faults.clock_jumps;
    last_frame_s = t_s;
    return t_s;
  }
  bool finite_or_count(std::initializer_list<double> values) {
    for (const double v : values)
      if (!std::isfinite(v)) {
        ++faults.non_finite;
        return false;
      }
    return true;
  }
  ViewLabels labels;  // street labels, landmark scaling, names and imposters

  // After a scene is loaded: the base z of every feature (the lowest vertex it has), which
  // the GPU lowers buildings towards, and the relevance model over its feature table.
  void prepare_scene(const std::vector<const Mesh*>& meshes) {
    const std::size_t n = scene.features.size();
    std::vector<float> base(n, INFINITY);
    std::vector<float> radius = footprint_radii(scene);
    for (const Mesh* mesh : meshes) {
      grow_footprints(radius, scene, *mesh);
      for (const MeshVertex& v : mesh->vertices)
        if (v.feature_id < n)
          base[v.feature_id] =
              std::min(base[v.feature_id], float(mesh->origin_enu.z + double(v.position.z)));
    }
    for (float& b : base)
      if (!std::isfinite(b)) b = float(ground_z_m);
    relevance.reset();
    styles.assign(n, FeatureStyle{});
    if (options.relevance && n > 0) relevance.emplace(scene, *options.relevance);
    if (options.map_style)
      for (std::size_t i = 0; i < n; ++i)
        styles[i].style_index = options.map_style->index_of(scene.features[i].feature_class,
                                                            scene.kind(scene.features[i]));
    if (styled() && n > 0) {
      // Radius -1 (no centroid): never dropped by the zones.
      renderer->set_feature_bases(
          static_cast<std::uint32_t>(n), 0, std::uint32_t(n - 1),
          [&](std::uint32_t first, std::span<glm::vec4> out) {
            for (std::size_t i = 0; i < out.size(); ++i)
              out[i] = glm::vec4(base[first + i], footprint_centre(scene.features[first + i]),
                                 radius[first + i]);
          });
      renderer->set_feature_styles(styles);
    } else {
      renderer->set_feature_bases({});
    }
  }

  // Where the vehicle is: the displayed pose, or the host's target. Before the first fix the
  // camera waits at the scene's suggested start.
  FollowInput vehicle_input(ViewFrameStats& stats) {
    FollowInput in;
    in.viewport = options.size;
    if (has_pose && pose.valid()) {
      const glm::dvec2 pos = pose.display_pos_enu();
      in = ::berann::follow_input(pose, ground_height(pos), Degrees(0.0), options.size);
      pose_status = to_string(pose.status);
      if (pose.route.matched) pose_status += "+matched";
      if (pose.tunnel) pose_status += "+tunnel";
      if (pose.off_route()) pose_status += "+off_route";  // unsnapped: display_pos_enu
    } else if (has_pose) {
      in.target_enu = follow.has_camera() ? follow.look_at_enu() : start_enu;
      in.heading_valid = false;
      pose_status = to_string(pose.status);
    } else {
      in.target_enu = target_enu;
      in.yaw_enu_rad = yaw_enu_from_compass(target_compass_rad);
      in.speed_mps = target_speed_mps;
      pose_status = "target";
    }
    stats.pose_status = pose_status;
    return in;
  }

  // The view angle (the policy, unless the host overrides it), then the follow camera at it.
  Camera update_camera(FollowInput& in, double t_s, ViewFrameStats& stats) {
    PolicyInput policy_in;
    if (has_pose)
      policy_in = policy_input(pose);
    else
      policy_in.speed_mps = in.speed_mps;
    const PolicyOutput policy_out = policy.update(policy_in, t_s);
    stats.view_mode = policy_out.mode;
    stats.view_angle = policy_out.view_angle;
    stats.speed_mps = in.speed_mps;
    in.view_angle = policy_out.view_angle;
    stats.camera = follow.update(in, t_s);
    return stats.camera;
  }

  // The bend of this frame, once: for the overlay widths, relevance and the renderer.
  void update_bend(const Camera& camera, ViewFrameStats& stats) {
    const auto t_bend = Clock::now();
    const panorama::BendFrame bend_frame =
        panorama::BendFrame::from_compass(camera.position_enu, camera.compass_rad, ground_z_m);
    panorama::interpolate(options.presets, stats.view_angle, config);  // storage kept
    if (options.mode == BendMode::off)
      deformation.reset_identity(bend_frame);
    else
      deformation.reset(config, bend_frame);
    stats.bend_ms = ms_since(t_bend);
  }

  // Where the car is before the camera follows it: the ground under it is read first.
  glm::dvec2 vehicle_xy() const {
    if (has_pose && pose.valid()) return pose.display_pos_enu();
    if (has_pose) return glm::dvec2(follow.has_camera() ? follow.look_at_enu() : start_enu);
    return glm::dvec2(target_enu);
  }

  // The pack's tiles this frame: those the bent view and the look-ahead want (tile_choice.hpp),
  // at the LoAs the zones reach or relevance opens (ZoneCells); the styles with their
  // overrides; then what the tiles that arrived brought (landmarks).
  void update_tiles(const FollowInput& in, const Camera& camera, double progress_s_m,
                    ViewFrameStats& stats) {
    if (!tiles.open()) return;
    std::span<const FeatureAppearance> app;
    if (relevance) app = relevance->appearance();
    TileView view;
    view.camera = camera;
    view.deformation = &deformation;
    view.target_enu = glm::dvec2(in.target_enu);
    view.heading_enu = camera.forward();
    view.speed_mps = in.speed_mps;
    view.route = route ? &*route : nullptr;
    view.route_s_m = progress_s_m;
    tiles.update(view, config.zones, app, float(options.presets.zone_override_relevance), styles,
                 styled());
    if (tiles.zones_on()) stats.zones = config.zones.count;
    stats.tiles_uploaded = tiles.uploaded();
    stats.tiles = tiles.stats();
    if (relevance) renderer->set_feature_styles(styles);
    labels.refresh(*renderer);
  }

  bool styled() const { return relevance || tiles.zones_on() || options.map_style; }

  RouteOverlayInput overlay_input() const {
    RouteOverlayInput in;
    in.route = route ? &*route : nullptr;
    if (has_pose) {
      in.progress_s_m = pose.route.s_m;
      in.has_next_turn = pose.route.has_next_turn;
      in.next_turn_s_m = pose.route.next_turn.s_m;
      in.vehicle_valid = pose.valid();
      in.vehicle_enu = pose.display_pos_enu();
      in.vehicle_yaw_enu_rad = pose.display_yaw_enu_rad();
    }
    return in;
  }

  void update_relevance(const Camera& camera, double progress_s_m, ViewFrameStats& stats) {
    if (!relevance) return;
    const auto tr = Clock::now();
    const std::vector<FeatureAppearance>& app =
        relevance->evaluate(camera, deformation, progress_s_m);
    for (std::size_t i = 0; i < app.size() && i < styles.size(); ++i)
      styles[i] =
          FeatureStyle{app[i].height_scale, app[i].fade, ZoneOverride::none, styles[i].style_index};
    stats.occluders = relevance->last_frame().occluders;
    stats.relevance_ms = ms_since(tr);
  }

  // The route ribbon and the vehicle, on the street surface where there is one (the route
  // follows streets), else the terrain.
  void update_overlay(RouteOverlayInput& in, const Camera& camera, ViewFrameStats& stats) {
    in.ground_height = [this](const glm::dvec2& p) { return street_height(p); };
    const auto t_overlay = Clock::now();
    build_route_overlay(in, options.route_style, camera, deformation, overlay);
    stats.overlay_ms = ms_since(t_overlay);
    renderer->set_overlay(route_slot, overlay.route);
    renderer->set_overlay(vehicle_slot, overlay.vehicle);
  }

  // The palette: set only while it changes (a fade), from the feature-class table's columns.
  void update_palette(double t_s, ViewFrameStats& stats) {
    std::optional<GeoPoint> geo;
    if (frame) geo = frame->origin();
    stats.night = day_night.update(t_s, geo);
    stats.night_source = day_night.source();
    if (stats.night == palette_night) return;
    renderer->set_palette(mix(day_palette, night_palette, stats.night));
    palette_night = stats.night;
  }

  // Battery (ViewOptions::skip_unchanged_frames): whether this frame would show what the last
  // one drawn shows; then it is counted and not drawn.
  bool skip_unchanged(const Camera& camera, const RouteOverlayInput& in, ViewFrameStats& stats) {
    FrameInputs& n = next_inputs;
    n.camera = camera;
    n.ground_z_m = ground_z_m;
    n.vehicle_valid = in.vehicle_valid;
    n.vehicle_enu = glm::dvec3(in.vehicle_enu, ground_height(in.vehicle_enu));
    n.marker_half_px = 0.5 * options.route_style.vehicle_min_px;
    n.vehicle_yaw_enu_rad = in.vehicle_yaw_enu_rad;
    n.route_progress_m = in.progress_s_m;
    n.has_next_turn = in.has_next_turn;
    n.next_turn_s_m = in.next_turn_s_m;
    n.pose_status = has_pose ? int(pose.status) : -1;
    n.night = stats.night;
    if (tiles.stats().busy()) ++generation;  // tiles on their way: drawn as they arrive
    n.generation = generation;
    last_skipped = options.skip_unchanged_frames && last_drawn && !frame_differs(*last_drawn, n);
    if (last_skipped) {
      ++frame_counts.skipped;
      stats.drawn = false;
    }
    return last_skipped;
  }
  void drawn() {
    next_inputs.labels_fading = labels_fading(labels.frame()) || labels.imposters_changing();
    last_drawn = next_inputs;
    ++frame_counts.drawn;
  }

  // The class of a picked id: a scene feature's, or the overlay's (route_overlay.hpp).
  FeatureClass class_of(std::uint32_t id) const {
    if (id < scene.features.size()) return scene.features[id].feature_class;
    if (!is_overlay_id(id)) return FeatureClass::none;
    return id == kVehicleId          ? FeatureClass::vehicle
           : id == kManoeuvreId      ? FeatureClass::marker
           : id == kRouteTravelledId ? FeatureClass::route_travelled
                                     : FeatureClass::route;
  }

  // The pixel a tap at (x, y) picks: the nearest pick target within pick_radius_px.
  glm::ivec2 touch_target(int x, int y) const {
    const double radius = options.pick_radius_px;
    const glm::ivec2 tap(x, y);
    if (!(radius > 0.0)) return tap;
    const int r = int(std::ceil(radius));
    const glm::ivec2 lo = glm::clamp(tap - r, glm::ivec2(0), options.size);
    const glm::ivec2 hi = glm::clamp(tap + r + 1, lo, options.size);
    renderer->read_feature_ids(lo, hi - lo, pick_ids);
    const auto target =
        nearest_pick_target(pick_ids, lo, hi - lo, tap, radius,
                            [this](std::uint32_t id) { return is_pick_target(class_of(id)); });
    return target.value_or(tap);
  }

  // The renderer's passes, then the metrics from the G-buffer.
  Status draw(const Camera& camera, ViewFrameStats& stats) {
    FrameParams params;
    params.camera = camera;
    params.mode = options.mode;
    params.ground_z_m = ground_z_m;
    params.deformation = &deformation;
    if (tiles.zones_on()) {
      params.zones = config.zones;
      params.enabled = tiles.enabled();
    }
    auto rendered = renderer->draw(params);
    if (!rendered) return rendered.error();
    stats.render = *rendered;
    if (options.metrics) {
      renderer->read_feature_ids(ids);
      stats.metrics = metrics.count(ids);
    }
    return ok_status();
  }

  // The terrain of the resident base tiles (nothing is read here: the frame's path).
  double ground_height(const glm::dvec2& xy) const {
    return tiles.terrain_at(xy).value_or(ground_z_m);
  }
  // The street surface where there is one (labels and the route follow streets), else the
  // terrain.
  double street_height(const glm::dvec2& p) const {
    const double ground = ground_height(p);
    return std::max(ground, tiles.streets_at(p).value_or(ground));
  }

  Impl(GpuDevice& d, const ViewOptions& o)
      : device(d),
        options(o),
        follow(o.camera),
        policy(o.policy),
        day_night(o.day_night),
        day_palette(o.map_style ? with_map_style(Palette::day(), *o.map_style, false)
                                : Palette::day()),
        night_palette(o.map_style ? with_map_style(Palette::night(), *o.map_style, true)
                                  : Palette::night()),
        labels(o.labels, o.size) {}
};

}  // namespace berann
