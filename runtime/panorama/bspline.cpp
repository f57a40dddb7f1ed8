#include <berann/panorama/bspline.hpp>

#include <algorithm>
#include <array>
#include <cmath>

namespace berann::panorama {

BSpline::BSpline(std::vector<glm::dvec2> control_points) {
  reset(control_points);
}

void BSpline::reset(const std::vector<glm::dvec2>& control_points) {
  control_.assign(control_points.begin(), control_points.end());
  if (control_.empty()) control_.push_back(glm::dvec2(0.0));
  if (control_.size() < 2) control_.push_back(control_.back());
  const int n = static_cast<int>(control_.size());
  degree_ = std::min(3, n - 1);
  // Clamped uniform knots: p+1 zeros, n-p-1 interior knots, p+1 ones.
  const int interior = n - degree_ - 1;
  knots_.assign(std::size_t(degree_ + 1), 0.0);
  for (int i = 1; i <= interior; ++i) knots_.push_back(static_cast<double>(i) / (interior + 1));
  knots_.insert(knots_.end(), degree_ + 1, 1.0);
  // The derivative is a B-spline of degree p-1 on knots_[1 .. end-1] with control points
  // Q_i = p (P_{i+1} - P_i) / (t_{i+p+1} - t_{i+1}).
  const int p = degree_;
  derivative_control_.resize(std::size_t(n - 1));
  for (int i = 0; i < n - 1; ++i) {
    const double denom = knots_[i + p + 1] - knots_[i + 1];
    derivative_control_[i] =
        denom > 0.0 ? (static_cast<double>(p) / denom) * (control_[i + 1] - control_[i])
                    : glm::dvec2(0.0);
  }
  derivative_knots_.assign(knots_.begin() + 1, knots_.end() - 1);
}

int BSpline::span(double u) const {
  const int n = static_cast<int>(control_.size());
  if (u >= knots_[n]) return n - 1;
  // Last knot index i with knots_[i] <= u, within [degree, n - 1].
  auto it = std::upper_bound(knots_.begin() + degree_, knots_.begin() + n, u);
  return static_cast<int>(it - knots_.begin()) - 1;
}

namespace {
// de Boor's algorithm on points `d` (degree p), knots `t`, span k.
glm::dvec2 de_boor(std::array<glm::dvec2, 4> d, const std::vector<double>& t, int p, int k,
                   double u) {
  for (int r = 1; r <= p; ++r) {
    for (int j = p; j >= r; --j) {
      const int i = j + k - p;
      const double denom = t[i + p - r + 1] - t[i];
      const double alpha = denom > 0.0 ? (u - t[i]) / denom : 0.0;
      d[j] = (1.0 - alpha) * d[j - 1] + alpha * d[j];
    }
  }
  return d[p];
}
}  // namespace

glm::dvec2 BSpline::point(double u) const {
  u = std::clamp(std::isfinite(u) ? u : 0.0, 0.0, 1.0);
  const int k = span(u);
  std::array<glm::dvec2, 4> d{};
  std::copy(control_.begin() + (k - degree_), control_.begin() + k + 1, d.begin());
  return de_boor(d, knots_, degree_, k, u);
}

glm::dvec2 BSpline::derivative(double u) const {
  u = std::clamp(std::isfinite(u) ? u : 0.0, 0.0, 1.0);
  const int p = degree_;
  if (p == 0) return glm::dvec2(0.0);
  const int n = static_cast<int>(control_.size());
  const std::vector<glm::dvec2>& q = derivative_control_;
  const std::vector<double>& t = derivative_knots_;
  const int k = span(u) - 1;  // span in the derivative's knot vector
  if (p - 1 == 0) return q[std::clamp(k, 0, n - 2)];
  std::array<glm::dvec2, 4> d{};
  std::copy(q.begin() + (k - (p - 1)), q.begin() + k + 1, d.begin());
  return de_boor(d, t, p - 1, k, u);
}

}  // namespace berann::panorama
