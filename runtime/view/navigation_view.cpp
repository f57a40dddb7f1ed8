#include <berann/core/elapsed.hpp>
#include <berann/view/navigation_view.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <initializer_list>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <berann/core/log.hpp>
#include <berann/core/stats.hpp>
#include <berann/scene/height_field.hpp>
#include <berann/scene/procedural_city.hpp>
#include "view/frame_change.hpp"
#include "view/scene_tiles.hpp"
#include "view/touch_pick.hpp"
#include "view/view_labels.hpp"
#include "view/view_metrics.hpp"

namespace berann {
namespace {

using Clock = SteadyClock;

// Whether the segment ab crosses the box's ground rectangle (Liang-Barsky clipping).
bool segment_meets_box(glm::dvec2 a, glm::dvec2 b, const Aabb& box) {
  double t0 = 0.0, t1 = 1.0;
  const glm::dvec2 d = b - a;
  const double p[4] = {-d.x, d.x, -d.y, d.y};
  const double q[4] = {a.x - box.min.x, box.max.x - a.x, a.y - box.min.y, box.max.y - a.y};
  for (int k = 0; k < 4; ++k) {
    if (p[k] == 0.0) {
      if (q[k] < 0.0) return false;  // parallel and outside
      continue;
    }
    const double t = q[k] / p[k];
    if (p[k] < 0.0)
      t0 = std::max(t0, t);
    else
      t1 = std::min(t1, t);
    if (t0 > t1) return false;
  }
  return true;
}

}  // namespace

struct NavigationView::Impl {
  GpuDevice& device;
  ViewOptions options;
  std::unique_ptr<Renderer> renderer;
  Scene scene;
  HeightField terrain;
  HeightField streets;  // the street surfaces at 5 m: what the route overlay lies on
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

