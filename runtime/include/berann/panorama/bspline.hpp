/// @file
/// A clamped uniform cubic B-spline in the (forward, up) plane: the shape of a panorama bend.
/// Evaluates points and first/second derivatives at a parameter u in [0, 1]. Does not know
/// about arc length (arc_length_curve.hpp) or about cameras (deformation.hpp).
#pragma once

#include <vector>

#include <glm/vec2.hpp>

namespace berann::panorama {

class BSpline {
 public:
  /// At least 2 control points (fewer are padded by repeating the last; an empty list gives
  /// the point (0, 0)). Degree min(3, n - 1); clamped, so it starts at the first point
  /// tangent to (p1 - p0) and ends at the last point.
  explicit BSpline(std::vector<glm::dvec2> control_points);
  /// Rebuilds from new control points, reusing the storage (no allocation once grown).
  void reset(const std::vector<glm::dvec2>& control_points);

  glm::dvec2 point(double u) const;
  glm::dvec2 derivative(double u) const;
  const std::vector<glm::dvec2>& control_points() const { return control_; }
  int degree() const { return degree_; }

 private:
  int span(double u) const;
  std::vector<glm::dvec2> control_;
  std::vector<double> knots_;
  std::vector<glm::dvec2> derivative_control_;  ///< degree - 1 spline of the derivative
  std::vector<double> derivative_knots_;
  int degree_ = 3;
};

}  // namespace berann::panorama
