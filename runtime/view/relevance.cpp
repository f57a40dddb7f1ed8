// RelevanceModel (relevance.hpp has the formulas): per-feature tables built once, the route's
// stretches near each feature built in set_route(), the occluders and the relevance per frame.
#include <berann/view/relevance.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include <glm/geometric.hpp>

#include "view/relevance_grid.hpp"

namespace berann {
namespace {

using relevance::Box;
using relevance::UniformGrid;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMaxFootprintM = 2000.0;  // footprint radii are capped here
constexpr double kMaxHeightM = 1000.0;     // heights too (a bad tag must not widen searches)
constexpr double kOccluderCellM = 50.0;    // occluder grid cell, and the sight-line walk step
constexpr double kMinRouteCellM = 25.0;
constexpr double kProfileStepM = 5.0;  // bend table step: chord sag 3 cm on a 100 m radius
constexpr double kLeanCapM = 300.0;    // how far beyond a sample a leaning roof is looked for
constexpr double kMinAheadM = 1.0;     // sight-line samples at least this far ahead of the eye

bool finite(glm::dvec2 v) {
  return std::isfinite(v.x) && std::isfinite(v.y);
}
bool finite(const glm::dvec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// 1 for x <= full, 0 for x >= zero, linear between; 0 for NaN.
double ramp(double x, double full, double zero) {
  if (x <= full) return 1.0;
  if (!(x < zero)) return 0.0;
  return (zero - x) / (zero - full);
}

// Distance from p to the part [t0, t1] of the segment a -> b.
double segment_distance(glm::dvec2 p, glm::dvec2 a, glm::dvec2 b, double t0 = 0.0,
                        double t1 = 1.0) {
  const glm::dvec2 ab = b - a;
  const double len2 = glm::dot(ab, ab);
  const double t = len2 > 0.0 ? std::clamp(glm::dot(p - a, ab) / len2, t0, t1) : t0;
  return glm::length(p - (a + t * ab));
}

// The bent sheet's profile for one frame, sampled from the CPU deformation every
// kProfileStepM from the bend start: at(d, h) is bend_plane(d, h) to within the table's
// interpolation error, exact (identity) before the bend start, and the deformation itself
// beyond the table.
class BendProfile {
 public:
  void reserve(std::size_t n) { table_.reserve(n); }

  void build(const panorama::Deformation& bend, double d_max) {
    bend_ = &bend;
    enabled_ = bend.enabled();
    start_ = bend.start_m();
    table_.clear();
    if (!enabled_ || !(d_max > start_)) return;
    const double want = std::ceil((d_max - start_) / kProfileStepM) + 2.0;
    const std::size_t n = std::min(table_.capacity(), static_cast<std::size_t>(want));
    for (std::size_t k = 0; k < n; ++k) {
      panorama::CurveSample c{};
      const glm::dvec2 p = bend.bend_plane_with(start_ + k * kProfileStepM, 0.0,
                                                [&](double a) { return c = bend.exact_sample(a); });
      table_.push_back({p, c.normal});
    }
  }

  // (forward, height above R) of ground distance d ahead at height h.
  glm::dvec2 at(double d, double h) const {
    if (!enabled_ || !(d >= start_)) return {d, h};
    const double x = (d - start_) / kProfileStepM;
    const std::size_t k = static_cast<std::size_t>(x);
    if (k + 1 >= table_.size()) return bend_->bend_plane(d, h);
    const double f = x - static_cast<double>(k);
    const Sample& a = table_[k];
    const Sample& b = table_[k + 1];
    return a.point + f * (b.point - a.point) + h * (a.normal + f * (b.normal - a.normal));
  }

  // Max |forward component of the normal| over [d0, d1]: how far a roof of height h leans
  // forward or back (h times this) there; 1 where the table does not reach.
  double max_lean(double d0, double d1) const {
    if (!enabled_ || d1 < start_) return 0.0;
    const double x1 = (d1 - start_) / kProfileStepM + 1.0;
    if (!(x1 < static_cast<double>(table_.size()))) return 1.0;
    double lean = 0.0;
    for (auto k = static_cast<std::size_t>(std::max(d0 - start_, 0.0) / kProfileStepM);
         k <= static_cast<std::size_t>(x1); ++k)
      lean = std::max(lean, std::abs(table_[k].normal.x));
    return lean;
  }

 private:
  struct Sample {
    glm::dvec2 point;
    glm::dvec2 normal;
  };
  const panorama::Deformation* bend_ = nullptr;
  bool enabled_ = false;
  double start_ = 0.0;
  std::vector<Sample> table_;  // reserved once; no allocation per frame
};

// The strongest value per property so far (relevance.hpp, "Appearance").
struct Strongest {
  double height_scale = 1.0, fade = 0.0, emphasis = 0.0;
  void add(const RelevanceRule& rule, double x) {
    const double v = rule.value(x);
    switch (rule.property) {
      case RelevanceRule::Property::height_scale:
        height_scale = std::min(height_scale, v);
        break;
      case RelevanceRule::Property::fade:
        fade = std::max(fade, v);
        break;
      case RelevanceRule::Property::emphasis:
        emphasis = std::max(emphasis, v);
        break;
    }
  }
};

}  // namespace

struct RelevanceModel::State {
  // Per feature, index = id.
  std::vector<glm::dvec2> pos;  // ground centroid, (0, 0) where not placed
  std::vector<std::uint8_t> placed;
  std::vector<double> rho;     // footprint radius
  std::vector<double> height;  // in [0, kMaxHeightM]
  std::vector<std::uint8_t> style_class;
  std::vector<float> roi;  // v_roi
  UniformGrid occluders;   // features with height > 0
  double max_height = 0.0;
  // The style's rules by class, split by input; most features are no occluder (o = 0), and
  // for them the occluder rules give a constant per class.
  struct ClassRules {
    std::vector<RelevanceRule> relevance, occluder;
    Strongest at_no_occluder;
  };
  std::array<ClassRules, kFeatureClassCount> classes;
  // The route: points, distances along it (pos.size() >= 2 when set), the segment grid and
  // per feature the stretches of consecutive segments within reach.
  std::vector<glm::dvec2> route_pos;
  std::vector<double> route_s;
  UniformGrid route_grid;
  struct Stretch {
    std::uint32_t first = 0, last = 0;  // segments
    double min_distance = 0.0;          // centroid to the stretch
  };
  std::vector<Stretch> stretches;
  std::vector<std::uint32_t> stretch_begin;  // features + 1
  // Per frame.
  std::vector<float> occ;
  std::vector<std::uint32_t> stamp;
  std::uint32_t stamp_now = 0;
  BendProfile profile;
  struct SightLine {
    double d = 0.0, l = 0.0;  // the sample, unbent, in the bend frame
  };
  std::vector<SightLine> lines;

