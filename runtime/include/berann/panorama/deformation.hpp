/// @file
/// The panorama deformation on the CPU (DESIGN §3): the same mapping the vertex shader applies
/// (shaders/bend.glsl), used for culling with bent bounds, label placement, tests and
/// benchmarks. Works in doubles relative to the camera, so it does not lose precision far
/// from the scene origin. Never returns NaN or infinity.
///
/// Defined behaviour:
/// - start_m < 0 is treated as 0; end_m - start_m < kMinTransitionM (or non-finite values)
///   disables the bend (identity): a zero-length transition would be a hinge;
/// - points at or behind the camera (d < s) are unchanged;
/// - a non-finite input point maps to the camera's ground point;
/// - coincident or collinear control points give the curve ArcLengthCurve defines.
#pragma once

#include <cmath>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <berann/core/aabb.hpp>
#include <berann/panorama/arc_length_curve.hpp>
#include <berann/panorama/curve_lut.hpp>
#include <berann/panorama/preset.hpp>

namespace berann::panorama {

inline constexpr double kMinTransitionM = 0.01;

/// Where the bend is anchored: the camera's position and its horizontal axes in ENU.
struct BendFrame {
  glm::dvec3 camera_enu{0.0};
  glm::dvec2 forward{0.0, 1.0};  ///< horizontal unit vector
  double ground_z_m = 0.0;       ///< the reference plane R
  glm::dvec2 right() const { return {forward.y, -forward.x}; }
  /// heading: clockwise from north (ENU +Y), as a compass.
  static BendFrame from_compass(const glm::dvec3& camera_enu, double compass_rad,
                                double ground_z_m);
};

class Deformation {
 public:
  /// Identity (no bend).
  explicit Deformation(const BendFrame& frame);
  Deformation(const PanoramaConfig& config, const BendFrame& frame);
  /// Rebuild in place for a new frame (no allocation once the storage has grown).
  void reset(const PanoramaConfig& config, const BendFrame& frame);
  void reset_identity(const BendFrame& frame);

  bool enabled() const { return enabled_; }
  double start_m() const { return start_m_; }
  double end_m() const { return end_m_; }
  const BendFrame& frame() const { return frame_; }
  const ArcLengthCurve& curve() const { return curve_; }

  /// Bent position of a world point (ENU), and the normal rotated with the curve.
  glm::dvec3 point(const glm::dvec3& p_enu) const;
  glm::dvec3 normal(const glm::dvec3& p_enu, const glm::dvec3& n) const;
  /// (forward, up-above-R) of a ground distance d ahead and height h: the bend in its plane.
  glm::dvec2 bend_plane(double d, double h) const {
    return bend_plane_with(d, h, [this](double a) { return exact_sample(a); });
  }
  /// The same mapping with the curve read through `sample(a) -> CurveSample`, a in [0, L]: the
  /// exact curve, or the GPU's LUT / arc evaluation emulated on the CPU (benchmarks measure
  /// exactly what the shader computes, with this one copy of the mapping).
  template <typename Sampler>
  glm::dvec2 bend_plane_with(double d, double h, Sampler sample) const;
  template <typename Sampler>
  glm::dvec3 point_with(const glm::dvec3& p_enu, Sampler sample) const;
  CurveSample exact_sample(double a) const { return {curve_.point(a), curve_.normal(a)}; }
  /// Conservative world AABB of the bent box: every bent point of `box` lies inside.
  Aabb bent_bounds(const Aabb& box) const;

  /// The inverse, for picking in bent space (deformation_inverse.cpp): the undeformed point
  /// whose bent position is `bent_enu`. Lateral offsets are unchanged; in the (forward, up)
  /// plane it solves bend_plane(d, h) = (f, u) for (d, h) with unbend_plane().
  glm::dvec3 unbend(const glm::dvec3& bent_enu) const;
  /// (f, u) -> (d, h). The bent sheet's profile G(d) (ground before s, the curve, the end
  /// tangent after e) is C1 and unit speed, so a preimage is a d where (f, u) - G(d) is along the
  /// normal N(d), and h = ((f, u) - G(d)) . N(d). Defined behaviour:
  /// - identity deformation: identity;
  /// - f < s (at or behind the camera, the focus zone, where point() is the identity):
  ///   unchanged;
  /// - f >= s: the preimage with the smallest |h|, i.e. the point of the profile nearest to
  ///   (f, u). It is the exact inverse of bend_plane() wherever (d, h) is that nearest point:
  ///   where 1 - h kappa > 0 with margin (any h on the side away from the bend's centre, up to
  ///   ~0.95 of the bend radius towards it), unless another part of the sheet comes closer.
  ///   Farther off the sheet, inside a strongly curved bend, several preimages exist; it
  ///   takes the nearest one seen by a scan of the curve in segments that turn at most
  ///   0.05 rad each (exactly the nearest when its distance is under
  ///   (1 - 0.05) / max_curvature()); ties go to the smallest d;
  /// - bend_plane(unbend_plane(f, u)) == (f, u) for every finite (f, u): every answer is a
  ///   true preimage (to ~1e-13 relative; tested to 1e-9);
  /// - non-finite input: (0, 0), the camera's ground point (as point() does); never NaN or
  ///   infinity for finite input.
  /// Cost: no allocation; a scan of 9 to 65 curve samples (~35 for the shipped presets) and a
  /// bracketed root solve (regula falsi, Illinois) of at most 60 steps, ~4 in practice: ~2 us.
  /// The shipped degressive presets bend up with a radius of ~370 m: above that height, near
  /// d = s + 450 m, point() itself folds, and no inverse can be exact there.
  glm::dvec2 unbend_plane(double f, double u) const;

 private:
  BendFrame frame_;
  bool enabled_ = false;
  double start_m_ = 0.0;
  double end_m_ = 0.0;
  BSpline spline_{{}};
  ArcLengthCurve curve_;
};

template <typename Sampler>
glm::dvec2 Deformation::bend_plane_with(double d, double h, Sampler sample) const {
  if (!enabled_ || d < start_m_) return {d, h};
  const double a = d - start_m_;
  const double length = curve_.length();
  const CurveSample c = sample(a < length ? a : length);
  glm::dvec2 fu = glm::dvec2(start_m_, 0.0) + c.point + h * c.normal;
  if (a > length) fu += (a - length) * glm::dvec2(c.normal.y, -c.normal.x);  // end tangent
  return fu;
}

template <typename Sampler>
glm::dvec3 Deformation::point_with(const glm::dvec3& p_enu, Sampler sample) const {
  const glm::dvec3& cam = frame_.camera_enu;
  if (!std::isfinite(p_enu.x) || !std::isfinite(p_enu.y) || !std::isfinite(p_enu.z))
    return {cam.x, cam.y, frame_.ground_z_m};
  const glm::dvec2 rel(p_enu.x - cam.x, p_enu.y - cam.y);
  const glm::dvec2 right = frame_.right();
  const double d = rel.x * frame_.forward.x + rel.y * frame_.forward.y;
  const double l = rel.x * right.x + rel.y * right.y;
  const glm::dvec2 fu = bend_plane_with(d, p_enu.z - frame_.ground_z_m, sample);
  const glm::dvec2 xy = glm::dvec2(cam.x, cam.y) + l * right + fu.x * frame_.forward;
  return {xy.x, xy.y, frame_.ground_z_m + fu.y};
}

}  // namespace berann::panorama
