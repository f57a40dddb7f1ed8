// CPU copies of the GPU contracts: attribute locations and outputs (shaders/attributes.glsl)
// and the std140 BendBlock (shaders/bend.glsl). tests/render/gl_layout_gltest.cpp checks them
// against the shader sources and the linked program.
#pragma once

#include <cstddef>

#include <glm/vec4.hpp>

#include <berann/panorama/curve_lut.hpp>
#include <berann/render/bend_mode.hpp>

namespace berann::gl_layout {

inline constexpr int kAttrPosition = 0;
inline constexpr int kAttrNormal = 1;
inline constexpr int kAttrFeatureId = 2;
inline constexpr int kAttrFeatureClass = 3;
inline constexpr int kOutColor = 0;
inline constexpr int kOutFeatureId = 1;
inline constexpr int kClassColors = 16;
inline constexpr int kFeatureStyleWidth = 2048;  // texels per row of the feature-id textures
inline constexpr int kLandmarkScaleUnit = 4;     // texture unit of u_landmark_scale
inline constexpr int kTextAttrPosition = 0;      // label.vert
inline constexpr int kTextAttrUv = 1;
inline constexpr int kTextAttrDepthAlpha = 2;

struct alignas(16) BendUniforms {
  glm::vec4 zone{0.0f};    // s, e, curve length, mode
  glm::vec4 axes{0.0f};    // forward.xy, right.xy
  glm::vec4 ground{0.0f};  // reference plane z relative to camera, LUT texels
  glm::vec4 end{0.0f};     // curve end point, end normal
  glm::vec4 arcs[panorama::kArcPieces];
};
static_assert(sizeof(BendUniforms) == 16 * (4 + panorama::kArcPieces), "std140 BendBlock size");
static_assert(offsetof(BendUniforms, arcs) == 64, "std140 BendBlock arcs offset");

}  // namespace berann::gl_layout
