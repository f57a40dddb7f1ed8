/// @file
/// The view camera: position and compass heading in ENU, a view angle (pitch below the
/// horizon, 0 = horizontal, 90 = straight down), a vertical field of view and a viewport.
/// Matrices are camera-relative (the camera at the origin), so floats on the GPU keep their
/// precision far from the scene origin. Pixel coordinates: origin top-left, y down, pixel
/// (i, j) covers [i, i+1) x [j, j+1). No GL here.
#pragma once

#include <optional>

#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <berann/core/angle.hpp>

namespace berann {

struct Camera {
  glm::dvec3 position_enu{0.0};
  double compass_rad = 0.0;  ///< clockwise from north
  Degrees view_angle{30.0};  ///< clamped to [0, 90]; NaN = 0
  Degrees vertical_fov{50.0};
  double near_m = 2.0;
  double far_m = 30000.0;
  glm::ivec2 viewport{1280, 720};

  glm::dvec2 forward() const;  ///< horizontal unit vector of the heading
  glm::dmat4 view() const;     ///< camera-relative world (world - position) -> eye
  glm::dmat4 projection() const;
  glm::dmat4 view_projection() const { return projection() * view(); }
  /// Pixel position of a world point, or nullopt behind the near plane.
  std::optional<glm::dvec2> project(const glm::dvec3& world_enu) const;
};

// A camera's projection computed once, for many points a frame (label placement): pixel x, y
// and the window depth in [0, 1] that the GPU's depth test compares; nullopt behind the near
// plane.
struct Projector {
  explicit Projector(const Camera& camera);
  std::optional<glm::dvec3> project(const glm::dvec3& world_enu) const;
  glm::dmat4 view_projection;
  glm::dvec3 eye_enu;
  glm::dvec2 viewport;
  double near_m;
};

}  // namespace berann
