#include "view/frame_change.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

namespace berann {
namespace {

constexpr double kPixels = 0.5;  // motion on screen that counts
constexpr double kNight = 1e-3;

// The angle between a and b, wrapped; NaN when either is.
double turn(double a_rad, double b_rad) {
  return std::abs(std::remainder(a_rad - b_rad, 2.0 * std::numbers::pi));
}

}  // namespace

bool frame_differs(const FrameInputs& d, const FrameInputs& n) {
  const Camera &a = d.camera, &b = n.camera;
  if (d.generation != n.generation || n.labels_fading || d.labels_fading) return true;
  if (a.viewport != b.viewport || a.near_m != b.near_m || a.far_m != b.far_m ||
      d.vehicle_valid != n.vehicle_valid || d.pose_status != n.pose_status ||
      d.has_next_turn != n.has_next_turn)
    return true;
  // Half a pixel's angle: what any turn of the view may reach before it shows.
  const double fov = b.vertical_fov.radians().value;
  const double pixel_rad = kPixels * fov / std::max(1, b.viewport.y);
  const auto beyond = [](double change, double tolerance) { return !(change <= tolerance); };
  if (beyond(turn(a.compass_rad, b.compass_rad), pixel_rad) ||
      beyond(turn(a.view_angle.radians().value, b.view_angle.radians().value), pixel_rad) ||
      beyond(std::abs(fov - a.vertical_fov.radians().value), pixel_rad))
    return true;
  const double eye_height_m = std::max(1.0, b.position_enu.z - n.ground_z_m);
  if (beyond(glm::length(a.position_enu - b.position_enu), pixel_rad * eye_height_m)) return true;
  if (!n.vehicle_valid) return beyond(std::abs(d.night - n.night), kNight);
  // At the vehicle: its marker, the route's split into travelled and ahead, the manoeuvre.
  const double at_vehicle_m =
      pixel_rad * std::max(1.0, glm::length(n.vehicle_enu - b.position_enu));
  if (beyond(glm::length(d.vehicle_enu - n.vehicle_enu), at_vehicle_m) ||
      beyond(turn(d.vehicle_yaw_enu_rad, n.vehicle_yaw_enu_rad),
             kPixels / std::max(1.0, n.marker_half_px)) ||
      beyond(std::abs(d.route_progress_m - n.route_progress_m), at_vehicle_m) ||
      (n.has_next_turn && beyond(std::abs(d.next_turn_s_m - n.next_turn_s_m), at_vehicle_m)))
    return true;
  return beyond(std::abs(d.night - n.night), kNight);
}

bool labels_fading(const StreetLabelFrame& frame) {
  for (const PlacedLabel& l : frame.labels)
    if (l.placed ? l.alpha < 1.0f : l.alpha > 0.0f) return true;
  return false;
}

}  // namespace berann
