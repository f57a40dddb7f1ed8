/// @file
/// ArcLengthCurve: a planar curve resampled by arc length, starting at (0, 0) with tangent
/// (1, 0), uniformly scaled to a given total length. It answers point, unit tangent, unit
/// normal and tangent angle at an arc length, exactly as the shader's LUT and analytic modes
/// are built from it. Degenerate input (coincident control points, zero length, a curve
/// that folds back) gives a defined curve: a zero-length curve is the straight ground.
#pragma once

#include <vector>

#include <glm/vec2.hpp>

#include <berann/panorama/bspline.hpp>

namespace berann::panorama {

class ArcLengthCurve {
 public:
  /// Straight ground of the given length.
  explicit ArcLengthCurve(double length_m = 1.0);
  /// Samples `spline` densely (adaptive, to tolerance_rel of its length), rotates and
  /// translates it so it starts at (0, 0) heading along +forward, and scales it to length_m.
  ArcLengthCurve(const BSpline& spline, double length_m, double tolerance_rel = 1e-7);
  /// The same as constructing anew, reusing the storage (the frame loop rebuilds every frame).
  void rebuild(const BSpline& spline, double length_m, double tolerance_rel = 1e-7);
  void rebuild_straight(double length_m);

  double length() const { return length_; }
  /// a in metres of arc; clamped to [0, length]. Beyond the end, deformation.hpp extends
  /// along the end tangent.
  glm::dvec2 point(double a) const;
  glm::dvec2 tangent(double a) const;
  glm::dvec2 normal(double a) const;  ///< tangent rotated +90 degrees (towards +up at start)
  double angle(double a) const;       ///< tangent angle, radians from +forward, continuous
  /// Max |curvature| (1/m) over the curve, from the sampled tangent angles.
  double max_curvature() const { return max_curvature_; }
  /// Arc-length estimate error of the reparameterization, relative (for tests/reporting).
  double tolerance_rel() const { return tolerance_rel_; }

 private:
  void build_from_angles();
  double length_ = 1.0;
  double tolerance_rel_ = 0.0;
  double max_curvature_ = 0.0;
  /// Uniform in arc length: sample i at a = i * step_.
  double step_ = 1.0;
  std::vector<double> angle_;       ///< tangent angle per sample (unwrapped)
  std::vector<glm::dvec2> points_;  ///< point per sample (integrated from angles)
  /// Scratch of rebuild(): cumulative spline lengths and raw samples.
  std::vector<double> cum_, finer_;
  std::vector<glm::dvec2> raw_;
};

}  // namespace berann::panorama
