// The occluder term of the relevance model (relevance.hpp, "Occluder"; relevance_occluders.hpp).
#include "view/relevance_occluders.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

namespace berann::relevance {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kCellM = 50.0;      // grid cell, and the step of the walk along a sight line
constexpr double kLeanCapM = 300.0;  // how far beyond a sample a leaning roof is looked for
constexpr double kMinAheadM = 1.0;   // samples at least this far ahead of the eye

}  // namespace

glm::dvec2 RouteLine::at(double s_m) const {
  const auto it = std::upper_bound(s.begin(), s.end(), s_m);
  const auto i = static_cast<std::size_t>(
      std::clamp<std::ptrdiff_t>(it - s.begin() - 1, 0, static_cast<std::ptrdiff_t>(s.size()) - 2));
  const double len = s[i + 1] - s[i];
  const double t = len > 0.0 ? std::clamp((s_m - s[i]) / len, 0.0, 1.0) : 0.0;
  return pos[i] + t * (pos[i + 1] - pos[i]);
}

void BendProfile::build(const panorama::Deformation& bend, double d_max) {
  bend_ = &bend;
  enabled_ = bend.enabled();
  start_ = bend.start_m();
  table_.clear();
  if (!enabled_ || !(d_max > start_)) return;
  const double want = std::ceil((d_max - start_) / kStepM) + 2.0;
  const std::size_t n = std::min(table_.capacity(), static_cast<std::size_t>(want));
  for (std::size_t k = 0; k < n; ++k) {
    panorama::CurveSample c{};
    const glm::dvec2 p = bend.bend_plane_with(static_cast<double>(k) * kStepM + start_, 0.0,
                                              [&](double a) { return c = bend.exact_sample(a); });
    table_.push_back({p, c.normal});
  }
}

double BendProfile::max_lean(double d0, double d1) const {
  if (!enabled_ || d1 < start_) return 0.0;
  const double x1 = (d1 - start_) / kStepM + 1.0;
  if (!(x1 < static_cast<double>(table_.size()))) return 1.0;
  double lean = 0.0;
  const auto k1 = static_cast<std::size_t>(x1);
  for (auto k = static_cast<std::size_t>(std::clamp(d0 - start_, 0.0, d1 - start_) / kStepM);
       k <= k1; ++k)
    lean = std::max(lean, std::abs(table_[k].normal.x));
  return lean;
}

void OccluderSearch::build(const FeatureTable& features, const RelevanceParams::Occlusion& params) {
  params_ = params;
  std::vector<Box> boxes(features.size(), Box{glm::dvec2(NAN), glm::dvec2(NAN)});
  max_height_ = 0.0;
  for (std::size_t j = 1; j < features.size(); ++j) {
    if (!features.placed[j] || !(features.height(j) > 0.0)) continue;
    boxes[j] = Box::around(features.pos(j), features.rho(j));
    max_height_ = std::max(max_height_, features.height(j));
  }
  grid_.build(boxes, kCellM);
  stamp_.assign(features.size(), 0);
  stamp_now_ = 0;
  profile_.reserve(
      static_cast<std::size_t>((params.max_range_m + 2.0 * kLeanCapM) / BendProfile::kStepM) + 4);
  lines_.reserve(static_cast<std::size_t>(params.samples));
}

