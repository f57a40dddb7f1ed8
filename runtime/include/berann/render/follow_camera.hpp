// A simple chase camera: looks at a target on the ground from behind and above, at the
// view angle alpha, from a distance that grows with alpha (steeper views see more). The
// full follow camera (look-ahead, smoothing) comes with the pose work; this is the chase
// position berann-nav and the benchmarks use.
#pragma once

#include <glm/vec3.hpp>

#include <berann/core/angle.hpp>
#include <berann/render/camera.hpp>

namespace berann {

struct ChaseParams {
  double distance_m = 160.0;        // eye to target at alpha = 0
  double steep_distance_m = 420.0;  // at alpha = 90
  double min_height_m = 12.0;
};

Camera chase_camera(const glm::dvec3& target_enu, double compass_rad, Degrees view_angle,
                    glm::ivec2 viewport, const ChaseParams& params = {});

}  // namespace berann