  SceneTiles tiles;  // the pack's tiles on the GPU: base, and the LoAs the zones want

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
    std::vector<glm::vec3> footprint(n, glm::vec3(0.0f, 0.0f, -1.0f));  // centre, radius
    for (std::size_t i = 0; i < n; ++i) {
      const glm::dvec3 c = scene.features[i].centroid_enu;
      if (std::isfinite(c.x) && std::isfinite(c.y)) footprint[i] = glm::vec3(c.x, c.y, 0.0f);
    }
    for (const Mesh* mesh : meshes)
      for (const MeshVertex& v : mesh->vertices) {
        if (v.feature_id >= n) continue;
        const glm::dvec3 p = mesh->origin_enu + glm::dvec3(v.position);
        float& b = base[v.feature_id];
        b = std::min(b, float(p.z));
        glm::vec3& f = footprint[v.feature_id];
        if (f.z >= 0.0f) f.z = std::max(f.z, float(glm::length(glm::dvec2(p) - glm::dvec2(f))));
      }
    for (float& b : base)
      if (!std::isfinite(b)) b = float(ground_z_m);
    relevance.reset();
    styles.assign(n, FeatureStyle{});
    if (options.relevance && n > 0) relevance.emplace(scene, *options.relevance);
    if (options.map_style)
      for (std::size_t i = 0; i < n; ++i)
        styles[i].style_index = options.map_style->index_of(scene.features[i]);
    if (styled() && n > 0) {
      renderer->set_feature_bases(base);
      for (glm::vec3& f : footprint)
        if (f.z < 0.0f) f.z = 1e9f;  // no centroid: never dropped by the zones
      renderer->set_feature_footprints(footprint);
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

  // Which LoA tiles this frame draws: those a zone of their LoA reaches (uploaded on first
  // need), and those relevance opens (ZoneCells); then the styles with their overrides.
  void update_zones(const Camera& camera, ViewFrameStats& stats) {
    std::span<const FeatureAppearance> app;
    if (relevance) app = relevance->appearance();
    tiles.update(scene, *renderer, config.zones, camera, deformation.frame().forward, app,
                 float(options.presets.zone_override_relevance), styles);
    if (tiles.zones_on()) stats.zones = config.zones.count;
    stats.tiles_uploaded = tiles.uploaded();
    if (relevance) renderer->set_feature_styles(styles);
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

  double ground_height(const glm::dvec2& xy) const {
    return terrain.height_at(xy.x, xy.y).value_or(ground_z_m);
  }
  // The street surface where there is one (labels and the route follow streets), else the
  // terrain.
  double street_height(const glm::dvec2& p) const {
    const double ground = ground_height(p);
    return std::max(ground, streets.height_at(p.x, p.y).value_or(ground));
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

NavigationView::NavigationView(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
NavigationView::~NavigationView() = default;

Result<std::unique_ptr<NavigationView>> NavigationView::create(GpuDevice& device,
                                                               const ViewOptions& options) {
  if (options.presets.presets.empty())
    return Error{"NavigationView: no panorama presets (load_preset_set a preset file)"};
  if (Status s = device.make_current(); !s.ok()) return s.error();
  RendererOptions ro;
  ro.size = options.size;
  ro.lut_resolution = options.lut_resolution;
  ro.measure_gpu_time = options.measure_gpu_time;
  ro.overlay_xray_alpha = options.route_xray_alpha;
  auto renderer = Renderer::create(ro);
  if (!renderer) return renderer.error();
  auto impl = std::make_unique<Impl>(device, options);
  impl->renderer = std::move(renderer).value();
  impl->renderer->set_palette(impl->day_palette);
  impl->route_slot = impl->renderer->add_overlay();
  impl->vehicle_slot = impl->renderer->add_overlay();
  return std::unique_ptr<NavigationView>(new NavigationView(std::move(impl)));
}

Status NavigationView::load_scene_pack(const std::string& dir, const std::string& loa,
                                       LoadReport* report) {
  LoadReport local;
  LoadReport& r = report != nullptr ? *report : local;
  auto pack = ::berann::load_scene_pack(dir, r);
  if (!pack) return pack.error();
  if (!loa.empty() && !pack->loas.empty() &&
      std::none_of(pack->loas.begin(), pack->loas.end(),
                   [&loa](const SceneLoa& l) { return l.name == loa; })) {
    std::string names;
    for (const SceneLoa& l : pack->loas) names += (names.empty() ? "" : ", ") + l.name;
    return Error{dir + ": no level of abstraction " + loa + " (the pack has " + names + ")"};
  }
  for (const std::string& e : r.errors) BERANN_LOG_WARN("%s", e.c_str());
  Impl& m = *impl_;
  m.renderer->clear_meshes();
  m.scene = std::move(pack).value();
  // Zones where the presets have them, the pack has LoAs and the host asked for none.
  m.tiles.load(m.scene, *m.renderer, m.options.presets.zone_loas, loa, dir);
  std::vector<const Mesh*> ground, all;
  for (const SceneTile& tile : m.scene.tiles) {
    if (!tile.loaded) continue;
    all.push_back(&tile.mesh);
    if (tile.layer == kBaseLayer) ground.push_back(&tile.mesh);
  }
  m.terrain = HeightField::from_meshes(ground, FeatureClass::terrain, 20.0);
  m.streets = HeightField::from_meshes(ground, FeatureClass::street, 5.0);
  // The lowest ground on Earth (-430 m) to the highest city (~4,100 m), with margin: a city
  // model baked at its real height (a Swiss town at 550 m) keeps its ground.
  m.ground_z_m = std::clamp(m.scene.bounds_enu.min.z, -1000.0, 6000.0);
  m.frame.emplace(m.scene.origin);
  m.route.reset();
  m.metrics.reset(m.scene);
  m.prepare_scene(all);
  m.labels.prepare(
      m.scene, dir, [&m](const glm::dvec2& p) { return m.street_height(p); }, all, *m.renderer);
  m.start_enu = suggested_start_enu();
  ++m.generation;
  return ok_status();
}

void NavigationView::load_procedural_city(std::uint64_t seed) {
  Impl& m = *impl_;
  ProceduralCityOptions options;
  options.seed = seed;
  const ProceduralCity city = build_procedural_city(options);
  m.renderer->clear_meshes();
  for (const Mesh& tile : city.tiles) m.renderer->upload(tile);
  m.tiles.clear();
  m.scene = Scene{};
  m.scene.bounds_enu = {glm::dvec3(-0.5 * options.extent_m, -0.5 * options.extent_m, 0.0),
                        glm::dvec3(0.5 * options.extent_m, 0.5 * options.extent_m, 200.0)};
  m.scene.features.resize(city.feature_classes.size());
  for (std::size_t i = 0; i < city.feature_classes.size(); ++i) {
    m.scene.features[i].id = static_cast<std::uint32_t>(i);
    m.scene.features[i].feature_class = city.feature_classes[i];
  }
  m.terrain = HeightField{};
  m.streets = HeightField{};
  m.ground_z_m = 0.0;
  m.frame.reset();
  m.route.reset();
  m.metrics.reset(m.scene);
  std::vector<const Mesh*> meshes;
  for (const Mesh& tile : city.tiles) meshes.push_back(&tile);
  m.prepare_scene(meshes);
  m.labels.prepare(
      m.scene, "", [&m](const glm::dvec2& p) { return m.street_height(p); }, meshes, *m.renderer);
  m.start_enu = suggested_start_enu();
  ++m.generation;
}

const Scene& NavigationView::scene() const {
  return impl_->scene;
}
void NavigationView::set_night_override(std::optional<bool> night) {
  impl_->day_night.set_override(night);
}
void NavigationView::set_light_sensor(bool night) {
  impl_->day_night.set_light_sensor(night);
}
void NavigationView::set_utc_time(double utc_s) {
  if (impl_->finite_or_count({utc_s})) impl_->day_night.set_utc(utc_s);
}

std::optional<GeoPoint> NavigationView::origin() const {
  if (!impl_->frame) return std::nullopt;
  return impl_->frame->origin();
}

glm::dvec3 NavigationView::suggested_start_enu() const {
  const Scene& s = impl_->scene;
  std::vector<double> xs, ys, all_x, all_y;
  for (const SceneFeature& f : s.features) {
    if (f.id == 0 || !std::isfinite(f.centroid_enu.x) || !std::isfinite(f.centroid_enu.y)) continue;
    if (f.centroid_enu == glm::dvec3(0.0) && f.area_m2 == 0.0) continue;  // no centroid
    all_x.push_back(f.centroid_enu.x);
    all_y.push_back(f.centroid_enu.y);
    if (f.feature_class == FeatureClass::building || f.feature_class == FeatureClass::landmark) {
      xs.push_back(f.centroid_enu.x);
      ys.push_back(f.centroid_enu.y);
    }
  }
  const bool buildings = !xs.empty();
  glm::dvec2 at = 0.5 * glm::dvec2(s.bounds_enu.min + s.bounds_enu.max);
  if (!all_x.empty()) at = {median(buildings ? xs : all_x), median(buildings ? ys : all_y)};
  // The median of a few buildings spread over kilometres may stand where none is: start at
  // the building nearest to it.
  if (buildings) {
    glm::dvec2 nearest = at;
    double best = INFINITY;
    for (std::size_t i = 0; i < xs.size(); ++i) {
      const double d = glm::length(glm::dvec2(xs[i], ys[i]) - at);
      if (d < best) {
        best = d;
        nearest = {xs[i], ys[i]};
      }
    }
    at = nearest;
  }
  return {at, ground_height_at(at)};
}

double NavigationView::ground_height_at(const glm::dvec2& xy) const {
  return impl_->ground_height(xy);
}

Status NavigationView::set_route(const Route& route) {
  Impl& m = *impl_;
  if (!m.frame)
    return Error{"set_route: the scene has no geographic origin (load a scene pack first)"};
  Route usable = route;
  std::erase_if(usable.points, [](const GeoPoint& p) {
    return !(std::abs(p.lat_deg) <= 90.0 && std::abs(p.lon_deg) <= 180.0 && std::isfinite(p.alt_m));
  });
  m.faults.route_points_dropped += route.points.size() - usable.points.size();
  RoutePolyline line = to_enu_polyline(usable, *m.frame);
  if (line.pos_enu.size() < 2 || line.length_m() <= 0.0)
    return Error{"set_route: route \"" + route.name + "\" has fewer than 2 distinct points"};
  const Aabb& b = m.scene.bounds_enu;
  bool on_scene = false;
  for (std::size_t i = 0; i + 1 < line.pos_enu.size() && !on_scene; ++i)
    on_scene = segment_meets_box(line.pos_enu[i], line.pos_enu[i + 1], b);
  if (!on_scene)
    return Error{"set_route: route \"" + route.name + "\" does not pass through the scene (" +
                 std::to_string(line.pos_enu.size()) + " points, no stretch inside its bounds)"};
  m.route = std::move(line);
  if (m.relevance) m.relevance->set_route(*m.route);
  ++m.generation;
  return ok_status();
}

void NavigationView::clear_route() {
  impl_->route.reset();
  ++impl_->generation;
  if (impl_->relevance) impl_->relevance->clear_route();
}

void NavigationView::set_regions_of_interest(std::vector<RegionOfInterest> regions) {
  if (impl_->relevance) impl_->relevance->set_regions_of_interest(std::move(regions));
  ++impl_->generation;
}

const std::vector<FeatureAppearance>& NavigationView::relevance() const {
  static const std::vector<FeatureAppearance> kNone;
  return impl_->relevance ? impl_->relevance->appearance() : kNone;
}
const RoutePolyline* NavigationView::route() const {
  return impl_->route ? &*impl_->route : nullptr;
}

void NavigationView::set_pose(const PoseEstimate& pose) {
  const RouteProgress& r = pose.route;
  if (!impl_->finite_or_count({pose.pos_enu.x, pose.pos_enu.y, pose.yaw_enu_rad, pose.speed_mps,
                               pose.display_yaw_offset_rad, r.pos_enu.x, r.pos_enu.y, r.s_m,
                               r.next_turn.s_m}))
    return;
  impl_->pose = pose;
  impl_->has_pose = true;
}

void NavigationView::set_target(const glm::dvec3& target_enu, double compass_rad,
                                double speed_mps) {
  if (!impl_->finite_or_count({target_enu.x, target_enu.y, target_enu.z, compass_rad, speed_mps}))
    return;
  impl_->has_pose = false;
  impl_->target_enu = target_enu;
  impl_->target_compass_rad = compass_rad;
  impl_->target_speed_mps = speed_mps;
}

void NavigationView::set_view_angle_override(std::optional<Degrees> alpha) {
  if (alpha && !impl_->finite_or_count({alpha->value})) return;
  if (alpha)
    impl_->policy.set_fixed(*alpha);
  else
    impl_->policy.clear_override();
  ++impl_->generation;
}

// One frame is a sequence of steps, each a member of Impl with its own share of the stats:
// where the vehicle is, the view angle and camera, the palette, whether anything changed (a
// frame that shows nothing new may be skipped), the bend, relevance, the route overlay, then
// the renderer's passes and the metrics. A new per-frame feature is a new step.
Result<ViewFrameStats> NavigationView::render_frame(double t_s) {
  Impl& m = *impl_;
  t_s = m.frame_time(t_s);
  const auto t0 = Clock::now();
  ViewFrameStats stats;
  FollowInput follow = m.vehicle_input(stats);
  const Camera camera = m.update_camera(follow, t_s, stats);
  RouteOverlayInput overlay = m.overlay_input();
  stats.route_progress_m = overlay.progress_s_m;
  m.update_palette(t_s, stats);
  stats.faults = m.faults;
  if (m.skip_unchanged(camera, overlay, stats)) {
    stats.frames = m.frame_counts;
    stats.view_cpu_ms = ms_since(t0);
    return stats;
  }
  m.update_bend(camera, stats);
  m.update_relevance(camera, overlay.progress_s_m, stats);
  m.update_zones(camera, stats);
  m.update_overlay(overlay, camera, stats);
  m.update_palette(t_s, stats);
  m.labels.update_landmarks(camera, m.deformation, *m.renderer, stats);
  std::span<const FeatureAppearance> appearance;
  if (m.relevance) appearance = m.relevance->appearance();
  m.labels.update_labels(camera, m.deformation, appearance, overlay, m.options.route_style, m.scene,
                         *m.renderer, stats);
  stats.view_cpu_ms = ms_since(t0);
  if (Status s = m.draw(camera, stats); !s.ok()) return s.error();
  m.drawn();
  stats.frames = m.frame_counts;
  return stats;
}

PickResult NavigationView::pick(int x, int y) const {
  const Impl& m = *impl_;
  PickResult out;
  const glm::ivec2 at = m.touch_target(x, y);
  x = at.x;
  y = at.y;
  const std::optional<glm::dvec3> bent = m.renderer->bent_point_at(x, y);
  if (!bent) return out;
  out.feature_id = m.renderer->feature_id_at(x, y);
  if (out.feature_id == 0) return out;
  out.hit = true;
  out.position_enu = m.deformation.unbend(*bent);
  if (m.frame) out.position_wgs84 = m.frame->to_geo(out.position_enu);
  out.feature_class = m.class_of(out.feature_id);
  if (out.feature_id < m.scene.features.size()) {
    const SceneFeature& f = m.scene.features[out.feature_id];
    out.kind = f.kind;
    out.name = f.name;
  } else if (is_overlay_id(out.feature_id)) {
    out.kind = out.feature_id == kVehicleId     ? "vehicle"
               : out.feature_id == kManoeuvreId ? "manoeuvre"
                                                : "route";
    if (m.route && out.feature_class != FeatureClass::vehicle) out.name = "route";
  }
  return out;
}

Status NavigationView::present() {
  if (impl_->last_skipped) return ok_status();  // the surface shows this frame already
  Status s = impl_->renderer->present(impl_->device);
  if (!s.ok()) {
    ++impl_->faults.present_failed;
    impl_->last_drawn.reset();  // the next frame draws
  }
  return s;
}
Image NavigationView::read_color() const {
  return impl_->renderer->read_color();
}
std::vector<std::uint32_t> NavigationView::read_feature_ids() const {
  return impl_->renderer->read_feature_ids();
}
Renderer& NavigationView::renderer() {
  return *impl_->renderer;
}
const panorama::Deformation& NavigationView::deformation() const {
  return impl_->deformation;
}
const StreetLabelFrame& NavigationView::street_labels() const {
  return impl_->labels.frame();
}
const std::vector<LandmarkScale>& NavigationView::landmarks() const {
  return impl_->labels.landmarks();
}

}  // namespace berann
