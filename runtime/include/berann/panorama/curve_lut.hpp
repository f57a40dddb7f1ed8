/// @file
/// What the vertex shader reads to bend: either a lookup table (RGBA32F texels of curve point
/// and normal, uniform in arc length, linearly interpolated) or analytic circular-arc pieces
/// (point, angle, curvature per piece, evaluated in closed form). Also the CPU emulation of
/// both, so benchmarks and tests measure exactly what the GPU computes.
#pragma once

#include <array>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec4.hpp>

#include <berann/panorama/arc_length_curve.hpp>

namespace berann::panorama {

inline constexpr int kArcPieces = 16;  ///< must match BERANN_BEND_ARCS in shaders/bend.glsl

/// texel i = (c_f, c_u, n_f, n_u) at arc length i * L / (resolution - 1); resolution >= 2.
std::vector<glm::vec4> build_curve_lut(const ArcLengthCurve& curve, int resolution);
/// Same, into a caller's buffer (no allocation once it has grown): for the frame loop.
void build_curve_lut(const ArcLengthCurve& curve, int resolution, std::vector<glm::vec4>& out);
/// piece k = (start f, start u, start angle, curvature) over [k, k+1] * L / kArcPieces.
std::array<glm::vec4, kArcPieces> build_arc_pieces(const ArcLengthCurve& curve);

/// (point, normal) in the bend plane at arc length a in [0, L], as the shader computes it.
struct CurveSample {
  glm::dvec2 point;
  glm::dvec2 normal;
};
CurveSample sample_lut(const std::vector<glm::vec4>& lut, double length, double a);
CurveSample sample_arcs(const std::array<glm::vec4, kArcPieces>& arcs, double length, double a);

}  // namespace berann::panorama
