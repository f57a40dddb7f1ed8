#include <berann/view/navigation_view.hpp>

#include "view/navigation_view_impl.hpp"

namespace berann {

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

void NavigationView::set_night_override(std::optional<bool> night) {
  impl_->day_night.set_override(night);
}

void NavigationView::set_light_sensor(bool night) {
  impl_->day_night.set_light_sensor(night);
}

void NavigationView::set_utc_time(double utc_s) {
  if (impl_->finite_or_count({utc_s})) impl_->day_night.set_utc(utc_s);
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
  double ground_ms = 0.0;  // tile streaming, not the view's own work (view_cpu_ms)
  if (m.tiles.open()) {    // the ground under the car before anything stands on it
    m.tiles.load_ground(m.vehicle_xy());
    m.start_enu.z = m.ground_height(glm::dvec2(m.start_enu));
    ground_ms = ms_since(t0);
  }
  FollowInput follow = m.vehicle_input(stats);
  const Camera camera = m.update_camera(follow, t_s, stats);
  RouteOverlayInput overlay = m.overlay_input();
  stats.route_progress_m = overlay.progress_s_m;
  m.update_palette(t_s, stats);
  stats.faults = m.faults;
  if (m.skip_unchanged(camera, overlay, stats)) {
    stats.frames = m.frame_counts;
    stats.view_cpu_ms = ms_since(t0) - ground_ms;
    return stats;
  }
  m.update_bend(camera, stats);
  m.update_relevance(camera, overlay.progress_s_m, stats);
  m.update_tiles(follow, camera, overlay.progress_s_m, stats);
  m.update_overlay(overlay, camera, stats);
  m.update_palette(t_s, stats);
  m.labels.update_landmarks(camera, m.deformation, *m.renderer, stats);
  std::span<const FeatureAppearance> appearance;
  if (m.relevance) appearance = m.relevance->appearance();
  m.labels.update_labels(camera, m.deformation, appearance, overlay, m.options.route_style, m.scene,
                         *m.renderer, stats);
  stats.tiles.update_ms += ground_ms;
  stats.view_cpu_ms = ms_since(t0) - stats.tiles.update_ms;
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
    out.kind = m.scene.kind(f);
    out.name = m.scene.name(f);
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
