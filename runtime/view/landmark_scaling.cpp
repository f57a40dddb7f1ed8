#include <berann/view/landmark_scaling.hpp>

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include <glm/common.hpp>
#include <glm/vector_relational.hpp>

namespace berann {
namespace {

constexpr double kMinHeightM = 0.1;      // flatter than this: nothing to keep legible
constexpr int kSolveSteps = 8;           // the screen height grows monotonically with the scale
constexpr double kMargin = 1.01;         // solved for 1 % above the minimum
constexpr double kTooSmallEnter = 0.9;   // hysteresis: an imposter below 90 % of the minimum,
                                         // the landmark again from 100 %
constexpr double kProbeToCameraM = 2.0;  // the probe stands this far in front of the top
constexpr double kProbeToCameraShare = 0.02;  // ... plus this share of the landmark's height
constexpr int kViews = 8;
constexpr double kViewDownDeg = 25.0;

bool is_landmark(const SceneFeature& f) {
  return f.landmark || f.feature_class == FeatureClass::landmark;
}

}  // namespace

glm::vec3 best_view_direction(std::span<const glm::vec3> triangles) {
  const double down = kViewDownDeg * M_PI / 180.0;
  glm::vec3 best(0.0f, float(std::cos(down)), float(-std::sin(down)));
  double best_area = 0.0;
  for (int k = 0; k < kViews; ++k) {
    const double az = 2.0 * M_PI * k / kViews;  // compass: 0 looking north
    const glm::dvec3 d(std::sin(az) * std::cos(down), std::cos(az) * std::cos(down),
                       -std::sin(down));
    double area = 0.0;
    for (std::size_t t = 0; t + 2 < triangles.size(); t += 3) {
      const glm::dvec3 a(triangles[t]), b(triangles[t + 1]), c(triangles[t + 2]);
      const glm::dvec3 n = glm::cross(b - a, c - a);  // twice the area, outward for CCW faces
      area += std::max(0.0, -glm::dot(n, d));
    }
    if (area > best_area * (1.0 + 1e-9)) {
      best_area = area;
      best = glm::vec3(d);
    }
  }
  return best;
}

std::vector<ImposterSource> LandmarkScaler::imposter_sources(glm::vec3 rgb) const {
  std::vector<ImposterSource> out(landmarks_.size());
  for (std::size_t i = 0; i < landmarks_.size(); ++i) {
    const auto it = seen_.find(landmarks_[i].feature_id);
    if (it == seen_.end()) continue;
    const glm::dvec3 pivot = landmarks_[i].pivot_enu;
    for (const glm::dvec3& p : it->second.triangles)
      out[i].triangles.push_back(glm::vec3(p - pivot));
    out[i].view_dir = best_view_direction(out[i].triangles);
    out[i].rgb = rgb;
  }
  return out;
}

LandmarkScaler::LandmarkScaler(LandmarkStyle style) : style_(style) {}

void LandmarkScaler::begin_scene(const Scene& scene) {
  report_ = {};
  landmarks_.clear();
  seen_.clear();
  names_.clear();
  for (const SceneFeature& f : scene.features)
    if (f.id != 0 && is_landmark(f)) {
      seen_.emplace(f.id, Seen{});
      names_.push_back({f.id, std::string(scene.name(f).substr(0, 40))});
    }
}

bool LandmarkScaler::add_mesh(const Mesh& mesh) {
  bool changed = false;
  std::uint32_t last = 0;
  Seen* at = nullptr;
  std::vector<Seen*>
      started;  // landmarks whose triangles this mesh gives (the first that has them)
  for (const MeshVertex& v : mesh.vertices) {
    if (v.feature_id != last || at == nullptr) {
      last = v.feature_id;
      const auto it = seen_.find(v.feature_id);
      at = it == seen_.end() ? nullptr : &it->second;
    }
    if (at == nullptr) continue;
    const glm::dvec3 p = mesh.origin_enu + glm::dvec3(v.position);
    if (glm::any(glm::lessThan(p, at->min)) || glm::any(glm::greaterThan(p, at->max))) {
      at->min = glm::min(at->min, p);
      at->max = glm::max(at->max, p);
      changed = true;
    }
  }
  for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const MeshVertex& v0 = mesh.vertices[mesh.indices[t]];
    const auto it = seen_.find(v0.feature_id);
    if (it == seen_.end()) continue;
    Seen& s = it->second;
    if (s.has_triangles && std::find(started.begin(), started.end(), &s) == started.end()) continue;
    if (!s.has_triangles) started.push_back(&s), s.has_triangles = true;
    for (int k = 0; k < 3; ++k)
      s.triangles.push_back(mesh.origin_enu +
                            glm::dvec3(mesh.vertices[mesh.indices[t + std::size_t(k)]].position));
  }
  return changed || !started.empty();
}

