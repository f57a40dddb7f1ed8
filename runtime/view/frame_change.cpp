#include "view/frame_change.hpp"

#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

namespace berann {
namespace {

constexpr double kPositionM = 0.01;
constexpr double kAngleRad = 1e-4;
constexpr double kNight = 1e-3;

bool angle_moved(double a_rad, double b_rad) {
  const double d = std::remainder(a_rad - b_rad, 2.0 * std::numbers::pi);
  return !(std::abs(d) <= kAngleRad);  // NaN: moved
}

bool moved(const glm::dvec3& a, const glm::dvec3& b) {
  return !(glm::length(a - b) <= kPositionM);
}

}  // namespace

bool frame_differs(const FrameInputs& d, const FrameInputs& n) {
  const Camera &a = d.camera, &b = n.camera;
  if (d.generation != n.generation || n.labels_fading || d.labels_fading) return true;
  if (moved(a.position_enu, b.position_enu) || angle_moved(a.compass_rad, b.compass_rad) ||
      angle_moved(a.view_angle.radians().value, b.view_angle.radians().value) ||
      angle_moved(a.vertical_fov.radians().value, b.vertical_fov.radians().value) ||
      a.viewport != b.viewport || a.near_m != b.near_m || a.far_m != b.far_m)
    return true;
  if (d.vehicle_valid != n.vehicle_valid || d.pose_status != n.pose_status ||
      d.has_next_turn != n.has_next_turn)
    return true;
  if (n.vehicle_valid && (moved(glm::dvec3(d.vehicle_enu, 0.0), glm::dvec3(n.vehicle_enu, 0.0)) ||
                          angle_moved(d.vehicle_yaw_enu_rad, n.vehicle_yaw_enu_rad)))
    return true;
  if (!(std::abs(d.route_progress_m - n.route_progress_m) <= kPositionM)) return true;
  if (n.has_next_turn && !(std::abs(d.next_turn_s_m - n.next_turn_s_m) <= kPositionM)) return true;
  return !(std::abs(d.night - n.night) <= kNight);
}

bool labels_fading(const StreetLabelFrame& frame) {
  for (const PlacedLabel& l : frame.labels)
    if (l.placed ? l.alpha < 1.0f : l.alpha > 0.0f) return true;
  return false;
}

}  // namespace berann
