// The view's labels and landmarks (NavigationView's steps, in their own unit): street labels
// placed along the bent streets clear of the route ribbon ahead and the vehicle, landmark
// scaling and names, and the landmark imposters (their atlas at load; per frame the imposter
// quads and the occlusion probes whose answers come back through the renderer).
// Private to the runtime; the public parts are street_labels.hpp and landmark_scaling.hpp.
#pragma once

#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <berann/panorama/deformation.hpp>
#include <berann/render/camera.hpp>
#include <berann/render/renderer.hpp>
#include <berann/scene/scene.hpp>
#include <berann/view/label_style.hpp>
#include <berann/view/landmark_scaling.hpp>
#include <berann/view/relevance.hpp>
#include <berann/view/route_overlay.hpp>
#include <berann/view/street_labels.hpp>

namespace berann {

struct ViewFrameStats;

class ViewLabels {
 public:
  using HeightFn = std::function<double(const glm::dvec2&)>;
  ViewLabels(const std::optional<LabelStyle>& style, glm::ivec2 size);

  // After a scene is loaded: the labels over the street surface and the atlas read from
  // `dir` (empty: none) to the renderer; each landmark's pivot, height and imposter from the
  // meshes that are drawn (a streamed pack: none yet, add_mesh() brings them).
  void prepare(const Scene& scene, const std::string& dir, const HeightFn& street_height,
               std::span<const Mesh* const> meshes, Renderer& renderer);
  // A streamed tile arrived: its landmarks (taken by the next refresh()), and for a base
  // tile (`ground`) the label heights over its bounds.
  void add_mesh(const Mesh& mesh, const Aabb* ground);
  // The landmarks the tiles brought since the last call, with their imposters rebuilt.
  void refresh(Renderer& renderer);
  // Before the renderer's passes: landmark scales (to the renderer), then labels, names,
  // imposters and probes. `route`: where the route ribbon ahead and the vehicle are (labels
  // keep clear of them).
  void update_landmarks(const Camera& camera, const panorama::Deformation& bend, Renderer& renderer,
                        ViewFrameStats& stats);
  void update_labels(const Camera& camera, const panorama::Deformation& bend,
                     std::span<const FeatureAppearance> relevance, const RouteOverlayInput& route,
                     const RouteOverlayStyle& route_style, const Scene& scene, Renderer& renderer,
                     ViewFrameStats& stats);

  const StreetLabelFrame& frame() const { return frame_; }
  const std::vector<LandmarkScale>& landmarks() const { return landmarks_.landmarks(); }
  // Whether an imposter is fading, or would start to on the next frame (frame skipping).
  bool imposters_changing() const;
  // The keep-out boxes of the last frame (tests).
  const std::vector<LabelKeepOut>& keep_out() const { return keep_out_; }

 private:
  void route_keep_out(const Camera& camera, const panorama::Deformation& bend,
                      const RouteOverlayInput& route, const RouteOverlayStyle& style);
  void add_landmark_names(const Scene& scene);
  void add_imposters();
  void set_imposters(Renderer& renderer);

  std::optional<LabelStyle> style_;
  glm::ivec2 size_;
  HeightFn street_height_;
  StreetLabeler labeler_;
  StreetLabelFrame frame_;
  LandmarkScaler landmarks_;
  std::vector<LandmarkScaleTexel> texels_;
  std::vector<ImposterCell> cells_;  // by landmark
  std::vector<ProbeResult> probes_;  // by landmark, the renderer's latest answers
  std::vector<TextQuad> imposter_quads_, probe_quads_;
  std::vector<LabelKeepOut> keep_out_;
  float spread_px_ = 8.0f;
  bool landmarks_changed_ = false;  // add_mesh() brought landmark vertices
};

}  // namespace berann
