#include "nav_scene.hpp"

#include <algorithm>
#include <cmath>

#include <berann/core/log.hpp>
#include <berann/scene/procedural_city.hpp>
#include <berann/scene/scene_pack.hpp>

namespace berann::nav {

NavScene upload_procedural_scene(std::uint64_t seed, Renderer& renderer) {
  ProceduralCityOptions options;
  options.seed = seed;
  const ProceduralCity city = build_procedural_city(options);
  NavScene scene;
  scene.bounds_enu = {glm::dvec3(-0.5 * options.extent_m, -0.5 * options.extent_m, 0.0),
                      glm::dvec3(0.5 * options.extent_m, 0.5 * options.extent_m, 200.0)};
  for (const Mesh& tile : city.tiles) renderer.upload(tile);
  scene.tiles = city.tiles.size();
  scene.description = "procedural city (seed " + std::to_string(seed) + ", " +
                      std::to_string(city.building_count) + " buildings)";
  return scene;
}

Result<NavScene> upload_scene_pack(const std::string& dir, const std::string& loa,
                                   Renderer& renderer) {
  LoadReport report;
  auto pack = load_scene_pack(dir, report);
  if (!pack) return pack.error();
  bool known_loa = false;
  for (const SceneLoa& l : pack->loas) known_loa = known_loa || l.name == loa;
  if (!known_loa && !pack->loas.empty()) {
    std::string names;
    for (const SceneLoa& l : pack->loas) names += (names.empty() ? "" : ", ") + l.name;
    return Error{dir + ": no level of abstraction " + loa + " (the pack has " + names + ")"};
  }
  for (const std::string& e : report.errors) BERANN_LOG_WARN("%s", e.c_str());
  NavScene scene;
  scene.origin = pack->origin;
  scene.bounds_enu = pack->bounds_enu;
  scene.tiles_failed = report.tiles_failed;
  std::vector<const Mesh*> drawn;
  for (const SceneTile& tile : pack->tiles) {
    if (!tile.loaded || (tile.layer != kBaseLayer && tile.layer != loa)) continue;
    renderer.upload(tile.mesh);
    drawn.push_back(&tile.mesh);
    ++scene.tiles;
  }
  scene.terrain = HeightField::from_meshes(drawn, FeatureClass::terrain, 20.0);
  scene.ground_z_m = std::clamp(pack->bounds_enu.min.z, -500.0, 500.0);
  scene.description =
      "scene pack " + dir + " (" + loa + ", " + std::to_string(pack->features.size()) +
      " features, " + std::to_string(scene.tiles) + " tiles" +
      (report.tiles_failed ? ", " + std::to_string(report.tiles_failed) + " failed" : "") + ")";
  return scene;
}

namespace {
class StraightPath final : public CameraPath {
 public:
  StraightPath(const glm::dvec3& start, double heading, double speed)
      : start_(start), heading_(heading), speed_(speed) {}
  double start_time_s() const override { return 0.0; }
  bool pose_at(double t_s, PathPose& out) override {
    const glm::dvec3 dir(std::sin(heading_), std::cos(heading_), 0.0);
    out.target_enu = start_ + dir * (speed_ * t_s);
    out.compass_rad = heading_;
    out.status = "straight";
    return true;
  }

 private:
  glm::dvec3 start_;
  double heading_;
  double speed_;
};
}  // namespace

std::unique_ptr<CameraPath> straight_path(const glm::dvec3& start, double compass_rad,
                                          double speed_mps) {
  return std::make_unique<StraightPath>(start, compass_rad, speed_mps);
}

std::unique_ptr<CameraPath> scene_path(const NavScene& scene, double speed_mps) {
  const glm::dvec3 centre = 0.5 * (scene.bounds_enu.min + scene.bounds_enu.max);
  const double south =
      scene.bounds_enu.min.y + 0.25 * (scene.bounds_enu.max.y - scene.bounds_enu.min.y);
  return straight_path({centre.x, south, scene.ground_z_m}, 0.0, speed_mps);
}

}  // namespace berann::nav
