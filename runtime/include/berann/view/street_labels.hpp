/// @file
/// Street labels (paper §3.5) placed on the CPU with the deformation's twin: each label of the
/// scene pack (a street name and its centreline) is bent point by point, projected, and its
/// text laid along a straight-enough stretch of the projected street that is long enough,
/// glyph by glyph, upright (read left to right, flipped when the street runs right to left),
/// sized to text_height_m on the street clamped to [min_px, max_px]. Labels are taken in
/// priority order — labels placed last frame first (hysteresis), then by road class (the
/// street's kind: motorway before residential before path), relevance and length — and a
/// label is placed only where none of its glyph boxes meets a box already placed. A placed
/// label keeps its anchor on the street while the stretch there still fits (up to
/// keep_turn_deg); labels fade in and out over fade_frames. Output: glyph quads for the label
/// pass (depth-tested against the scene there) and what was placed, for tests and metrics.
///
/// Not drawing (render/label_pass), not choosing which streets are named (the bake).
/// Defined behaviour: a label with no text, fewer than two finite points or no length is
/// skipped and counted; a character missing from the atlas is drawn as the atlas's U+FFFD, else
/// '?', else a blank of the space's width, and counted; an atlas without glyphs places nothing.
/// No allocation per frame once the scratch storage has grown.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <glm/vec2.hpp>

#include <berann/core/aabb.hpp>
#include <berann/panorama/deformation.hpp>
#include <berann/render/camera.hpp>
#include <berann/render/text_quad.hpp>
#include <berann/scene/scene.hpp>
#include <berann/view/label_style.hpp>
#include <berann/view/relevance.hpp>

namespace berann {

/// Road class rank from a street's kind ("primary", "residential:bridge"): 0 motorway to
/// 7 unknown; lower is placed first.
int road_class_rank(std::string_view kind);

struct PlacedGlyph {
  glm::vec2 centre_px{0.0f};  ///< on the projected street centreline
  float angle_rad = 0.0f;     ///< the baseline's direction on screen (y down)
  float size_px = 0.0f;
};

struct PlacedLabel {
  std::size_t label = 0;  ///< index into Scene::labels
  std::uint32_t feature_id = 0;
  std::size_t first_glyph = 0, glyph_count = 0;  ///< into StreetLabelFrame::glyphs
  float alpha = 0.0f;
  bool placed = true;  ///< false: fading out where it was, no longer claiming its boxes
  glm::vec2 box_min{0.0f}, box_max{0.0f};  ///< the union of its glyph boxes (px)
};

struct StreetLabelFrame {
  std::vector<PlacedLabel> labels;
  std::vector<PlacedGlyph> glyphs;
  std::vector<TextQuad> quads;  ///< parallel to glyphs
  std::size_t candidates = 0;   ///< labels left after culling
  double placement_ms = 0.0;
};

/// A screen box no label may cover (the vehicle marker, the route ribbon ahead), px.
struct LabelKeepOut {
  glm::vec2 min_px{0.0f}, max_px{0.0f};
};

struct StreetLabelReport {
  std::size_t labels = 0;          ///< usable labels of the scene
  std::size_t skipped_labels = 0;  ///< no text, no length, non-finite points
  std::size_t missing_glyphs = 0;  ///< characters drawn with the replacement glyph
  std::string first_problem;       ///< the first skipped label or missing character, in words
};

class StreetLabeler {
 public:
  using HeightFn = std::function<double(const glm::dvec2&)>;
  explicit StreetLabeler(StreetLabelStyle style = {});
  ~StreetLabeler();
  StreetLabeler(StreetLabeler&&) noexcept;
  StreetLabeler& operator=(StreetLabeler&&) noexcept;

  /// The scene's labels and atlas metrics (the atlas image is the renderer's); `street_height`
  /// gives the street surface under a point (the label's polyline is 2D).
  StreetLabelReport set_scene(const Scene& scene, const HeightFn& street_height);
  /// The street surface changed inside `box` (a streamed base tile arrived): the heights of
  /// the label points there are read again (until then they stand at what the height
  /// function said before: the scene's lowest ground where nothing was read). A NaN height
  /// carries no glyph, as a point behind the eye.
  void update_heights(const Aabb& box, const HeightFn& street_height);
  const StreetLabelReport& report() const { return report_; }
  /// One frame: culls, places in priority order and fades. `relevance` by feature id (may be
  /// empty; its FeatureAppearance::relevance counts); no glyph box meets a `keep_out` box.
  /// The frame's vectors are reused.
  void place(const Camera& camera, const panorama::Deformation& bend,
             std::span<const FeatureAppearance> relevance, StreetLabelFrame& out,
             std::span<const LabelKeepOut> keep_out = {});
  /// Forget what was placed (a new scene, a jump of the camera).
  void reset_history();
  const StreetLabelStyle& style() const { return style_; }
  void set_style(const StreetLabelStyle& style);

  /// Lays `text` as a straight run of glyph quads centred at `centre_px` with its baseline at
  /// `angle_rad` (the landmark names): returns the glyph count appended to `quads`.
  std::size_t lay_straight(std::string_view text, glm::vec2 centre_px, float angle_rad,
                           float size_px, float depth, float alpha,
                           std::vector<TextQuad>& quads) const;

  /// Pixels of text per atlas pixel at `size_px`, and the atlas's line metrics (for tests).
  int atlas_pixel_size() const;

 private:
  struct Impl;
  StreetLabelStyle style_;
  StreetLabelReport report_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace berann
