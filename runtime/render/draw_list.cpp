#include <berann/render/draw_list.hpp>

#include <algorithm>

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

void DrawList::build(const std::vector<Aabb>& bounds, const panorama::Deformation& deformation,
                     const Camera& camera, bool cull, std::span<const std::uint8_t> enabled) {
  items_.clear();
  culled_ = 0;
  const glm::dvec3 cam = camera.position_enu;
  const glm::dmat4 vp = camera.view_projection();
  const bool bend = deformation.enabled();
  for (std::size_t i = 0; i < bounds.size(); ++i) {
    const Aabb& box = bounds[i];
    if (box.empty() || (i < enabled.size() && enabled[i] == 0)) continue;
    if (cull && outside_frustum(vp, cam, bend ? deformation.bent_bounds(box) : box)) {
      ++culled_;
      continue;
    }
    const glm::dvec3 centre = 0.5 * (box.min + box.max) - cam;
    items_.push_back({i, glm::dot(centre, centre)});
  }
  std::sort(items_.begin(), items_.end(), [](const DrawItem& a, const DrawItem& b) {
    return a.distance2_m2 < b.distance2_m2 || (a.distance2_m2 == b.distance2_m2 && a.mesh < b.mesh);
  });
}

}  // namespace berann
