#include "view/view_labels.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <glm/geometric.hpp>

#include <berann/core/elapsed.hpp>
#include <berann/core/log.hpp>
#include <berann/render/image.hpp>
#include <berann/view/navigation_view.hpp>

namespace berann {
namespace {

using Clock = SteadyClock;

constexpr double kKeepOutStepM = 10.0;     // route samples for the labels' keep-out
constexpr double kKeepOutAheadM = 1500.0;  // ... this far ahead of the vehicle
constexpr double kKeepOutBehindM = 15.0;   // ... and behind it
constexpr float kKeepOutMarginPx = 2.0f;
constexpr float kProbeHalfPx = 2.0f;                    // the occlusion probe: 4 x 4 px at the top
constexpr glm::vec3 kImposterRgb{0.86f, 0.62f, 0.42f};  // the landmarks' warm stone

LabelKeepOut box_around(glm::vec2 centre, float half) {
  return {centre - glm::vec2(half), centre + glm::vec2(half)};
}

TextQuad screen_quad(glm::vec2 lo, glm::vec2 hi, glm::vec2 uv_min, glm::vec2 uv_max, float depth,
                     float alpha) {
  TextQuad q;
  q.corner_px[0] = {lo.x, hi.y};  // bottom-left (y down)
  q.corner_px[1] = {hi.x, hi.y};
  q.corner_px[2] = {hi.x, lo.y};
  q.corner_px[3] = {lo.x, lo.y};
  q.uv_min = uv_min;
  q.uv_max = uv_max;
  q.depth = depth;
  q.alpha = alpha;
  return q;
}

}  // namespace

ViewLabels::ViewLabels(const std::optional<LabelStyle>& style, glm::ivec2 size)
    : style_(style),
      size_(size),
      labeler_(style ? style->streets : StreetLabelStyle{}),
      landmarks_(style ? style->landmarks : LandmarkStyle{}) {}

void ViewLabels::prepare(const Scene& scene, const std::string& dir, const HeightFn& street_height,
                         std::span<const Mesh* const> meshes, Renderer& renderer) {
  street_height_ = street_height;
  frame_ = {};
  texels_.clear();
  renderer.set_landmark_scales({});
  cells_ = renderer.set_imposter_sources({});
  renderer.set_imposters({}, {});
  probes_.clear();
  if (!style_) return;
  // Street labels and the glyph atlas.
  spread_px_ = scene.atlas.spread_px;
  bool text = !dir.empty() && !scene.atlas.image_file.empty();
  if (text) {
    const StreetLabelReport report = labeler_.set_scene(scene, street_height);
    if (!report.first_problem.empty())
      BERANN_LOG_WARN("%s: %zu labels, %zu skipped, %zu missing glyphs; first: %s", dir.c_str(),
                      report.labels, report.skipped_labels, report.missing_glyphs,
                      report.first_problem.c_str());
    auto png = read_png(dir + "/" + scene.atlas.image_file);
    if (png) {
      SdfAtlasImage atlas;
      atlas.width = png->width;
      atlas.height = png->height;
      atlas.spread_px = scene.atlas.spread_px;
      atlas.pixels.resize(std::size_t(png->width) * png->height);
      for (std::size_t i = 0; i < atlas.pixels.size(); ++i) atlas.pixels[i] = png->rgba[4 * i];
      renderer.set_text_atlas(atlas);
    } else {
      BERANN_LOG_WARN("%s: no street labels: %s", dir.c_str(), png.error().message.c_str());
      text = false;
    }
  }
  if (!text) {
    labeler_.set_scene(Scene{}, {});
    renderer.set_text_atlas({});
  }
  // Landmarks: pivots and heights, then their imposters.
  const LandmarkReport report = landmarks_.set_scene(scene, meshes);
  if (!report.first_problem.empty() && !meshes.empty())
    BERANN_LOG_WARN("%zu landmarks, %zu without a footprint; first: %s", report.landmarks,
                    report.without_footprint, report.first_problem.c_str());
  set_imposters(renderer);
}

void ViewLabels::set_imposters(Renderer& renderer) {
  if (style_->landmarks.imposters && !landmarks_.landmarks().empty()) {
    cells_ = renderer.set_imposter_sources(landmarks_.imposter_sources(kImposterRgb));
    const auto missing =
        std::count_if(cells_.begin(), cells_.end(), [](const ImposterCell& c) { return !c.ok; });
    if (missing > 0)
      BERANN_LOG_WARN("%zu landmarks, %zu without an imposter (empty, or beyond the atlas)",
                      cells_.size(), std::size_t(missing));
  }
  probes_.assign(landmarks_.landmarks().size(), ProbeResult::unknown);
}

void ViewLabels::add_mesh(const Mesh& mesh, const Aabb* ground) {
  if (!style_) return;
  if (landmarks_.add_mesh(mesh)) landmarks_changed_ = true;
  if (ground != nullptr) labeler_.update_heights(*ground, street_height_);
}

void ViewLabels::refresh(Renderer& renderer) {
  if (!style_ || !landmarks_changed_) return;
  landmarks_changed_ = false;
  landmarks_.finish();
  set_imposters(renderer);
}

bool ViewLabels::imposters_changing() const {
  if (!style_ || !style_->landmarks.imposters) return false;
  for (const LandmarkScale& l : landmarks_.landmarks()) {
    const bool want = l.in_view && (l.too_small || l.hidden);
    if (want ? l.imposter < 1.0f : l.imposter > 0.0f) return true;
  }
  return false;
}

void ViewLabels::update_landmarks(const Camera& camera, const panorama::Deformation& bend,
                                  Renderer& renderer, ViewFrameStats& stats) {
  if (!style_) return;
  const auto t0 = Clock::now();
  Camera c = camera;
  c.viewport = size_;
  for (std::size_t i = 0; i < probes_.size(); ++i) probes_[i] = renderer.imposter_probe(i);
  texels_.clear();
  for (const LandmarkScale& l : landmarks_.update(c, bend, probes_))
    if (l.scale != 1.0f) texels_.push_back({l.feature_id, l.scale, l.pivot_enu});
  renderer.set_landmark_scales(texels_);
  stats.labels_ms += ms_since(t0);
}

void ViewLabels::route_keep_out(const Camera& camera, const panorama::Deformation& bend,
                                const RouteOverlayInput& route, const RouteOverlayStyle& style) {
  keep_out_.clear();
  if (!style_ || !style_->streets.avoid_route) return;
  const Projector proj(camera);
  // Only boxes on or near the screen enter the collision grid (and its cell arithmetic).
  const glm::dvec2 view(camera.viewport);
  const auto near_screen = [&view](const glm::dvec3& p) {
    return p.x > -view.x && p.y > -view.y && p.x < 2.0 * view.x && p.y < 2.0 * view.y;
  };
  const auto ground = [&](const glm::dvec2& p) { return street_height_ ? street_height_(p) : 0.0; };
  if (route.route && route.route->pos_enu.size() >= 2) {
    const RoutePolyline& line = *route.route;
    const double s1 = std::min(line.length_m(), route.progress_s_m + kKeepOutAheadM);
    for (double s = std::max(0.0, route.progress_s_m - kKeepOutBehindM); s <= s1;
         s += kKeepOutStepM) {
      const glm::dvec2 p = line.point_at(s);
      const glm::dvec2 dir = line.point_at(s + 1.0) - line.point_at(s - 1.0);
      const double len = glm::length(dir);
      if (!(len > 0.0)) continue;
      const glm::dvec2 side = glm::dvec2(-dir.y, dir.x) / len * (0.5 * style.width_m);
      const auto c = proj.project(bend.point({p, ground(p)}));
      const auto e = proj.project(bend.point({p + side, ground(p + side)}));
      if (!c) continue;
      float half = float(0.5 * style.min_width_px);
      if (e) half = std::max(half, float(glm::length(glm::dvec2(*e) - glm::dvec2(*c))));
      // Samples kKeepOutStepM apart: the box reaches half a step along the route too.
      const auto next = proj.project(bend.point({line.point_at(s + kKeepOutStepM), ground(p)}));
      if (next)
        half = std::max(half, 0.5f * float(glm::length(glm::dvec2(*next) - glm::dvec2(*c))));
      if (near_screen(*c)) keep_out_.push_back(box_around(glm::vec2(*c), half + kKeepOutMarginPx));
    }
  }
  if (route.vehicle_valid) {
    const glm::dvec2 v = route.vehicle_enu;
    const auto c = proj.project(bend.point({v, ground(v)}));
    const auto e =
        proj.project(bend.point({v + glm::dvec2(0.5 * style.vehicle_length_m, 0.0), ground(v)}));
    if (c && near_screen(*c)) {
      float half = float(0.5 * style.vehicle_min_px);
      if (e) half = std::max(half, float(glm::length(glm::dvec2(*e) - glm::dvec2(*c))));
      keep_out_.push_back(box_around(glm::vec2(*c), half + kKeepOutMarginPx));
    }
  }
}

void ViewLabels::add_landmark_names(const Scene& scene) {
  const LandmarkStyle& st = style_->landmarks;
  if (!st.names) return;
  for (const LandmarkScale& l : landmarks_.landmarks()) {
    if (!l.in_view || l.feature_id >= scene.features.size()) continue;
    const std::string_view name = scene.name(scene.features[l.feature_id]);
    if (name.empty()) continue;
    // Above the landmark's top, or above its imposter once that shows.
    double top_y = l.top_px.y;
    if (l.imposter > 0.5f)
      top_y = std::min(top_y, (l.hidden ? l.top_px.y : l.base_px.y) - st.imposter_px);
    const glm::vec2 at(float(l.top_px.x), float(top_y - 0.8 * st.name_px));
    labeler_.lay_straight(name, at, 0.0f, float(st.name_px), l.imposter > 0.5f ? 0.0f : l.top_depth,
                          1.0f, frame_.quads);
  }
}

void ViewLabels::add_imposters() {
  imposter_quads_.clear();
  TextQuad no_probe;
  no_probe.alpha = 0.0f;  // the pass skips the slot
  probe_quads_.assign(landmarks_.landmarks().size(), no_probe);
  const double h = style_->landmarks.imposter_px;
  for (std::size_t i = 0; i < landmarks_.landmarks().size(); ++i) {
    const LandmarkScale& l = landmarks_.landmarks()[i];
    if (!l.in_view) continue;
    const glm::vec2 top(l.top_px);
    if (l.probe)
      probe_quads_[i] =
          screen_quad(top - kProbeHalfPx, top + kProbeHalfPx, {}, {}, l.probe_depth, 1.0f);
    if (l.imposter <= 0.0f || i >= cells_.size() || !cells_[i].ok) continue;
    // Standing on its base, or, hidden, on its top (above what hides it).
    const glm::dvec2 foot = l.hidden ? l.top_px : l.base_px;
    const double w = h * double(cells_[i].aspect);
    const glm::vec2 lo(float(foot.x - 0.5 * w), float(foot.y - h));
    const glm::vec2 hi(float(foot.x + 0.5 * w), float(foot.y));
    imposter_quads_.push_back(
        screen_quad(lo, hi, cells_[i].uv_min, cells_[i].uv_max, 0.0f, l.imposter));
  }
}

void ViewLabels::update_labels(const Camera& camera, const panorama::Deformation& bend,
                               std::span<const FeatureAppearance> relevance,
                               const RouteOverlayInput& route, const RouteOverlayStyle& route_style,
                               const Scene& scene, Renderer& renderer, ViewFrameStats& stats) {
  if (!style_) return;
  const auto t0 = Clock::now();
  Camera placed = camera;
  placed.viewport = size_;
  route_keep_out(placed, bend, route, route_style);
  labeler_.place(placed, bend, relevance, frame_, keep_out_);
  add_landmark_names(scene);
  const StreetLabelStyle& st = style_->streets;
  TextStyle text;
  text.text_rgb = st.text_rgb;
  text.halo_rgb = st.halo_rgb;
  // The halo in the atlas's distance units (0.5 = spread_px atlas pixels) at min_px text.
  const double atlas_px = st.halo_px * labeler_.atlas_pixel_size() / st.min_px;
  text.halo = float(std::clamp(0.5 * atlas_px / std::max(1.0, double(spread_px_)), 0.0, 0.45));
  renderer.set_text(frame_.quads, text);
  add_imposters();
  renderer.set_imposters(imposter_quads_, probe_quads_);
  for (const PlacedLabel& l : frame_.labels) stats.labels_placed += l.placed;
  stats.label_glyphs = frame_.quads.size();
  stats.labels_ms += ms_since(t0);
}

}  // namespace berann
