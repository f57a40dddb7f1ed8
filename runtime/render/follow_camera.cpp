#include <berann/render/follow_camera.hpp>

#include <algorithm>
#include <cmath>

namespace berann {

Camera chase_camera(const glm::dvec3& target_enu, double compass_rad, Degrees view_angle,
                    glm::ivec2 viewport, const ChaseParams& params) {
  Camera cam;
  const double alpha_deg =
      std::isfinite(view_angle.value) ? std::clamp(view_angle.value, 0.0, 90.0) : 0.0;
  const double alpha = Degrees(alpha_deg).radians().value;
  const double dist =
      params.distance_m + (params.steep_distance_m - params.distance_m) * std::sin(alpha);
  cam.compass_rad = compass_rad;
  cam.view_angle = Degrees(alpha_deg);
  cam.viewport = viewport;
  const glm::dvec2 f = cam.forward();
  // The view axis points at the target; keep a minimum height so alpha = 0 is not at ground level.
  const double height = std::max(dist * std::sin(alpha), params.min_height_m);
  const double back = dist * std::cos(alpha);
  cam.position_enu = target_enu + glm::dvec3(-back * f.x, -back * f.y, height);
  return cam;
}

}  // namespace berann
