// The inverse of the CPU deformation (Deformation::unbend, deformation.hpp), for picking in
// bent space. In the (forward, up) plane the bent sheet's profile G(d) is the ground before s,
// the arc-length curve between s and e and its end tangent after e: C1 and unit speed. A point
// q is the image of (d, h) exactly when q - G(d) is along the normal N(d), i.e. d is a
// stationary point of the distance |q - G(d)|, and then h = (q - G(d)) . N(d). We take the
// nearest such point (the smallest |h|): the end tangent is inverted in closed form, the curve
// by a scan for sign changes of the tangential residual and a bracketed root solve.
#include <berann/panorama/deformation.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

namespace berann::panorama {
namespace {

// Scan segments turn at most this much (rad), so the nearest point is found exactly when its
// distance is under (1 - kMaxSegmentTurnRad) / max curvature (see Deformation::unbend_plane).
constexpr double kMaxSegmentTurnRad = 0.05;
constexpr int kMinSegments = 8;
constexpr int kMaxSegments = 64;
constexpr int kMaxRootIterations = 60;

// q relative to the curve point at arc length a, split along the tangent (g, the residual of
// the stationarity condition, positive while the nearest point lies further on) and the
// normal (h).
struct Residual {
  double g;
  double h;
};

Residual residual(const ArcLengthCurve& curve, const glm::dvec2& q, double a) {
  const glm::dvec2 n = curve.normal(a);  // the tangent is (n.y, -n.x)
  const glm::dvec2 r = q - curve.point(a);
  return {r.x * n.y - r.y * n.x, glm::dot(r, n)};
}

// The root of g in [lo, hi] with g(lo) > 0 >= g(hi). g is continuous (the curve's tangent is)
// and, near the sheet, strictly decreasing (g' = -(1 - h kappa)) and close to linear over a
// segment: regula falsi with the Illinois modification keeps the bracket and converges
// superlinearly; the iteration count is bounded. Returns the evaluated a with the smallest |g|.
double solve_root(const ArcLengthCurve& curve, const glm::dvec2& q, double lo, double glo,
                  double hi, double ghi, double tol_a, double tol_g) {
  double best = std::abs(glo) < std::abs(ghi) ? lo : hi;
  double best_g = std::min(std::abs(glo), std::abs(ghi));
  int kept = 0;  // which end the previous step moved: +1 lo, -1 hi
  for (int i = 0; i < kMaxRootIterations && best_g > tol_g && hi - lo > tol_a; ++i) {
    double a = lo + glo * (hi - lo) / (glo - ghi);
    if (!(a > lo && a < hi)) a = 0.5 * (lo + hi);
    const double ga = residual(curve, q, a).g;
    if (std::abs(ga) < best_g) best = a, best_g = std::abs(ga);
    if (ga > 0.0) {
      lo = a, glo = ga;
      if (kept == 1) ghi *= 0.5;  // hi retained twice: Illinois
      kept = 1;
    } else {
      hi = a, ghi = ga;
      if (kept == -1) glo *= 0.5;
      kept = -1;
    }
  }
  return best;
}

}  // namespace

glm::dvec2 Deformation::unbend_plane(double f, double u) const {
  if (!std::isfinite(f) || !std::isfinite(u)) return {0.0, 0.0};
  if (!enabled_ || f < start_m_) return {f, u};  // the focus zone is its own image
  const ArcLengthCurve& curve = curve_;
  const double length = curve.length();
  const glm::dvec2 q(f - start_m_, u);  // in the curve's frame: it starts at (0, 0)
  const double scale = 1.0 + std::abs(q.x) + std::abs(q.y) + length;
  const double tol_a = 1e-13 * scale, tol_g = 1e-13 * scale;

  glm::dvec2 best(start_m_ + length, 0.0);
  double best_abs_h = std::numeric_limits<double>::infinity();
  auto consider = [&](double d, double h) {
    if (std::abs(h) < best_abs_h) best = {d, h}, best_abs_h = std::abs(h);
  };

  // The transition. g(0) = q.x >= 0 here, and g(L) <= 0 unless the end tangent takes over,
  // so at least one candidate is always found. Ties go to the smallest d.
  const Residual end = residual(curve, q, length);
  const int segments =
      std::clamp(static_cast<int>(std::ceil(length * curve.max_curvature() / kMaxSegmentTurnRad)),
                 kMinSegments, kMaxSegments);
  const double step = length / segments;
  double prev_a = 0.0;
  Residual prev = residual(curve, q, 0.0);
  if (prev.g <= 0.0) consider(start_m_, prev.h);  // q straight above (or below) the start
  for (int i = 1; i <= segments; ++i) {
    const double a = i == segments ? length : i * step;
    const Residual cur = i == segments ? end : residual(curve, q, a);
    if (prev.g > 0.0 && cur.g <= 0.0) {  // a local minimum of the distance in the segment
      // Unit speed: no curve point of the segment is nearer than this.
      const double bound =
          0.5 * (std::hypot(prev.g, prev.h) + std::hypot(cur.g, cur.h) - (a - prev_a));
      if (bound < best_abs_h) {
        const double root = solve_root(curve, q, prev_a, prev.g, a, cur.g, tol_a, tol_g);
        consider(start_m_ + root, residual(curve, q, root).h);
      }
    }
    prev_a = a, prev = cur;
  }
  // Beyond e: the projection onto the end tangent, if it falls past the curve's end.
  if (end.g > 0.0) consider(start_m_ + length + end.g, end.h);
  return best;
}

glm::dvec3 Deformation::unbend(const glm::dvec3& bent_enu) const {
  const glm::dvec3& cam = frame_.camera_enu;
  if (!std::isfinite(bent_enu.x) || !std::isfinite(bent_enu.y) || !std::isfinite(bent_enu.z))
    return {cam.x, cam.y, frame_.ground_z_m};
  if (!enabled_) return bent_enu;
  const glm::dvec2 rel(bent_enu.x - cam.x, bent_enu.y - cam.y);
  const glm::dvec2 right = frame_.right();
  const double f = glm::dot(rel, frame_.forward);
  if (f < start_m_) return bent_enu;  // exactly unchanged, as point() leaves it
  const double l = glm::dot(rel, right);
  const glm::dvec2 dh = unbend_plane(f, bent_enu.z - frame_.ground_z_m);
  const glm::dvec2 xy = glm::dvec2(cam.x, cam.y) + l * right + dh.x * frame_.forward;
  return {xy.x, xy.y, frame_.ground_z_m + dh.y};
}

}  // namespace berann::panorama
