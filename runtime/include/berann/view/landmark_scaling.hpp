/// @file
/// Adaptive landmark scaling (Glander et al. 2007, paper §3.5): a landmark grows with its
/// distance along the bent sheet so its screen height stays at or above
/// LandmarkStyle::min_height_px. It is scaled about its base pivot (the centre of its footprint
/// at its lowest point) before the bend — its height by the scale, its footprint by the scale's
/// square root — so its axis stays the sheet's normal at the pivot: upright in the bent frame. This
/// is the CPU side: the scale per landmark per frame from the deformation's twin (the screen height
/// of the bent axis, solved for the scale, at most max_scale); the GPU applies it from a
/// per-feature texture (shaders/landmark_scale.glsl, render/feature_styles). Not drawing, not
/// deciding what is a landmark (the bake does).
///
/// Where even max_scale leaves a landmark below min_height_px in height and in width (a wide,
/// low building is legible by its width), or where its top is hidden (the
/// renderer's occlusion probe at its top, answered a frame or more later), it turns into an
/// imposter: its picture from the best-view direction (the one of 8 azimuths, 25 degrees down,
/// that sees the most of its faces), drawn at load, shown standing on its base (or, hidden, on
/// its top) at LandmarkStyle::imposter_px, fading in and out over imposter_fade_frames.
///
/// Defined behaviour: a landmark with no vertices in the drawn meshes (no footprint) or no
/// height is never scaled, and counted; one behind the camera or off screen keeps scale 1 and
/// has no imposter; one whose top is off screen is never hidden; a probe not answered yet
/// keeps the last answer (none: not hidden).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <berann/panorama/deformation.hpp>
#include <berann/render/camera.hpp>
#include <berann/render/imposter.hpp>
#include <berann/scene/mesh.hpp>
#include <berann/scene/scene.hpp>
#include <berann/view/label_style.hpp>

namespace berann {

struct LandmarkScale {
  std::uint32_t feature_id = 0;
  glm::dvec3 pivot_enu{0.0};  ///< footprint centre at its base
  double height_m = 0.0;      ///< lowest to highest vertex
  double radius_m = 0.0;      ///< half the footprint's larger side
  float scale = 1.0f;
  bool in_view = false;           ///< its base or top projects into the viewport
  double screen_height_px = 0.0;  ///< of its bent axis at this scale (0 when not in view)
  glm::dvec2 top_px{0.0};         ///< the top of its axis on screen (where its name goes)
  float top_depth = 1.0f;         ///< window depth there
  glm::dvec2 base_px{0.0};        ///< its base pivot on screen
  float probe_depth = 1.0f;       ///< the occlusion probe's depth: the top, moved to the camera
  bool probe = false;             ///< its top is on screen: probed (else never hidden)
  double screen_width_px = 0.0;   ///< of its footprint across the view, at this scale
  bool too_small = false;         ///< height and width below min_height_px even at max_scale
  bool hidden = false;            ///< its top is hidden (the last probe answer)
  float imposter = 0.0f;          ///< the imposter's opacity, 0..1 (the transition)
};

struct LandmarkReport {
  std::size_t landmarks = 0;          ///< scaled landmarks
  std::size_t without_footprint = 0;  ///< landmark features with no vertices or no height
  std::string first_problem;
};

/// The direction (from the viewer towards the object, unit) of the 8 azimuths at 25 degrees
/// down that sees the largest projected area of front faces of `triangles` (3 per triangle);
/// ties and an empty list: the first, looking north.
glm::vec3 best_view_direction(std::span<const glm::vec3> triangles);

class LandmarkScaler {
 public:
  explicit LandmarkScaler(LandmarkStyle style = {});
  /// Each landmark's pivot and height from the meshes that are drawn: begin_scene(), add_mesh()
  /// of each, finish().
  LandmarkReport set_scene(const Scene& scene, std::span<const Mesh* const> meshes);
  /// A scene whose meshes arrive one by one (a streamed pack): no landmark until add_mesh()
  /// brings its vertices and finish() takes them.
  void begin_scene(const Scene& scene);
  /// One more drawn mesh: the landmarks' extents, and the triangles of those no earlier mesh
  /// held (their imposters). True where it changed a landmark.
  bool add_mesh(const Mesh& mesh);
  /// The landmarks from the meshes so far, in the scene's order; a landmark already there keeps
  /// its state (scale, imposter opacity, probe answer).
  const LandmarkReport& finish();
  const LandmarkReport& report() const { return report_; }
  /// The scales and imposter opacities of this frame (no allocation); `probes[i]`: the latest
  /// answer of landmark i's occlusion probe (may be empty).
  const std::vector<LandmarkScale>& update(const Camera& camera, const panorama::Deformation& bend,
                                           std::span<const ProbeResult> probes = {});
  const std::vector<LandmarkScale>& landmarks() const { return landmarks_; }
  const LandmarkStyle& style() const { return style_; }
  /// One imposter source per landmark (same order): its triangles about its pivot from the
  /// first mesh that held it, seen from best_view_direction, in `rgb`.
  std::vector<ImposterSource> imposter_sources(glm::vec3 rgb) const;

 private:
  LandmarkStyle style_;
  LandmarkReport report_;
  std::vector<LandmarkScale> landmarks_;
  struct Seen {
    glm::dvec3 min{INFINITY}, max{-INFINITY};
    std::vector<glm::dvec3> triangles;  ///< from the first mesh that held it (3 per triangle)
    bool has_triangles = false;
  };
  std::unordered_map<std::uint32_t, Seen> seen_;              ///< per landmark feature id
  std::vector<std::pair<std::uint32_t, std::string>> names_;  ///< scene order: id, name
};

}  // namespace berann
