#include <berann/panorama/deformation.hpp>

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

namespace berann::panorama {
namespace {
bool finite(const glm::dvec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
}  // namespace

BendFrame BendFrame::from_compass(const glm::dvec3& camera_enu, double compass_rad,
                                  double ground_z_m) {
  BendFrame f;
  f.camera_enu = camera_enu;
  const double h = std::isfinite(compass_rad) ? compass_rad : 0.0;
  f.forward = {std::sin(h), std::cos(h)};
  f.ground_z_m = std::isfinite(ground_z_m) ? ground_z_m : 0.0;
  return f;
}

Deformation::Deformation(const BendFrame& frame) : frame_(frame), curve_(1.0) {}

Deformation::Deformation(const PanoramaConfig& config, const BendFrame& frame) : curve_(1.0) {
  reset(config, frame);
}

void Deformation::reset_identity(const BendFrame& frame) {
  frame_ = frame;
  enabled_ = false;
  start_m_ = end_m_ = 0.0;
}

void Deformation::reset(const PanoramaConfig& config, const BendFrame& frame) {
  frame_ = frame;
  start_m_ = std::max(config.start_m, 0.0);
  end_m_ = config.end_m;
  bool ok =
      std::isfinite(start_m_) && std::isfinite(end_m_) && end_m_ - start_m_ >= kMinTransitionM;
  for (const glm::dvec2& p : config.control_points)
    ok = ok && std::isfinite(p.x) && std::isfinite(p.y);
  ok = ok && finite(frame.camera_enu) && std::isfinite(frame.forward.x) &&
       std::isfinite(frame.forward.y) && glm::length(frame.forward) > 0.5;
  if (!ok || config.control_points.size() < 2) {
    reset_identity(frame);
    return;
  }
  frame_.forward = glm::normalize(frame.forward);
  spline_.reset(config.control_points);
  curve_.rebuild(spline_, end_m_ - start_m_);
  enabled_ = true;
}

glm::dvec3 Deformation::point(const glm::dvec3& p_enu) const {
  return point_with(p_enu, [this](double a) { return exact_sample(a); });
}

glm::dvec3 Deformation::normal(const glm::dvec3& p_enu, const glm::dvec3& n) const {
  if (!finite(n) || glm::length(n) == 0.0) return {0.0, 0.0, 1.0};
  const glm::dvec3 unit = glm::normalize(n);
  if (!enabled_ || !finite(p_enu)) return unit;
  const glm::dvec2 rel(p_enu.x - frame_.camera_enu.x, p_enu.y - frame_.camera_enu.y);
  const double d = glm::dot(rel, frame_.forward);
  if (d < start_m_) return unit;
  const double a = std::min(d - start_m_, curve_.length());
  const glm::dvec2 t = curve_.tangent(a);
  const glm::dvec2 nn = curve_.normal(a);
  const glm::dvec2 right = frame_.right();
  const double nf = unit.x * frame_.forward.x + unit.y * frame_.forward.y;
  const double nl = unit.x * right.x + unit.y * right.y;
  const double new_f = nf * t.x + unit.z * nn.x;
  const double new_u = nf * t.y + unit.z * nn.y;
  const glm::dvec2 xy = nl * right + new_f * frame_.forward;
  return glm::normalize(glm::dvec3(xy.x, xy.y, new_u));
}

Aabb Deformation::bent_bounds(const Aabb& box) const {
  if (box.empty()) return box;
  const glm::dvec3& cam = frame_.camera_enu;
  const glm::dvec2 right = frame_.right();
  // The box in the camera's (lateral, forward, height) terms.
  double d0 = 1e300, d1 = -1e300, l0 = 1e300, l1 = -1e300;
  for (int i = 0; i < 4; ++i) {
    const glm::dvec2 c((i & 1) ? box.max.x : box.min.x, (i & 2) ? box.max.y : box.min.y);
    const glm::dvec2 rel = c - glm::dvec2(cam.x, cam.y);
    const double d = glm::dot(rel, frame_.forward), l = glm::dot(rel, right);
    d0 = std::min(d0, d), d1 = std::max(d1, d), l0 = std::min(l0, l), l1 = std::max(l1, l);
  }
  const double h0 = box.min.z - frame_.ground_z_m, h1 = box.max.z - frame_.ground_z_m;
  double f0 = 1e300, f1 = -1e300, u0 = 1e300, u1 = -1e300;
  auto add = [&](double d, double margin) {
    for (double h : {h0, h1}) {
      const glm::dvec2 fu = bend_plane(d, h);
      f0 = std::min(f0, fu.x - margin), f1 = std::max(f1, fu.x + margin);
      u0 = std::min(u0, fu.y - margin), u1 = std::max(u1, fu.y + margin);
    }
  };
  add(d0, 0.0);
  add(d1, 0.0);
  if (enabled_) {
    // Transition: sample it; between samples a point moves at most half a spacing along the
    // curve, plus |h| times the normal's turn (curvature x spacing).
    const double a0 = std::clamp(d0 - start_m_, 0.0, curve_.length());
    const double a1 = std::clamp(d1 - start_m_, 0.0, curve_.length());
    if (a1 > a0) {
      const int n = std::clamp(static_cast<int>((a1 - a0) / 16.0), 2, 16);
      const double spacing = (a1 - a0) / n;
      const double margin =
          0.5 * spacing * (1.0 + std::max(std::abs(h0), std::abs(h1)) * curve_.max_curvature()) +
          1e-6;
      for (int i = 0; i <= n; ++i) add(start_m_ + a0 + i * spacing, margin);
    }
    // The hinge points s and e themselves (segments between are linear in d).
    if (d0 < start_m_ && d1 > start_m_) add(start_m_, 0.0);
    if (d0 < end_m_ && d1 > end_m_) add(end_m_, 0.0);
  }
  Aabb out{glm::dvec3(1e300), glm::dvec3(-1e300)};
  for (int i = 0; i < 8; ++i) {
    const double l = (i & 1) ? l1 : l0, f = (i & 2) ? f1 : f0, u = (i & 4) ? u1 : u0;
    const glm::dvec2 xy = glm::dvec2(cam.x, cam.y) + l * right + f * frame_.forward;
    const glm::dvec3 p(xy.x, xy.y, frame_.ground_z_m + u);
    out.min = glm::min(out.min, p);
    out.max = glm::max(out.max, p);
  }
  return out;
}

}  // namespace berann::panorama
