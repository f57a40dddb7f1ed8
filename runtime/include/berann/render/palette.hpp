/// @file
/// The colours a frame is drawn with: one per feature class (from the feature-class table's
/// day and night colour columns, the one source), the sky gradient and the edge strength. A
/// value type the renderer uploads when it changes (Renderer::set_palette); mix() blends two,
/// so a day/night switch fades instead of landing in one frame. No GL here.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

#include <glm/common.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <berann/scene/feature_class.hpp>

namespace berann {

struct Palette {
  static constexpr std::size_t kStyleColors = 64;  // shaders/attributes.glsl BERANN_STYLE_COLORS
  std::array<glm::vec4, kFeatureClassCount> class_rgba{};
  // The map style (berann/view/map_style.hpp) at this palette's time of day: kind colours by
  // style index (0 unused: the class colour), crease and shore lines, tree signatures,
  // hachures, the far zones' flattening. All off (0) by default: the plain class look.
  std::array<glm::vec4, kStyleColors> style_rgba{};
  float crease_strength = 0.0f;
  glm::vec3 shore{0.0f};
  int shore_px = 0;
  glm::vec3 trees{0.0f};
  float tree_spacing_m = 0.0f;
  glm::vec3 hachures{0.0f};
  float hachure_spacing_m = 0.0f;
  float flatten = 0.0f;
  glm::vec3 sky_top{0.55f, 0.70f, 0.90f};
  glm::vec3 sky_horizon{0.88f, 0.92f, 0.96f};  ///< also the clear colour
  float edge_strength = 0.35f;
  glm::vec3 fade{0.95f, 0.94f, 0.91f};  ///< what faded features (occluders of the route) tend to

  /// The day palette: class colours from BERANN_FEATURE_CLASSES' day column.
  static Palette day() {
    Palette p;
#define BERANN_X(name, id, text, day, night) p.class_rgba[id] = glm::vec4(glm::vec3 day, 1.0f);
    BERANN_FEATURE_CLASSES(BERANN_X)
#undef BERANN_X
    return p;
  }
  /// The night palette: the night column, a dark sky, faded features tending to the dark
  /// ground, stronger edges (dark surfaces need them to read).
  static Palette night() {
    Palette p;
#define BERANN_X(name, id, text, day, night) p.class_rgba[id] = glm::vec4(glm::vec3 night, 1.0f);
    BERANN_FEATURE_CLASSES(BERANN_X)
#undef BERANN_X
    p.sky_top = {0.03f, 0.05f, 0.12f};
    p.sky_horizon = {0.10f, 0.13f, 0.22f};
    p.edge_strength = 0.5f;
    p.fade = {0.20f, 0.21f, 0.25f};
    return p;
  }
};

/// a at t = 0, b at t = 1, linear between (t clamped; NaN gives a).
inline Palette mix(const Palette& a, const Palette& b, double t) {
  const float w = std::isfinite(t) ? static_cast<float>(std::clamp(t, 0.0, 1.0)) : 0.0f;
  Palette p;
  for (std::size_t i = 0; i < p.class_rgba.size(); ++i)
    p.class_rgba[i] = glm::mix(a.class_rgba[i], b.class_rgba[i], w);
  p.sky_top = glm::mix(a.sky_top, b.sky_top, w);
  p.sky_horizon = glm::mix(a.sky_horizon, b.sky_horizon, w);
  p.edge_strength = a.edge_strength + (b.edge_strength - a.edge_strength) * w;
  p.fade = glm::mix(a.fade, b.fade, w);
  for (std::size_t i = 0; i < p.style_rgba.size(); ++i)
    p.style_rgba[i] = glm::mix(a.style_rgba[i], b.style_rgba[i], w);
  p.crease_strength = a.crease_strength + (b.crease_strength - a.crease_strength) * w;
  p.shore = glm::mix(a.shore, b.shore, w);
  p.shore_px = a.shore_px;
  p.trees = glm::mix(a.trees, b.trees, w);
  p.tree_spacing_m = a.tree_spacing_m;
  p.hachures = glm::mix(a.hachures, b.hachures, w);
  p.hachure_spacing_m = a.hachure_spacing_m;
  p.flatten = a.flatten;
  return p;
}

}  // namespace berann
