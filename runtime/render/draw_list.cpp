#include <berann/render/draw_list.hpp>

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/vec4.hpp>

namespace berann {

bool outside_frustum(const glm::dmat4& view_projection, const glm::dvec3& camera_enu,
                     const Aabb& box) {
  int out[6] = {0, 0, 0, 0, 0, 0};
  for (int i = 0; i < 8; ++i) {
    const glm::dvec3 p((i & 1) ? box.max.x : box.min.x, (i & 2) ? box.max.y : box.min.y,
                       (i & 4) ? box.max.z : box.min.z);
    const glm::dvec4 c = view_projection * glm::dvec4(p - camera_enu, 1.0);
    out[0] += c.x < -c.w;
    out[1] += c.x > c.w;
    out[2] += c.y < -c.w;
    out[3] += c.y > c.w;
    out[4] += c.z < -c.w;
    out[5] += c.z > c.w;
  }
  return std::any_of(std::begin(out), std::end(out), [](int k) { return k == 8; });
}

std::pair<double, double> ahead_range(const Aabb& box, glm::dvec2 camera_xy, glm::dvec2 forward) {
  double d0 = INFINITY, d1 = -INFINITY;
  for (int c = 0; c < 4; ++c) {
    const glm::dvec2 p((c & 1) ? box.max.x : box.min.x, (c & 2) ? box.max.y : box.min.y);
    const double d = glm::dot(p - camera_xy, forward);
    d0 = std::min(d0, d);
    d1 = std::max(d1, d);
  }
  return {d0, d1};
}

void DrawList::build(const std::vector<Aabb>& bounds, const panorama::Deformation& deformation,
                     const Camera& camera, bool cull, std::span<const std::uint8_t> enabled,
                     const DrawZones& zones) {
  items_.clear();
  culled_ = zoned_ = out_of_zone_ = 0;
  const bool zoning = zones.zones != nullptr && zones.zones->count > 0;
  const glm::dvec3 cam = camera.position_enu;
  const glm::dmat4 vp = camera.view_projection();
  const bool bend = deformation.enabled();
  for (std::size_t i = 0; i < bounds.size(); ++i) {
    const Aabb& box = bounds[i];
    if (box.empty() || (i < enabled.size() && enabled[i] == 0)) continue;
    bool zoned = false;
    const int layer = i < zones.layers.size() ? zones.layers[i] : DrawZones::kAlwaysDrawn;
    if (zoning && layer != DrawZones::kAlwaysDrawn) {
      const auto [d0, d1] = ahead_range(box, glm::dvec2(cam), zones.forward);
      const bool forced = i < enabled.size() && enabled[i] == 2;
      if (!forced && !zones.zones->reaches(layer, d0, d1)) {
        ++out_of_zone_;
        continue;
      }
      zoned = forced || !zones.zones->inside_core(layer, d0, d1);
    }
    if (cull && outside_frustum(vp, cam, bend ? deformation.bent_bounds(box) : box)) {
      ++culled_;
      continue;
    }
    const glm::dvec3 centre = 0.5 * (box.min + box.max) - cam;
    items_.push_back({i, glm::dot(centre, centre), zoned});
    zoned_ += zoned;
  }
  std::sort(items_.begin(), items_.end(), [](const DrawItem& a, const DrawItem& b) {
    return a.distance2_m2 < b.distance2_m2 || (a.distance2_m2 == b.distance2_m2 && a.mesh < b.mesh);
  });
}

}  // namespace berann
