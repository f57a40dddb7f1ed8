/// @file
/// The route on screen, as geometry the renderer draws on the street surface: a ribbon along
/// the route polyline — the travelled part dimmed (class route_travelled), the next
/// `ahead_m` metres as the route proper (class route, the id the metrics count), the rest
/// beyond it in the same colour under its own id — a manoeuvre marker at the next turn, and
/// the vehicle marker at the displayed pose. Rebuilt every frame on the CPU (a few thousand
/// vertices): the ribbon is a width in metres widened to a minimum in pixels where the bent,
/// far part would get thinner than that, using the CPU twin of the bend and the camera.
/// Geometry only: no GL, no drawing, no route matching (the pose session does that).
#pragma once

#include <cstdint>
#include <functional>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <berann/geo/route_file.hpp>
#include <berann/panorama/deformation.hpp>
#include <berann/render/camera.hpp>
#include <berann/scene/mesh.hpp>

namespace berann {

/// Feature ids of what the view draws itself; scene features never reach this range.
inline constexpr std::uint32_t kOverlayIdBase = 0xFFFFFF00u;
inline constexpr std::uint32_t kRouteTravelledId = kOverlayIdBase + 1;
inline constexpr std::uint32_t kRouteAheadId = kOverlayIdBase + 2;  ///< the next ahead_m metres
inline constexpr std::uint32_t kRouteBeyondId = kOverlayIdBase + 3;
inline constexpr std::uint32_t kManoeuvreId = kOverlayIdBase + 4;
inline constexpr std::uint32_t kVehicleId = kOverlayIdBase + 5;
inline bool is_overlay_id(std::uint32_t id) {
  return id > kOverlayIdBase;
}

struct RouteOverlayStyle {
  double width_m = 9.0;          ///< ribbon width on the ground
  double min_width_px = 5.0;     ///< never thinner on screen than this
  double ahead_m = 2000.0;       ///< the part counted as "the route ahead" (metrics)
  double behind_m = 400.0;       ///< travelled part still drawn behind the vehicle
  double max_ahead_m = 12000.0;  ///< nothing drawn beyond this (far beyond the bent horizon)
  double step_m = 8.0;           ///< resampling step: chord sag on a 370 m bend ~ 2 cm
  /// Above the ground height: a constant plus a share of the distance to the camera, so the
  /// depth test keeps the overlay over a street surface the height samples miss by a little
  /// (about a pixel of screen shift at most: 0.3 m + 1.5 mm per metre).
  double lift_m = 0.3;
  double lift_per_m = 0.0015;
  double vehicle_length_m = 7.0;
  /// The vehicle over the ribbon it stands on: its corners sample the street heights that
  /// the ribbon only interpolates between its samples, so polygon offset alone can lose.
  double vehicle_lift_m = 0.5;
  double vehicle_min_px = 28.0;
  double manoeuvre_radius_m = 7.0;
  double manoeuvre_min_px = 12.0;
};

struct RouteOverlayInput {
  const RoutePolyline* route = nullptr;  ///< null or < 2 points: no ribbon
  double progress_s_m = 0.0;             ///< along the route (route matching)
  bool has_next_turn = false;
  double next_turn_s_m = 0.0;
  bool vehicle_valid = false;
  glm::dvec2 vehicle_enu{0.0};
  double vehicle_yaw_enu_rad = 0.0;
  /// Ground height at (x, y) ENU (terrain); null: the deformation's reference plane.
  std::function<double(const glm::dvec2&)> ground_height;
};

struct RouteOverlayStats {
  std::size_t ribbon_vertices = 0;
  double drawn_from_s_m = 0.0;
  double drawn_to_s_m = 0.0;
};

struct RouteOverlayMeshes {
  Mesh route;    ///< ribbon and manoeuvre marker
  Mesh vehicle;  ///< drawn after (on top of) the route
};

/// Builds the overlay meshes (origin at the camera's ground point) into `out`, reusing their
/// storage. Widths use `camera` and the bend in `deformation`.
RouteOverlayStats build_route_overlay(const RouteOverlayInput& in, const RouteOverlayStyle& style,
                                      const Camera& camera,
                                      const panorama::Deformation& deformation,
                                      RouteOverlayMeshes& out);

/// Metres per pixel at a world point seen through the bend: the bent point's distance to the
/// camera times the pixel's angular size. Never below 1 mm.
double metres_per_pixel(const Camera& camera, const panorama::Deformation& deformation,
                        const glm::dvec3& p_enu);

}  // namespace berann
