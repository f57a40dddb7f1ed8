// What berann-nav draws and where its camera goes: a scene (the procedural city or a baked
// scene pack, uploaded to the renderer) and a path (a straight drive through the scene, or
// the fused pose of a replayed drive folder).
#pragma once

#include <memory>
#include <optional>
#include <string>

#include <glm/vec3.hpp>

#include <berann/core/result.hpp>
#include <berann/geo/local_frame.hpp>
#include <berann/render/renderer.hpp>
#include <berann/scene/height_field.hpp>
#include <berann/scene/mesh.hpp>

namespace berann::nav {

struct NavScene {
  std::string description;
  Aabb bounds_enu;
  double ground_z_m = 0.0;         // the reference plane of the bend
  std::optional<GeoPoint> origin;  // the pack's ENU origin (none for the procedural city)
  std::size_t tiles = 0;
  std::size_t tiles_failed = 0;
  HeightField terrain;  // empty: flat ground at ground_z_m
  double ground_height_at(const glm::dvec2& xy) const {
    return terrain.height_at(xy.x, xy.y).value_or(ground_z_m);
  }
};

// Uploads the procedural city (seeded).
NavScene upload_procedural_scene(std::uint64_t seed, Renderer& renderer);
// Loads a scene pack and uploads its base layer and the named LoA ("G0", "G1", "G2"). Tiles
// that fail to load are reported and skipped; the rest still draws.
Result<NavScene> upload_scene_pack(const std::string& dir, const std::string& loa,
                                   Renderer& renderer);

// Where the vehicle is at time t: the chase camera looks at it.
struct PathPose {
  glm::dvec3 target_enu{0.0};
  double compass_rad = 0.0;  // compass: clockwise from north
  std::string status;        // for the frame log ("straight", "fused", "dead_reckoning", ...)
};

class CameraPath {
 public:
  virtual ~CameraPath() = default;
  virtual double start_time_s() const = 0;
  // False when the path is over.
  virtual bool pose_at(double t_s, PathPose& out) = 0;
};

// A straight drive: from `start` along `compass_rad` (compass) at speed_mps.
std::unique_ptr<CameraPath> straight_path(const glm::dvec3& start, double compass_rad,
                                          double speed_mps);
// The path through a scene's middle, south to north (what --scene uses without --drive).
std::unique_ptr<CameraPath> scene_path(const NavScene& scene, double speed_mps);

}  // namespace berann::nav

namespace berann::nav {
// The fused, route-matched pose of a replayed drive folder (DriveReplay: the same code path
// as live input), in the scene's ENU frame when `scene_origin` is given. Errors name the file.
Result<std::unique_ptr<CameraPath>> drive_path(const std::string& dir,
                                               const std::optional<GeoPoint>& scene_origin,
                                               double ground_z_m);
}  // namespace berann::nav