const LandmarkReport& LandmarkScaler::finish() {
  report_ = {};
  std::vector<LandmarkScale> before = std::move(landmarks_);
  landmarks_.clear();
  std::size_t k = 0;  // `before` is in scene order too
  for (const auto& [id, name] : names_) {
    const Seen& e = seen_.at(id);
    const double height = e.max.z - e.min.z;
    if (!(height >= kMinHeightM)) {  // no vertices: min > max
      ++report_.without_footprint;
      if (report_.first_problem.empty())
        report_.first_problem = "landmark " + std::to_string(id) + " (\"" + name +
                                "\") has no footprint or height in the drawn meshes; not scaled";
      continue;
    }
    while (k < before.size() && before[k].feature_id < id) ++k;
    LandmarkScale l = k < before.size() && before[k].feature_id == id ? before[k] : LandmarkScale{};
    l.feature_id = id;
    l.pivot_enu = {0.5 * (e.min.x + e.max.x), 0.5 * (e.min.y + e.max.y), e.min.z};
    l.height_m = height;
    l.radius_m = 0.5 * std::max(e.max.x - e.min.x, e.max.y - e.min.y);
    landmarks_.push_back(l);
  }
  report_.landmarks = landmarks_.size();
  return report_;
}

LandmarkReport LandmarkScaler::set_scene(const Scene& scene, std::span<const Mesh* const> meshes) {
  begin_scene(scene);
  for (const Mesh* mesh : meshes) add_mesh(*mesh);
  return finish();
}

const std::vector<LandmarkScale>& LandmarkScaler::update(const Camera& camera,
                                                         const panorama::Deformation& bend,
                                                         std::span<const ProbeResult> probes) {
  const Projector proj(camera);
  const glm::dvec2 viewport(camera.viewport);
  const float fade = 1.0f / float(std::max(1, style_.imposter_fade_frames));
  for (std::size_t i = 0; i < landmarks_.size(); ++i) {
    LandmarkScale& l = landmarks_[i];
    const bool was_too_small = l.too_small;
    if (l.probe && i < probes.size() && probes[i] != ProbeResult::unknown)
      l.hidden = probes[i] == ProbeResult::hidden;
    l.scale = 1.0f;
    l.in_view = false;
    l.too_small = false;
    l.screen_height_px = 0.0;
    l.screen_width_px = 0.0;
    const std::optional<glm::dvec3> base = proj.project(bend.point(l.pivot_enu));
    // The bent axis at scale s: the pivot's normal carries the height linearly.
    const auto top_at = [&](double s) {
      return proj.project(bend.point(l.pivot_enu + glm::dvec3(0.0, 0.0, s * l.height_m)));
    };
    std::optional<glm::dvec3> top = top_at(1.0);
    const auto inside = [&](const glm::dvec3& p) {
      return p.x >= 0.0 && p.y >= 0.0 && p.x < viewport.x && p.y < viewport.y;
    };
    l.in_view = base && top && (inside(*base) || inside(*top));
    if (!l.in_view) {
      l.imposter = 0.0f;  // gone at once off screen, like a label
      l.hidden = false;
      l.probe = false;
      continue;
    }
    double s = 1.0;
    double h = std::fabs(top->y - base->y);
    const double target = style_.min_height_px * kMargin;
    if (style_.enabled && h < style_.min_height_px) {
      for (int step = 0; step < kSolveSteps && h < target; ++step) {
        s = std::min(style_.max_scale, s * target / std::max(h, 1e-3));
        const std::optional<glm::dvec3> t = top_at(s);
        if (!t) break;
        top = t;
        h = std::fabs(top->y - base->y);
        if (s >= style_.max_scale) break;
      }
    }
    l.scale = static_cast<float>(s);
    l.screen_height_px = h;
    l.top_px = glm::dvec2(*top);
    l.top_depth = static_cast<float>(top->z);
    l.base_px = glm::dvec2(*base);
    // Its width across the view at the base (the footprint grows by the scale's square root).
    const glm::dvec2 ahead = camera.forward();
    const glm::dvec2 across(ahead.y, -ahead.x);  // the camera's right
    const glm::dvec3 side(across * (std::sqrt(s) * l.radius_m), 0.0);
    const auto left = proj.project(bend.point(l.pivot_enu - side));
    const auto right = proj.project(bend.point(l.pivot_enu + side));
    l.screen_width_px = left && right ? glm::length(glm::dvec2(*right) - glm::dvec2(*left)) : 0.0;
    l.too_small =
        style_.enabled && std::max(h, l.screen_width_px) <
                              style_.min_height_px * (was_too_small ? 1.0 : kTooSmallEnter);
    // The probe: the bent top, moved towards the camera so the landmark's own roof passes.
    const glm::dvec3 bent_top = bend.point(l.pivot_enu + glm::dvec3(0.0, 0.0, s * l.height_m));
    const glm::dvec3 to_camera = camera.position_enu - bent_top;
    const double d = glm::length(to_camera);
    const double margin = std::min(0.5 * d, kProbeToCameraM + kProbeToCameraShare * l.height_m);
    const std::optional<glm::dvec3> probe =
        d > 0.0 ? proj.project(bent_top + to_camera * (margin / d)) : std::nullopt;
    l.probe_depth = probe ? static_cast<float>(probe->z) : l.top_depth;
    l.probe = inside(*top);
    if (!l.probe) l.hidden = false;
    const bool want = style_.imposters && (l.too_small || l.hidden);
    l.imposter = std::clamp(l.imposter + (want ? fade : -fade), 0.0f, 1.0f);
  }
  return landmarks_;
}

}  // namespace berann
