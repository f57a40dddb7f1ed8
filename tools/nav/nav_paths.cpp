#include "nav_paths.hpp"

#include <cmath>

#include <berann/pose/drive_replay.hpp>

namespace berann::nav {
namespace {

class StraightPath final : public VehiclePath {
 public:
  StraightPath(const glm::dvec3& start, double compass_rad, double speed)
      : start_(start), compass_rad_(compass_rad), speed_(speed) {}
  double start_time_s() const override { return 0.0; }
  bool step(double t_s, NavigationView& view) override {
    const glm::dvec3 dir(std::sin(compass_rad_), std::cos(compass_rad_), 0.0);
    glm::dvec3 at = start_ + dir * (speed_ * t_s);
    at.z = view.ground_height_at(glm::dvec2(at));
    view.set_target(at, compass_rad_, speed_);
    return true;
  }

 private:
  glm::dvec3 start_;
  double compass_rad_;
  double speed_;
};

class DrivePath final : public VehiclePath {
 public:
  DrivePath(DriveReplay replay, std::optional<Route> route)
      : replay_(std::move(replay)), route_(std::move(route)) {}
  double start_time_s() const override { return replay_.start_time_s(); }
  bool step(double t_s, NavigationView& view) override {
    if (!replay_.step_until(t_s)) return false;
    view.set_pose(replay_.pose());
    return true;
  }
  std::optional<Route> route() const override { return route_; }

 private:
  DriveReplay replay_;
  std::optional<Route> route_;
};

}  // namespace

std::unique_ptr<VehiclePath> straight_path(const glm::dvec3& start, double compass_rad,
                                           double speed_mps) {
  return std::make_unique<StraightPath>(start, compass_rad, speed_mps);
}

Result<std::unique_ptr<VehiclePath>> drive_path(const std::string& dir,
                                                const std::optional<GeoPoint>& scene_origin,
                                                const std::string& route_path) {
  DriveReplayOptions options;
  options.session.origin = scene_origin;
  options.route_path = route_path;
  auto replay = DriveReplay::open(dir, options);
  if (!replay) return replay.error();
  std::optional<Route> route = replay->route();  // loaded once, by the replay
  return std::unique_ptr<VehiclePath>(
      std::make_unique<DrivePath>(std::move(replay).value(), std::move(route)));
}

}  // namespace berann::nav