// Coordinates are the bend frame's: (forward, lateral) on the ground from the frame's camera
// point, heights above R.
void OccluderSearch::find(const FeatureTable& features, const RouteLine& route,
                          const Camera& camera, const panorama::Deformation& bend,
                          double progress_m, std::span<FeatureAppearance> out,
                          RelevanceModel::FrameStats& stats) {
  const RelevanceParams::Occlusion& p = params_;
  for (FeatureAppearance& a : out) a.occluder = 0.0f;
  const glm::dvec3& eye = camera.position_enu;
  const panorama::BendFrame& frame = bend.frame();
  const glm::dvec2 origin(frame.camera_enu);
  const glm::dvec2 fwd = frame.forward, right = frame.right();
  const auto to_frame = [&](glm::dvec2 enu) {
    const glm::dvec2 rel = enu - origin;
    return glm::dvec2(glm::dot(rel, fwd), glm::dot(rel, right));
  };
  const glm::dvec2 e = to_frame(glm::dvec2(eye));  // the eye is not bent
  const double e_u = eye.z - frame.ground_z_m;

  // The samples: ahead of the eye, within range, on screen (10% margin around the viewport;
  // what is not on screen cannot be hidden).
  lines_.clear();
  const double step = p.samples > 1 ? p.ahead_m / (p.samples - 1) : 0.0;
  const glm::dvec2 size(camera.viewport);
  double d_far = 0.0;
  for (int k = 0; k < p.samples; ++k) {
    const double s = progress_m + k * step;
    if (k > 0 && s > route.length()) break;
    const glm::dvec2 enu = route.at(s);
    const glm::dvec2 g = to_frame(enu);
    if (g.x - e.x < kMinAheadM || glm::length(g - e) > p.max_range_m) continue;
    const auto px = camera.project(bend.point(glm::dvec3(enu, frame.ground_z_m)));
    if (!px || px->x < -0.1 * size.x || px->x > 1.1 * size.x || px->y < -0.1 * size.y ||
        px->y > 1.1 * size.y)
      continue;
    lines_.push_back({g.x, g.y});
    d_far = std::max(d_far, g.x);
  }
  stats.sight_lines = static_cast<int>(lines_.size());
  if (lines_.empty()) return;
  profile_.build(bend, d_far + p.lateral_margin_m + std::min(2.0 * max_height_, kLeanCapM) +
                           BendProfile::kStepM);

  for (const SightLine& line : lines_) {
    const glm::dvec2 s_fu = profile_.at(line.d, 0.0);
    const glm::dvec2 dir(s_fu.x - e.x, line.l - e.y);  // bent ground projection, eye -> sample
    if (!(dir.x > 0.5 * kMinAheadM)) continue;         // a bend folding back: no line
    const double len2 = glm::dot(dir, dir), inv_len = 1.0 / std::sqrt(len2);
    const double slope = dir.y / dir.x;  // lateral per metre forward along the line
    if (++stamp_now_ == 0) {
      std::fill(stamp_.begin(), stamp_.end(), std::uint8_t{0});
      stamp_now_ = 1;
    }
    const auto test = [&](std::uint32_t j) {
      if (stamp_[j] == stamp_now_) return;
      stamp_[j] = stamp_now_;
      ++stats.occluder_candidates;
      const glm::dvec2 g = to_frame(features.pos(j));
      const glm::dvec2 roof = profile_.at(g.x, features.height(j));  // bent, leaning
      const glm::dvec2 v(roof.x - e.x, g.y - e.y);
      const double t = glm::dot(v, dir) / len2;
      if (!(t > 0.0 && t < 1.0)) return;
      const double lateral = std::abs(v.x * dir.y - v.y * dir.x) * inv_len;
      const double gap = std::max(lateral - features.rho(j), 0.0);
      if (!(gap < p.lateral_margin_m)) return;
      const double excess = roof.y - (e_u + t * (s_fu.y - e_u));
      if (!(excess > 0.0)) return;
      const double o = (1.0 - gap / p.lateral_margin_m) * std::min(excess / p.cover_m, 1.0);
      out[j].occluder = std::max(out[j].occluder, static_cast<float>(o));
    };
    // Walk the line's ground path in unbent coordinates, in pieces of about a cell: the point
    // at ground distance d is on it at lateral e.y + (F(d) - e.x) * slope. A footprint within
    // lateral_margin_m of the line lies within margin / cos(line angle) of that laterally
    // (1.25 times that for the bend's compression along d, plus a metre), and a roof of
    // height h leaning by h * lean along d moves by |slope| * h * lean more.
    const double margin_l = 1.25 * p.lateral_margin_m / (dir.x * inv_len) + 1.0;
    const double d_end = line.d + p.lateral_margin_m +
                         std::min(2.0 * max_height_ * profile_.max_lean(line.d, line.d), kLeanCapM);
    const int pieces = std::max(1, static_cast<int>(std::ceil((d_end - e.x) / kCellM)));
    for (int i = 0; i < pieces; ++i) {
      const double da = e.x + (d_end - e.x) * i / pieces;
      const double db = e.x + (d_end - e.x) * (i + 1) / pieces;
      const double la = e.y + (profile_.at(da, 0.0).x - e.x) * slope;
      const double lb = e.y + (profile_.at(db, 0.0).x - e.x) * slope;
      const double tol = margin_l + std::abs(slope) * max_height_ * profile_.max_lean(da, db);
      const double l0 = std::min(la, lb) - tol, l1 = std::max(la, lb) + tol;
      Box box{glm::dvec2(kInf), glm::dvec2(-kInf)};
      for (const double d : {da, db}) {
        for (const double l : {l0, l1}) {
          const glm::dvec2 c = origin + d * fwd + l * right;
          box.lo = glm::min(box.lo, c);
          box.hi = glm::max(box.hi, c);
        }
      }
      grid_.for_each(box, test);
    }
  }
  for (const FeatureAppearance& a : out) stats.occluders += a.occluder > 0.0f ? 1 : 0;
}

}  // namespace berann::relevance