  bool has_route() const { return route_pos.size() >= 2; }
  glm::dvec2 route_at(double s) const;
  double route_distance(std::size_t j, double lo, double hi) const;
  void find_occluders(const RelevanceParams::Occlusion& p, const Camera& camera,
                      const panorama::Deformation& bend, double progress, FrameStats& stats);
};

glm::dvec2 RelevanceModel::State::route_at(double s) const {
  const auto it = std::upper_bound(route_s.begin(), route_s.end(), s);
  const std::size_t i = std::min<std::size_t>(
      static_cast<std::size_t>(std::max<std::ptrdiff_t>(it - route_s.begin() - 1, 0)),
      route_s.size() - 2);
  const double len = route_s[i + 1] - route_s[i];
  const double t = len > 0.0 ? std::clamp((s - route_s[i]) / len, 0.0, 1.0) : 0.0;
  return route_pos[i] + t * (route_pos[i + 1] - route_pos[i]);
}

// Distance from feature j's centroid to the route between s = lo and s = hi; infinity when
// no stretch of it lies within reach.
double RelevanceModel::State::route_distance(std::size_t j, double lo, double hi) const {
  double best = kInf;
  for (std::uint32_t k = stretch_begin[j]; k < stretch_begin[j + 1]; ++k) {
    const Stretch& st = stretches[k];
    const double s0 = route_s[st.first], s1 = route_s[st.last + 1];
    if (s1 < lo || s0 > hi) continue;
    if (s0 >= lo && s1 <= hi) {
      best = std::min(best, st.min_distance);
      continue;
    }
    for (std::uint32_t seg = st.first; seg <= st.last; ++seg) {  // cut by the window
      const double a = route_s[seg], b = route_s[seg + 1];
      if (b < lo || a > hi) continue;
      const double len = b - a;
      const double t0 = len > 0.0 ? std::max((lo - a) / len, 0.0) : 0.0;
      const double t1 = len > 0.0 ? std::min((hi - a) / len, 1.0) : 0.0;
      best = std::min(best, segment_distance(pos[j], route_pos[seg], route_pos[seg + 1], t0, t1));
    }
  }
  return best;
}

// Sight lines from the eye to route samples ahead, and the features that hide them
// (relevance.hpp, "Occluder"). Coordinates are the bend frame's: (forward, lateral) on the
// ground from the frame's camera point, heights above R.
void RelevanceModel::State::find_occluders(const RelevanceParams::Occlusion& p,
                                           const Camera& camera, const panorama::Deformation& bend,
                                           double progress, FrameStats& stats) {
  const glm::dvec3& eye = camera.position_enu;
  const panorama::BendFrame& frame = bend.frame();
  const glm::dvec2 origin(frame.camera_enu.x, frame.camera_enu.y);
  const glm::dvec2 fwd = frame.forward, right = frame.right();
  const auto to_frame = [&](glm::dvec2 enu) {
    const glm::dvec2 rel = enu - origin;
    return glm::dvec2(glm::dot(rel, fwd), glm::dot(rel, right));
  };
  const glm::dvec2 e = to_frame(glm::dvec2(eye));  // the eye is not bent
  const double e_u = eye.z - frame.ground_z_m;

  lines.clear();
  const double length = route_s.back();
  const double step = p.samples > 1 ? p.ahead_m / (p.samples - 1) : 0.0;
  double d_far = 0.0;
  for (int k = 0; k < p.samples; ++k) {
    const double s = progress + k * step;
    if (k > 0 && s > length) break;
    const glm::dvec2 enu = route_at(std::clamp(s, route_s.front(), length));
    const glm::dvec2 sample = to_frame(enu);
    if (sample.x - e.x < kMinAheadM || glm::length(sample - e) > p.max_range_m) continue;
    // Only what is on screen can be hidden (10% margin around the viewport).
    const auto px = camera.project(bend.point(glm::dvec3(enu, frame.ground_z_m)));
    const glm::dvec2 size(camera.viewport);
    if (!px || px->x < -0.1 * size.x || px->x > 1.1 * size.x || px->y < -0.1 * size.y ||
        px->y > 1.1 * size.y)
      continue;
    lines.push_back({sample.x, sample.y});
    d_far = std::max(d_far, sample.x);
  }
  stats.sight_lines = static_cast<int>(lines.size());
  if (lines.empty()) return;
  const double lean_reach = std::min(2.0 * max_height, kLeanCapM);
  profile.build(bend, d_far + lean_reach + kProfileStepM);

  for (const SightLine& line : lines) {
    const glm::dvec2 s_fu = profile.at(line.d, 0.0);
    const glm::dvec2 dir(s_fu.x - e.x, line.l - e.y);  // bent ground projection, eye -> sample
    if (!(dir.x > 0.5 * kMinAheadM)) continue;         // a bend folding back: no line
    const double len2 = glm::dot(dir, dir), inv_len = 1.0 / std::sqrt(len2);
    const double slope = dir.y / dir.x;  // lateral per metre forward along the line
    if (++stamp_now == 0) {
      std::fill(stamp.begin(), stamp.end(), 0u);
      stamp_now = 1;
    }
    const auto test = [&](std::uint32_t j) {
      if (stamp[j] == stamp_now) return;
      stamp[j] = stamp_now;
      ++stats.occluder_candidates;
      const glm::dvec2 g = to_frame(pos[j]);
      const glm::dvec2 roof = profile.at(g.x, height[j]);  // (forward, height), leaning
      const glm::dvec2 v(roof.x - e.x, g.y - e.y);
      const double t = glm::dot(v, dir) / len2;
      if (!(t > 0.0 && t < 1.0)) return;
      const double gap = std::max(std::abs(v.x * dir.y - v.y * dir.x) * inv_len - rho[j], 0.0);
      if (!(gap < p.lateral_margin_m)) return;
      const double excess = roof.y - (e_u + t * (s_fu.y - e_u));
      if (!(excess > 0.0)) return;
      const double o = (1.0 - gap / p.lateral_margin_m) * std::min(excess / p.cover_m, 1.0);
      occ[j] = std::max(occ[j], static_cast<float>(o));
    };
    // Walk the line's ground path in unbent coordinates: a point at ground distance d lies on
    // it at lateral e.y + (F(d) - e.x) * slope. A footprint within lateral_margin_m of the
    // line is within margin / cos(angle of the line) of that laterally (1.25 times that, for
    // the bend's compression along d, plus a metre), and a roof of height h leaning by
    // h * lean forward moves it by |slope| * h * lean more.
    const double cos_line = dir.x * inv_len;
    const double margin_l = 1.25 * p.lateral_margin_m / cos_line + 1.0;
    const double d_end = line.d + p.lateral_margin_m +
                         std::min(2.0 * max_height * profile.max_lean(line.d, line.d), kLeanCapM);
    const int pieces = std::max(1, static_cast<int>(std::ceil((d_end - e.x) / kOccluderCellM)));
    for (int i = 0; i < pieces; ++i) {
      const double da = e.x + (d_end - e.x) * i / pieces;
      const double db = e.x + (d_end - e.x) * (i + 1) / pieces;
      const double la = e.y + (profile.at(da, 0.0).x - e.x) * slope;
      const double lb = e.y + (profile.at(db, 0.0).x - e.x) * slope;
      const double tol = margin_l + std::abs(slope) * max_height * profile.max_lean(da, db);
      const double l0 = std::min(la, lb) - tol, l1 = std::max(la, lb) + tol;
      Box box{glm::dvec2(kInf), glm::dvec2(-kInf)};
      for (const double d : {da, db}) {
        for (const double l : {l0, l1}) {
          const glm::dvec2 c = origin + d * fwd + l * right;
          box.lo = glm::min(box.lo, c);
          box.hi = glm::max(box.hi, c);
        }
      }
      occluders.for_each(box, test);
    }
  }
  for (const float o : occ) stats.occluders += o > 0.0f ? 1 : 0;
}

RelevanceModel::RelevanceModel(const Scene& scene, RelevanceStyle style)
    : style_(std::move(style)), state_(std::make_unique<State>()) {
  State& st = *state_;
  const std::size_t n = scene.features.size();
  out_.assign(n, FeatureAppearance{});
  st.pos.assign(n, glm::dvec2(0.0));
  st.placed.assign(n, 0);
  st.rho.assign(n, 0.0);
  st.height.assign(n, 0.0);
  st.style_class.assign(n, static_cast<std::uint8_t>(FeatureClass::none));
  st.roi.assign(n, 0.0f);
  st.occ.assign(n, 0.0f);
  st.stamp.assign(n, 0u);
  st.stretch_begin.assign(n + 1, 0u);
  std::vector<Box> boxes(n, Box{glm::dvec2(NAN), glm::dvec2(NAN)});
  for (std::size_t j = 1; j < n; ++j) {
    const SceneFeature& f = scene.features[j];
    const glm::dvec2 c(f.centroid_enu);
    const auto cls = static_cast<std::size_t>(f.feature_class);
    st.style_class[j] = static_cast<std::uint8_t>(f.landmark ? FeatureClass::landmark
                                                  : cls < kFeatureClassCount ? f.feature_class
                                                                             : FeatureClass::none);
    if (std::isfinite(f.area_m2) && f.area_m2 > 0.0)
      st.rho[j] = std::min(std::sqrt(f.area_m2 / std::numbers::pi), kMaxFootprintM);
    if (std::isfinite(f.height_m) && f.height_m > 0.0)
      st.height[j] = std::min(f.height_m, kMaxHeightM);
    if (!finite(c)) continue;
    st.pos[j] = c;
    st.placed[j] = 1;
    if (st.height[j] > 0.0) {
      boxes[j] = Box::around(c, st.rho[j]);
      st.max_height = std::max(st.max_height, st.height[j]);
    }
  }
  st.occluders.build(boxes, kOccluderCellM);
  for (std::size_t c = 0; c < kFeatureClassCount; ++c) {
    State::ClassRules& cr = st.classes[c];
    for (const RelevanceRule& rule : style_.rules[c]) {
      if (rule.input == RelevanceRule::Input::relevance) {
        cr.relevance.push_back(rule);
      } else {
        cr.occluder.push_back(rule);
        cr.at_no_occluder.add(rule, 0.0);
      }
    }
  }
  const auto& occlusion = style_.params.occlusion;
  st.profile.reserve(static_cast<std::size_t>((occlusion.max_range_m + kLeanCapM) / kProfileStepM) +
                     4);
  st.lines.reserve(static_cast<std::size_t>(occlusion.samples));
}

RelevanceModel::~RelevanceModel() = default;
RelevanceModel::RelevanceModel(RelevanceModel&&) noexcept = default;
RelevanceModel& RelevanceModel::operator=(RelevanceModel&&) noexcept = default;

void RelevanceModel::clear_route() {
  State& st = *state_;
  st.route_pos.clear();
  st.route_s.clear();
  st.route_grid.build({}, 1.0);
  st.stretches.clear();
  std::fill(st.stretch_begin.begin(), st.stretch_begin.end(), 0u);
}

void RelevanceModel::set_route(const RoutePolyline& route) {
  clear_route();
  State& st = *state_;
  bool keep_s = route.s_m.size() == route.pos_enu.size();
  for (std::size_t i = 0; i < route.pos_enu.size(); ++i) {
    if (!finite(route.pos_enu[i])) {
      keep_s = false;
      continue;
    }
    keep_s = keep_s && std::isfinite(route.s_m[i]) && (i == 0 || route.s_m[i] >= route.s_m[i - 1]);
    st.route_pos.push_back(route.pos_enu[i]);
  }
  if (st.route_pos.empty()) return;
  if (keep_s) {
    st.route_s = route.s_m;
  } else {
    st.route_s.assign(1, 0.0);
    for (std::size_t i = 1; i < st.route_pos.size(); ++i)
      st.route_s.push_back(st.route_s.back() + glm::length(st.route_pos[i] - st.route_pos[i - 1]));
  }
  if (st.route_pos.size() == 1) {  // a point: one segment of length 0
    st.route_pos.push_back(st.route_pos[0]);
    st.route_s.push_back(st.route_s[0]);
  }
  const std::size_t segments = st.route_pos.size() - 1;
  std::vector<Box> boxes(segments);
  for (std::size_t i = 0; i < segments; ++i) {
    boxes[i] = {glm::min(st.route_pos[i], st.route_pos[i + 1]),
                glm::max(st.route_pos[i], st.route_pos[i + 1])};
  }
  const RelevanceParams::Corridor& corridor = style_.params.corridor;
  st.route_grid.build(boxes, std::max(corridor.zero_m, kMinRouteCellM));

  // Per feature, the segments within reach (zero_m beyond its footprint), as stretches.
  std::vector<std::uint32_t> seen(segments, 0u);
  std::vector<std::pair<std::uint32_t, double>> near;
  for (std::size_t j = 0; j < st.pos.size(); ++j) {
    if (j > 0 && st.placed[j]) {
      const double reach = corridor.zero_m + st.rho[j];
      near.clear();
      st.route_grid.for_each(Box::around(st.pos[j], reach), [&](std::uint32_t seg) {
        if (seen[seg] == j) return;
        seen[seg] = static_cast<std::uint32_t>(j);
        const double d = segment_distance(st.pos[j], st.route_pos[seg], st.route_pos[seg + 1]);
        if (d <= reach) near.emplace_back(seg, d);
      });
      std::sort(near.begin(), near.end());
      for (std::size_t i = 0; i < near.size(); ++i) {
        if (i > 0 && near[i].first == near[i - 1].first + 1) {
          State::Stretch& last = st.stretches.back();
          last.last = near[i].first;
          last.min_distance = std::min(last.min_distance, near[i].second);
        } else {
          st.stretches.push_back({near[i].first, near[i].first, near[i].second});
        }
      }
    }
    st.stretch_begin[j + 1] = static_cast<std::uint32_t>(st.stretches.size());
  }
}

void RelevanceModel::set_regions_of_interest(std::vector<RegionOfInterest> regions) {
  State& st = *state_;
  std::erase_if(regions, [](const RegionOfInterest& r) { return !finite(r.center_enu); });
  for (RegionOfInterest& r : regions) {
    r.radius_m = std::isfinite(r.radius_m) ? std::max(r.radius_m, 0.0) : 0.0;
    r.weight = std::isfinite(r.weight) ? std::clamp(r.weight, 0.0, 1.0) : 0.0;
  }
  const double falloff = style_.params.regions.falloff_m;
  for (std::size_t j = 0; j < st.pos.size(); ++j) {
    double v = 0.0;
    if (j > 0 && st.placed[j]) {
      for (const RegionOfInterest& r : regions) {
        const double gap =
            std::max(glm::length(st.pos[j] - r.center_enu) - r.radius_m - st.rho[j], 0.0);
        v = std::max(v, r.weight * ramp(gap, 0.0, falloff));
      }
    }
    st.roi[j] = static_cast<float>(v);
  }
}

const std::vector<FeatureAppearance>& RelevanceModel::evaluate(const Camera& camera,
                                                               const panorama::Deformation& bend,
                                                               double route_progress_m) {
  State& st = *state_;
  const RelevanceParams& p = style_.params;
  stats_ = {};
  const glm::dvec3& eye = camera.position_enu;
  const panorama::BendFrame& frame = bend.frame();
  const bool eye_ok = finite(eye);
  // Sight lines need the bend frame too (a unit forward axis, as from_compass() makes it).
  const bool frame_ok = eye_ok && finite(frame.camera_enu) && finite(frame.forward) &&
                        std::isfinite(frame.ground_z_m) &&
                        std::abs(glm::length(frame.forward) - 1.0) < 1e-6;
  const double progress = std::isfinite(route_progress_m) ? route_progress_m : 0.0;
  const double alpha =
      std::isfinite(camera.view_angle.value) ? std::clamp(camera.view_angle.value, 0.0, 90.0) : 0.0;
  const double k =
      p.view.distance_weight_at_0_deg +
      alpha / 90.0 * (p.view.distance_weight_at_90_deg - p.view.distance_weight_at_0_deg);

  std::fill(st.occ.begin(), st.occ.end(), 0.0f);
  if (frame_ok && st.has_route()) st.find_occluders(p.occlusion, camera, bend, progress, stats_);

  const double lo = progress - p.corridor.behind_m, hi = progress + p.corridor.ahead_m;
  const glm::dvec2 eye_g(eye);
  for (std::size_t j = 1; j < out_.size(); ++j) {
    double v_dist = 0.0, v_route = 0.0;
    if (st.placed[j]) {
      if (eye_ok) v_dist = ramp(glm::length(st.pos[j] - eye_g), p.view.near_m, p.view.far_m);
      if (st.stretch_begin[j] != st.stretch_begin[j + 1]) {
        const double gap = std::max(st.route_distance(j, lo, hi) - st.rho[j], 0.0);
        v_route = ramp(gap, p.corridor.full_m, p.corridor.zero_m);
      }
    }
    const double v_view = 1.0 - k * (1.0 - v_dist);
    const double e = std::max(v_route, static_cast<double>(st.roi[j]));
    const double r = e + (1.0 - e) * p.view.weight * v_view;
    const float o = st.occ[j];
    const State::ClassRules& cr = st.classes[st.style_class[j]];
    Strongest a = cr.at_no_occluder;
    if (o > 0.0f) {
      a = Strongest{};
      for (const RelevanceRule& rule : cr.occluder) a.add(rule, static_cast<double>(o));
    }
    for (const RelevanceRule& rule : cr.relevance) a.add(rule, r);
    out_[j] = {static_cast<float>(r), o, static_cast<float>(a.height_scale),
               static_cast<float>(a.fade), static_cast<float>(a.emphasis)};
  }
  return out_;
}

}  // namespace berann
