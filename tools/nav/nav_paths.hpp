// Where berann-nav's vehicle goes: a straight drive through the scene (no GNSS: the view is
// given a target), or the fused, route-matched pose of a replayed drive folder (DriveReplay:
// the same PoseSession code path as live input). Each step feeds the navigation view.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include <glm/vec3.hpp>

#include <berann/core/result.hpp>
#include <berann/geo/local_frame.hpp>
#include <berann/geo/route_file.hpp>
#include <berann/view/navigation_view.hpp>

namespace berann::nav {

class VehiclePath {
 public:
  virtual ~VehiclePath() = default;
  virtual double start_time_s() const = 0;
  // Feeds the view the vehicle at time t. False when the path is over.
  virtual bool step(double t_s, NavigationView& view) = 0;
  // The route this path drives, when it has one (a drive folder's route.gpx).
  virtual std::optional<Route> route() const { return std::nullopt; }
};

// From `start` along `compass_rad` (clockwise from north) at speed_mps.
std::unique_ptr<VehiclePath> straight_path(const glm::dvec3& start, double compass_rad,
                                           double speed_mps);

// A drive folder replayed in the scene's ENU frame (`scene_origin`; none: the drive's own).
// `route_path` overrides the folder's route.gpx. Errors name the file.
Result<std::unique_ptr<VehiclePath>> drive_path(const std::string& dir,
                                                const std::optional<GeoPoint>& scene_origin,
                                                const std::string& route_path);

}  // namespace berann::nav
