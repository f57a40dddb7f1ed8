// Adaptive landmark scaling (Glander et al. 2007, paper §3.5): a landmark grows with its
// distance along the bent sheet so its screen height stays at or above
// LandmarkStyle::min_height_px. It is scaled about its base pivot (the centre of its footprint
// at its lowest point) before the bend — its height by the scale, its footprint by the scale's
// square root — so its axis stays the sheet's normal at the pivot: upright in the bent frame. This
// is the CPU side: the scale per landmark per frame from the deformation's twin (the screen height
// of the bent axis, solved for the scale, at most max_scale); the GPU applies it from a per-feature
// texture (shaders/landmark_scale.glsl, render/feature_styles). Not drawing, not deciding what is a
// landmark (the bake does).
//
// Defined behaviour: a landmark with no vertices in the drawn meshes (no footprint) or no
// height is never scaled, and counted; one behind the camera or off screen keeps scale 1.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <berann/panorama/deformation.hpp>
#include <berann/render/camera.hpp>
#include <berann/scene/mesh.hpp>
#include <berann/scene/scene.hpp>
#include <berann/view/label_style.hpp>

namespace berann {

struct LandmarkScale {
  std::uint32_t feature_id = 0;
  glm::dvec3 pivot_enu{0.0};  // footprint centre at its base
  double height_m = 0.0;      // lowest to highest vertex
  float scale = 1.0f;
  bool in_view = false;           // its base or top projects into the viewport
  double screen_height_px = 0.0;  // of its bent axis at this scale (0 when not in view)
  glm::dvec2 top_px{0.0};         // the top of its axis on screen (where its name goes)
  float top_depth = 1.0f;         // window depth there
};

struct LandmarkReport {
  std::size_t landmarks = 0;          // scaled landmarks
  std::size_t without_footprint = 0;  // landmark features with no vertices or no height
  std::string first_problem;
};

class LandmarkScaler {
 public:
  explicit LandmarkScaler(LandmarkStyle style = {});
  // Each landmark's pivot and height from the meshes that are drawn.
  LandmarkReport set_scene(const Scene& scene, std::span<const Mesh* const> meshes);
  const LandmarkReport& report() const { return report_; }
  // The scales of this frame (no allocation).
  const std::vector<LandmarkScale>& update(const Camera& camera, const panorama::Deformation& bend);
  const std::vector<LandmarkScale>& landmarks() const { return landmarks_; }
  const LandmarkStyle& style() const { return style_; }

 private:
  LandmarkStyle style_;
  LandmarkReport report_;
  std::vector<LandmarkScale> landmarks_;
};

}  // namespace berann
