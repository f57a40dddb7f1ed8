#include <berann/core/angle.hpp>
#include <berann/pose/drive_replay.hpp>
#include "nav_scene.hpp"

namespace berann::nav {
namespace {

class DrivePath final : public CameraPath {
 public:
  DrivePath(DriveReplay replay, double ground_z_m)
      : replay_(std::move(replay)), ground_z_m_(ground_z_m) {}
  double start_time_s() const override { return replay_.start_time_s(); }
  bool pose_at(double t_s, PathPose& out) override {
    if (!replay_.step_until(t_s)) return false;
    const PoseEstimate& p = replay_.pose();
    if (p.valid()) {
      const glm::dvec2 pos = p.display_pos_enu();
      last_.target_enu = {pos.x, pos.y, ground_z_m_};
      if (p.status != PoseStatus::position_only)
        last_.compass_rad = compass_from_yaw_enu(p.display_yaw_enu_rad());
    }
    last_.status = to_string(p.status);
    if (p.route.matched) last_.status += "+matched";
    out = last_;  // before the first fix: the origin, looking north
    return true;
  }

 private:
  DriveReplay replay_;
  double ground_z_m_;
  PathPose last_;
};

}  // namespace

Result<std::unique_ptr<CameraPath>> drive_path(const std::string& dir,
                                               const std::optional<GeoPoint>& scene_origin,
                                               double ground_z_m) {
  DriveReplayOptions options;
  options.session.origin = scene_origin;
  auto replay = DriveReplay::open(dir, options);
  if (!replay) return replay.error();
  return std::unique_ptr<CameraPath>(
      std::make_unique<DrivePath>(std::move(replay).value(), ground_z_m));
}

}  // namespace berann::nav
