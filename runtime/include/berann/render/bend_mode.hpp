/// @file
/// How the vertex shader evaluates the bend: a curve LUT texture, analytic circular arcs, or not
/// at all (plain perspective). The values are the shader's u_mode (shaders/bend.glsl).
#pragma once

namespace berann {

enum class BendMode : int { off = 0, lut = 1, arcs = 2 };

}  // namespace berann
