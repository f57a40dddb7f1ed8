#include <berann/view/landmark_scaling.hpp>

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace berann {
namespace {

constexpr double kMinHeightM = 0.1;  // flatter than this: nothing to keep legible
constexpr int kSolveSteps = 8;       // the screen height grows monotonically with the scale
constexpr double kMargin = 1.01;     // solved for 1 % above the minimum

bool is_landmark(const SceneFeature& f) {
  return f.landmark || f.feature_class == FeatureClass::landmark;
}

}  // namespace

LandmarkScaler::LandmarkScaler(LandmarkStyle style) : style_(style) {}

LandmarkReport LandmarkScaler::set_scene(const Scene& scene, std::span<const Mesh* const> meshes) {
  report_ = {};
  landmarks_.clear();
  struct Extent {
    glm::dvec3 min{INFINITY}, max{-INFINITY};
  };
  std::unordered_map<std::uint32_t, Extent> extents;
  for (const SceneFeature& f : scene.features)
    if (f.id != 0 && is_landmark(f)) extents.emplace(f.id, Extent{});
  for (const Mesh* mesh : meshes) {
    for (const MeshVertex& v : mesh->vertices) {
      const auto it = extents.find(v.feature_id);
      if (it == extents.end()) continue;
      const glm::dvec3 p = mesh->origin_enu + glm::dvec3(v.position);
      it->second.min = glm::min(it->second.min, p);
      it->second.max = glm::max(it->second.max, p);
    }
  }
  for (const SceneFeature& f : scene.features) {
    const auto it = extents.find(f.id);
    if (it == extents.end()) continue;
    const Extent& e = it->second;
    const double height = e.max.z - e.min.z;
    if (!(height >= kMinHeightM)) {  // no vertices: +inf - -inf is NaN-free but min > max
      ++report_.without_footprint;
      if (report_.first_problem.empty())
        report_.first_problem = "landmark " + std::to_string(f.id) + " (\"" + f.name.substr(0, 40) +
                                "\") has no footprint or height in the drawn meshes; not scaled";
      continue;
    }
    LandmarkScale l;
    l.feature_id = f.id;
    l.pivot_enu = {0.5 * (e.min.x + e.max.x), 0.5 * (e.min.y + e.max.y), e.min.z};
    l.height_m = height;
    landmarks_.push_back(l);
  }
  report_.landmarks = landmarks_.size();
  return report_;
}

const std::vector<LandmarkScale>& LandmarkScaler::update(const Camera& camera,
                                                         const panorama::Deformation& bend) {
  const Projector proj(camera);
  const glm::dvec2 viewport(camera.viewport);
  for (LandmarkScale& l : landmarks_) {
    l.scale = 1.0f;
    l.in_view = false;
    l.screen_height_px = 0.0;
    const std::optional<glm::dvec3> base = proj.project(bend.point(l.pivot_enu));
    // The bent axis at scale s: the pivot's normal carries the height linearly.
    const auto top_at = [&](double s) {
      return proj.project(bend.point(l.pivot_enu + glm::dvec3(0.0, 0.0, s * l.height_m)));
    };
    std::optional<glm::dvec3> top = top_at(1.0);
    if (!base || !top) continue;
    const auto inside = [&](const glm::dvec3& p) {
      return p.x >= 0.0 && p.y >= 0.0 && p.x < viewport.x && p.y < viewport.y;
    };
    l.in_view = inside(*base) || inside(*top);
    if (!l.in_view) continue;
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
  }
  return landmarks_;
}

}  // namespace berann
