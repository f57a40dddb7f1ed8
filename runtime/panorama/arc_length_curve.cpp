#include <berann/panorama/arc_length_curve.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

namespace berann::panorama {
namespace {

constexpr int kSamples = 2048;  // arc-length samples (intervals) of every curve

// 5-point Gauss-Legendre nodes/weights on [-1, 1].
constexpr double kGlNode[5] = {0.0, -0.5384693101056831, 0.5384693101056831, -0.9061798459386640,
                               0.9061798459386640};
constexpr double kGlWeight[5] = {0.5688888888888889, 0.4786286704993665, 0.4786286704993665,
                                 0.2369268850561891, 0.2369268850561891};

double speed_integral(const BSpline& s, double u0, double u1) {
  const double half = 0.5 * (u1 - u0), mid = 0.5 * (u0 + u1);
  double sum = 0.0;
  for (int i = 0; i < 5; ++i)
    sum += kGlWeight[i] * glm::length(s.derivative(mid + half * kGlNode[i]));
  return sum * half;
}

// Cumulative arc length at u = i / m for i = 0..m.
void cumulative_lengths(const BSpline& s, int m, std::vector<double>& cum) {
  cum.assign(std::size_t(m + 1), 0.0);
  for (int i = 0; i < m; ++i)
    cum[i + 1] = cum[i] + speed_integral(s, double(i) / m, double(i + 1) / m);
}

double sinc(double x) {
  return std::abs(x) < 1e-4 ? 1.0 - x * x / 6.0 : std::sin(x) / x;
}

}  // namespace

ArcLengthCurve::ArcLengthCurve(double length_m) {
  rebuild_straight(length_m);
}

ArcLengthCurve::ArcLengthCurve(const BSpline& spline, double length_m, double tolerance_rel) {
  rebuild(spline, length_m, tolerance_rel);
}

void ArcLengthCurve::rebuild_straight(double length_m) {
  length_ = std::isfinite(length_m) && length_m > 0.0 ? length_m : 0.0;
  tolerance_rel_ = 0.0;
  angle_.assign(kSamples + 1, 0.0);
  build_from_angles();
}

void ArcLengthCurve::rebuild(const BSpline& spline, double length_m, double tolerance_rel) {
  length_ = std::isfinite(length_m) && length_m > 0.0 ? length_m : 0.0;
  // Integrate the spline's length, doubling the resolution until it converges.
  int m = 128;  // final resolution >= 256 intervals: the arc-length -> parameter map is
                // interpolated in them
  std::vector<double>& cum = cum_;
  cumulative_lengths(spline, m, cum);
  for (;;) {
    cumulative_lengths(spline, 2 * m, finer_);
    const double change = std::abs(finer_.back() - cum.back());
    std::swap(cum, finer_);
    m *= 2;
    if (change <= tolerance_rel * std::max(cum.back(), 1e-300) || m >= 65536) {
      tolerance_rel_ = cum.back() > 0.0 ? change / cum.back() : 0.0;
      break;
    }
  }
  const double total = cum.back();
  double extent = 0.0;
  for (const glm::dvec2& p : spline.control_points()) extent = std::max(extent, glm::length(p));
  if (!(total > 1e-9 * (1.0 + extent))) {  // all control points coincide: straight ground
    rebuild_straight(length_m);
    return;
  }

  // Arc-length samples: parameter u_j where the length reaches j / kSamples of the total.
  std::vector<glm::dvec2>& raw = raw_;
  raw.resize(kSamples + 1);
  angle_.resize(kSamples + 1);
  int interval = 0;
  for (int j = 0; j <= kSamples; ++j) {
    const double target = total * j / kSamples;
    while (interval < m - 1 && cum[interval + 1] < target) ++interval;
    const double span = cum[interval + 1] - cum[interval];
    const double f = span > 0.0 ? std::clamp((target - cum[interval]) / span, 0.0, 1.0) : 0.0;
    const double u = (interval + f) / m;
    raw[j] = spline.point(u);
    const glm::dvec2 d = spline.derivative(u);
    angle_[j] = glm::length(d) > 1e-12 ? std::atan2(d.y, d.x) : std::nan("");
  }
  // Where the derivative vanishes (coincident control points, a cusp), take the direction
  // of the neighbouring chord; then unwrap so the angle is continuous.
  for (int j = 0; j <= kSamples; ++j) {
    if (std::isfinite(angle_[j])) continue;
    const glm::dvec2 chord = j < kSamples ? raw[j + 1] - raw[j] : raw[j] - raw[j - 1];
    angle_[j] = glm::length(chord) > 0.0 ? std::atan2(chord.y, chord.x) : (j ? angle_[j - 1] : 0.0);
  }
  const double start_angle = angle_[0];
  for (int j = 0; j <= kSamples; ++j) {
    double a = angle_[j] - start_angle;
    if (j > 0) {
      while (a - angle_[j - 1] > std::numbers::pi) a -= 2.0 * std::numbers::pi;
      while (a - angle_[j - 1] < -std::numbers::pi) a += 2.0 * std::numbers::pi;
    }
    angle_[j] = a;
  }
  build_from_angles();
}

void ArcLengthCurve::build_from_angles() {
  // Points are integrated from the tangent angles by circular arcs between samples, so
  // point(), tangent() and the GPU's analytic pieces agree exactly at every sample.
  step_ = length_ / kSamples;
  points_.assign(std::size_t(kSamples + 1), glm::dvec2(0.0));
  max_curvature_ = 0.0;
  for (int j = 0; j < kSamples; ++j) {
    const double dtheta = angle_[j + 1] - angle_[j];
    const double mid = angle_[j] + 0.5 * dtheta;
    points_[j + 1] =
        points_[j] + step_ * sinc(0.5 * dtheta) * glm::dvec2(std::cos(mid), std::sin(mid));
    if (step_ > 0.0) max_curvature_ = std::max(max_curvature_, std::abs(dtheta) / step_);
  }
}

double ArcLengthCurve::angle(double a) const {
  if (!(step_ > 0.0)) return 0.0;
  const double x = std::clamp(std::isfinite(a) ? a : 0.0, 0.0, length_) / step_;
  const int j = std::min(static_cast<int>(x), kSamples - 1);
  const double f = x - j;
  return angle_[j] + f * (angle_[j + 1] - angle_[j]);
}

glm::dvec2 ArcLengthCurve::point(double a) const {
  if (!(step_ > 0.0)) return glm::dvec2(0.0);
  const double x = std::clamp(std::isfinite(a) ? a : 0.0, 0.0, length_) / step_;
  const int j = std::min(static_cast<int>(x), kSamples - 1);
  const double delta = (x - j) * step_;
  const double kappa = (angle_[j + 1] - angle_[j]) / step_;
  const double mid = angle_[j] + 0.5 * kappa * delta;
  return points_[j] + delta * sinc(0.5 * kappa * delta) * glm::dvec2(std::cos(mid), std::sin(mid));
}

glm::dvec2 ArcLengthCurve::tangent(double a) const {
  const double t = angle(a);
  return {std::cos(t), std::sin(t)};
}

glm::dvec2 ArcLengthCurve::normal(double a) const {
  const double t = angle(a);
  return {-std::sin(t), std::cos(t)};
}

}  // namespace berann::panorama
