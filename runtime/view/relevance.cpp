// RelevanceModel (relevance.hpp has the formulas): per-feature tables built once, the route's
// stretches near each feature built in set_route(), the relevance and appearance per frame;
// the occluders are relevance_occluders.cpp's.
#include <berann/view/relevance.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include <glm/geometric.hpp>

#include "view/relevance_grid.hpp"
#include "view/relevance_occluders.hpp"

namespace berann {
namespace {

using relevance::Box;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMaxFootprintM = 2000.0;  // footprint radii are capped here
constexpr double kMaxHeightM = 1000.0;     // heights too (a bad tag must not widen searches)
constexpr double kMinRouteCellM = 25.0;

constexpr double kMaxCoordM = 1e7;  // ENU points beyond 10,000 km count as not placed
// The end entries of the by-id lists (State::roi, State::near): past every feature id.
constexpr std::uint32_t kNoFeature = std::numeric_limits<std::uint32_t>::max();

bool in_world(glm::dvec2 v) {
  return std::abs(v.x) <= kMaxCoordM && std::abs(v.y) <= kMaxCoordM;  // false for NaN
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
  relevance::FeatureTable features;
  std::vector<std::uint8_t> style_class;  // the class whose rules apply
  // v_roi by feature id where it is above 0 (most features have none: only these are
  // kept), then an end entry.
  struct Roi {
    std::uint32_t feature = kNoFeature;
    float v = 0.0f;
  };
  std::vector<Roi> roi;
  // The style's rules by class, split by input: most features are no occluder (o = 0), and
  // for them the occluder rules give a constant per class.
  struct ClassRules {
    std::vector<RelevanceRule> relevance, occluder;
    Strongest at_no_occluder;
  };
  std::array<ClassRules, kFeatureClassCount> classes;
  // The route, its segment grid and per feature the stretches of consecutive segments within
  // reach of it.
  relevance::RouteLine route;
  relevance::UniformGrid route_grid;
  struct Stretch {
    std::uint32_t first = 0, last = 0;  // segments
    double min_distance = 0.0;          // centroid to the stretch
  };
  std::vector<Stretch> stretches;
  // The features with stretches (those within reach of the route: few), by id, where theirs
  // begin in `stretches`; they end where the next one's begin, the last at an end entry.
  struct Near {
    std::uint32_t feature = kNoFeature, first = 0;
  };
  std::vector<Near> near;
  relevance::OccluderSearch occluders;  // each frame's o into the appearance's occluder

  double route_distance(std::size_t j, std::size_t n, double lo, double hi) const;
};

// Distance from feature j's centroid (near[n]) to the route between s = lo and s = hi;
// infinity when no stretch of it lies within reach.
double RelevanceModel::State::route_distance(std::size_t j, std::size_t n, double lo,
                                             double hi) const {
  const std::vector<double>& s = route.s;
  double best = kInf;
  for (std::uint32_t k = near[n].first; k < near[n + 1].first; ++k) {
    const Stretch& st = stretches[k];
    const double s0 = s[st.first], s1 = s[st.last + 1];
    if (s1 < lo || s0 > hi) continue;
    if (s0 >= lo && s1 <= hi) {
      best = std::min(best, st.min_distance);
      continue;
    }
    for (std::uint32_t seg = st.first; seg <= st.last; ++seg) {  // cut by the window
      const double a = s[seg], b = s[seg + 1];
      if (b < lo || a > hi) continue;
      const double len = b - a;
      const double t0 = len > 0.0 ? std::max((lo - a) / len, 0.0) : 0.0;
      const double t1 = len > 0.0 ? std::min((hi - a) / len, 1.0) : 0.0;
      best = std::min(
          best, segment_distance(features.pos(j), route.pos[seg], route.pos[seg + 1], t0, t1));
    }
  }
  return best;
}

RelevanceModel::RelevanceModel(const Scene& scene, RelevanceStyle style)
    : style_(std::move(style)), state_(std::make_unique<State>()) {
  State& st = *state_;
  relevance::FeatureTable& t = st.features;
  const std::size_t n = scene.features.size();
  out_.assign(n, FeatureAppearance{});
  t.pos_f.assign(n, glm::vec2(0.0f));
  t.placed.assign(n, 0);
  t.rho_f.assign(n, 0.0f);
  t.height_f.assign(n, 0.0f);
  st.roi.assign(1, State::Roi{});
  st.near.assign(1, State::Near{});
  st.style_class.assign(n, static_cast<std::uint8_t>(FeatureClass::none));
  for (std::size_t j = 1; j < n; ++j) {
    const SceneFeature& f = scene.features[j];
    const bool known = static_cast<std::size_t>(f.feature_class) < kFeatureClassCount;
    st.style_class[j] = static_cast<std::uint8_t>(f.landmark ? FeatureClass::landmark
                                                  : known    ? f.feature_class
                                                             : FeatureClass::none);
    const double area = f.area_m2, height = f.height_m;
    if (std::isfinite(area) && area > 0.0)
      t.rho_f[j] = static_cast<float>(std::min(std::sqrt(area / std::numbers::pi), kMaxFootprintM));
    if (std::isfinite(height) && height > 0.0)
      t.height_f[j] = static_cast<float>(std::min(height, kMaxHeightM));
    const glm::vec2 c(f.centroid_enu);
    if (in_world(glm::dvec2(c))) {
      t.pos_f[j] = c;
      t.placed[j] = 1;
    }
  }
  st.occluders.build(t, style_.params.occlusion);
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
}

RelevanceModel::~RelevanceModel() = default;
RelevanceModel::RelevanceModel(RelevanceModel&&) noexcept = default;
RelevanceModel& RelevanceModel::operator=(RelevanceModel&&) noexcept = default;

void RelevanceModel::clear_route() {
  State& st = *state_;
  st.route = {};
  st.route_grid.build({}, 1.0);
  st.stretches.clear();
  st.near.assign(1, State::Near{});
}

void RelevanceModel::set_route(const RoutePolyline& route) {
  clear_route();
  State& st = *state_;
  bool keep_s = route.s_m.size() == route.pos_enu.size();
  for (std::size_t i = 0; i < route.pos_enu.size(); ++i) {
    if (!in_world(route.pos_enu[i])) {
      keep_s = false;
      continue;
    }
    keep_s = keep_s && std::isfinite(route.s_m[i]) && (i == 0 || route.s_m[i] >= route.s_m[i - 1]);
    st.route.pos.push_back(route.pos_enu[i]);
  }
  if (st.route.pos.empty()) return;
  if (keep_s) {
    st.route.s = route.s_m;
  } else {
    st.route.s.assign(1, 0.0);
    for (std::size_t i = 1; i < st.route.pos.size(); ++i)
      st.route.s.push_back(st.route.s.back() + glm::length(st.route.pos[i] - st.route.pos[i - 1]));
  }
  if (st.route.pos.size() == 1) {  // a point: one segment of length 0
    st.route.pos.push_back(st.route.pos[0]);
    st.route.s.push_back(st.route.s[0]);
  }
  const std::size_t segments = st.route.pos.size() - 1;
  std::vector<Box> boxes(segments);
  for (std::size_t i = 0; i < segments; ++i) {
    boxes[i] = {glm::min(st.route.pos[i], st.route.pos[i + 1]),
                glm::max(st.route.pos[i], st.route.pos[i + 1])};
  }
  const RelevanceParams::Corridor& corridor = style_.params.corridor;
  st.route_grid.build(boxes, std::max(corridor.zero_m, kMinRouteCellM));

  // Per feature, the segments within reach (zero_m beyond its footprint), as stretches.
  std::vector<std::uint32_t> seen(segments, 0u);
  std::vector<std::pair<std::uint32_t, double>> near;
  const relevance::FeatureTable& t = st.features;
  st.near.clear();
  for (std::size_t j = 0; j < t.size(); ++j) {
    const auto first = static_cast<std::uint32_t>(st.stretches.size());
    if (j > 0 && t.placed[j]) {
      const double reach = corridor.zero_m + t.rho(j);
      near.clear();
      st.route_grid.for_each(Box::around(t.pos(j), reach), [&](std::uint32_t seg) {
        if (seen[seg] == j) return;
        seen[seg] = static_cast<std::uint32_t>(j);
        const double d = segment_distance(t.pos(j), st.route.pos[seg], st.route.pos[seg + 1]);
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
    if (st.stretches.size() > first) st.near.push_back({static_cast<std::uint32_t>(j), first});
  }
  st.near.push_back({kNoFeature, static_cast<std::uint32_t>(st.stretches.size())});
}

void RelevanceModel::set_regions_of_interest(std::vector<RegionOfInterest> regions) {
  State& st = *state_;
  std::erase_if(regions, [](const RegionOfInterest& r) { return !in_world(r.center_enu); });
  for (RegionOfInterest& r : regions) {
    r.radius_m = std::isfinite(r.radius_m) ? std::max(r.radius_m, 0.0) : 0.0;
    r.weight = std::isfinite(r.weight) ? std::clamp(r.weight, 0.0, 1.0) : 0.0;
  }
  const double falloff = style_.params.regions.falloff_m;
  const relevance::FeatureTable& t = st.features;
  st.roi.clear();
  for (std::size_t j = 0; j < t.size(); ++j) {
    double v = 0.0;
    if (j > 0 && t.placed[j]) {
      for (const RegionOfInterest& r : regions) {
        const double gap =
            std::max(glm::length(t.pos(j) - r.center_enu) - r.radius_m - t.rho(j), 0.0);
        v = std::max(v, r.weight * ramp(gap, 0.0, falloff));
      }
    }
    if (static_cast<float>(v) != 0.0f)
      st.roi.push_back({static_cast<std::uint32_t>(j), static_cast<float>(v)});
  }
  st.roi.push_back({});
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
  const bool frame_ok = eye_ok && finite(frame.camera_enu) && std::isfinite(frame.forward.x) &&
                        std::isfinite(frame.forward.y) && std::isfinite(frame.ground_z_m) &&
                        std::abs(glm::length(frame.forward) - 1.0) < 1e-6;
  const double progress = std::isfinite(route_progress_m) ? route_progress_m : 0.0;
  const double alpha =
      std::isfinite(camera.view_angle.value) ? std::clamp(camera.view_angle.value, 0.0, 90.0) : 0.0;
  const double k =
      p.view.distance_weight_at_0_deg +
      alpha / 90.0 * (p.view.distance_weight_at_90_deg - p.view.distance_weight_at_0_deg);

  if (frame_ok && !st.route.empty()) {
    st.occluders.find(st.features, st.route, camera, bend, progress, out_, stats_);
  } else {
    for (FeatureAppearance& a : out_) a.occluder = 0.0f;
  }

  const double lo = progress - p.corridor.behind_m, hi = progress + p.corridor.ahead_m;
  const glm::dvec2 eye_g(eye);
  const relevance::FeatureTable& t = st.features;
  std::size_t near = 0, roi = 0;  // the next entries at or past j, both by id
  for (std::size_t j = 1; j < out_.size(); ++j) {
    while (st.near[near].feature < j) ++near;  // the end entry stops both
    while (st.roi[roi].feature < j) ++roi;
    double v_dist = 0.0, v_route = 0.0;
    if (t.placed[j]) {
      if (eye_ok) v_dist = ramp(glm::length(t.pos(j) - eye_g), p.view.near_m, p.view.far_m);
      if (st.near[near].feature == j) {
        const double gap = std::max(st.route_distance(j, near, lo, hi) - t.rho(j), 0.0);
        v_route = ramp(gap, p.corridor.full_m, p.corridor.zero_m);
      }
    }
    const double v_view = 1.0 - k * (1.0 - v_dist);
    const float v_roi = st.roi[roi].feature == j ? st.roi[roi].v : 0.0f;
    const double e = std::max(v_route, static_cast<double>(v_roi));
    const double r = e + (1.0 - e) * p.view.weight * v_view;
    const float o = out_[j].occluder;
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
