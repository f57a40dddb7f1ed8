#include <berann/panorama/curve_lut.hpp>

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

namespace berann::panorama {

void build_curve_lut(const ArcLengthCurve& curve, int resolution, std::vector<glm::vec4>& out) {
  resolution = std::max(resolution, 2);
  out.resize(std::size_t(resolution));
  for (int i = 0; i < resolution; ++i) {
    const double a = curve.length() * i / (resolution - 1);
    const glm::dvec2 p = curve.point(a), n = curve.normal(a);
    out[std::size_t(i)] = glm::vec4(glm::dvec4(p.x, p.y, n.x, n.y));
  }
}

std::vector<glm::vec4> build_curve_lut(const ArcLengthCurve& curve, int resolution) {
  std::vector<glm::vec4> lut;
  build_curve_lut(curve, resolution, lut);
  return lut;
}

std::array<glm::vec4, kArcPieces> build_arc_pieces(const ArcLengthCurve& curve) {
  std::array<glm::vec4, kArcPieces> arcs{};
  const double piece = curve.length() / kArcPieces;
  for (int k = 0; k < kArcPieces; ++k) {
    const double a = piece * k;
    const glm::dvec2 p = curve.point(a);
    const double theta0 = curve.angle(a), theta1 = curve.angle(a + piece);
    const double kappa = piece > 0.0 ? (theta1 - theta0) / piece : 0.0;
    arcs[k] = glm::vec4(glm::dvec4(p.x, p.y, theta0, kappa));
  }
  return arcs;
}

CurveSample sample_lut(const std::vector<glm::vec4>& lut, double length, double a) {
  const int res = static_cast<int>(lut.size());
  const double x = length > 0.0 ? std::clamp(a / length, 0.0, 1.0) * (res - 1) : 0.0;
  const int i = std::min(static_cast<int>(x), res - 2);
  const float f = static_cast<float>(x - i);
  const glm::vec4 v = glm::mix(lut[i], lut[i + 1], f);
  return {glm::dvec2(v.x, v.y), glm::normalize(glm::dvec2(v.z, v.w))};
}

CurveSample sample_arcs(const std::array<glm::vec4, kArcPieces>& arcs, double length, double a) {
  // Float arithmetic as in the shader.
  const float piece = static_cast<float>(length / kArcPieces);
  const float af = static_cast<float>(std::clamp(a, 0.0, length));
  const int k = piece > 0.0f ? std::clamp(static_cast<int>(af / piece), 0, kArcPieces - 1) : 0;
  const glm::vec4 arc = arcs[k];
  const float delta = af - piece * static_cast<float>(k);
  const float half = 0.5f * arc.w * delta;
  const float sinc = std::abs(half) < 1e-3f ? 1.0f - half * half / 6.0f : std::sin(half) / half;
  const float mid = arc.z + half;
  const glm::vec2 p =
      glm::vec2(arc.x, arc.y) + delta * sinc * glm::vec2(std::cos(mid), std::sin(mid));
  const float theta = arc.z + arc.w * delta;
  return {glm::dvec2(p), glm::dvec2(-std::sin(theta), std::cos(theta))};
}

}  // namespace berann::panorama
