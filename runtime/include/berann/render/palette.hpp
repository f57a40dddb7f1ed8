// The colours a frame is drawn with: one per feature class (from the feature-class table's
// colour column, the one source), the sky gradient and the edge strength. A value type the
// renderer uploads once; a night palette or a style file produces another Palette. No GL here.
#pragma once

#include <array>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <berann/scene/feature_class.hpp>

namespace berann {

struct Palette {
  std::array<glm::vec4, kFeatureClassCount> class_rgba{};
  glm::vec3 sky_top{0.55f, 0.70f, 0.90f};
  glm::vec3 sky_horizon{0.88f, 0.92f, 0.96f};  // also the clear colour
  float edge_strength = 0.35f;
  glm::vec3 fade{0.95f, 0.94f, 0.91f};  // what faded features (occluders of the route) tend to

  // The day palette: class colours from BERANN_FEATURE_CLASSES.
  static Palette day() {
    Palette p;
#define BERANN_X(name, id, text, r, g, b) p.class_rgba[id] = glm::vec4(r, g, b, 1.0f);
    BERANN_FEATURE_CLASSES(BERANN_X)
#undef BERANN_X
    return p;
  }
};

}  // namespace berann
