#include <berann/render/camera.hpp>

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

namespace berann {
namespace {
double clamped_pitch_rad(Degrees a) {
  const double deg = std::isfinite(a.value) ? std::clamp(a.value, 0.0, 90.0) : 0.0;
  return Degrees(deg).radians().value;
}
}  // namespace

glm::dvec2 Camera::forward() const {
  const double h = std::isfinite(compass_rad) ? compass_rad : 0.0;
  return {std::sin(h), std::cos(h)};
}

glm::dmat4 Camera::view() const {
  const double pitch = clamped_pitch_rad(view_angle);
  const glm::dvec2 f2 = forward();
  const glm::dvec3 f(f2.x, f2.y, 0.0), right(f2.y, -f2.x, 0.0), z(0.0, 0.0, 1.0);
  const glm::dvec3 look = std::cos(pitch) * f - std::sin(pitch) * z;
  const glm::dvec3 up = std::sin(pitch) * f + std::cos(pitch) * z;
  glm::dmat4 m(1.0);  // rows: right, up, -look (column-major: m[col][row])
  for (int c = 0; c < 3; ++c) {
    m[c][0] = right[c];
    m[c][1] = up[c];
    m[c][2] = -look[c];
  }
  return m;
}

glm::dmat4 Camera::projection() const {
  const double fov =
      std::clamp(std::isfinite(vertical_fov.value) ? vertical_fov.value : 50.0, 1.0, 170.0);
  const double aspect = viewport.y > 0 ? double(viewport.x) / viewport.y : 1.0;
  return glm::perspective(Degrees(fov).radians().value, aspect, near_m, far_m);
}

std::optional<glm::dvec2> Camera::project(const glm::dvec3& world_enu) const {
  const std::optional<glm::dvec3> p = Projector(*this).project(world_enu);
  if (!p) return std::nullopt;
  return glm::dvec2(*p);
}

Projector::Projector(const Camera& camera)
    : view_projection(camera.view_projection()),
      eye_enu(camera.position_enu),
      viewport(camera.viewport),
      near_m(camera.near_m) {}

std::optional<glm::dvec3> Projector::project(const glm::dvec3& world_enu) const {
  const glm::dvec4 clip = view_projection * glm::dvec4(world_enu - eye_enu, 1.0);
  if (!(clip.w > near_m * 0.5)) return std::nullopt;
  const glm::dvec3 ndc = glm::dvec3(clip) / clip.w;
  return glm::dvec3((ndc.x * 0.5 + 0.5) * viewport.x, (0.5 - ndc.y * 0.5) * viewport.y,
                    ndc.z * 0.5 + 0.5);
}

}  // namespace berann
