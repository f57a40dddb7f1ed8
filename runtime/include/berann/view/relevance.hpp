/// @file
/// Relevance per feature per frame (paper §3.4, DESIGN §4) and the style that maps it to an
/// appearance. RelevanceModel is built once per scene; the route and the regions of interest
/// are set when they change; evaluate() runs every frame, allocates nothing and fills one
/// FeatureAppearance per feature id (relevance r, occluder o, height scale, fade, emphasis) for
/// the renderer to upload per id. It does not draw, upload, match the route or pick the view
/// angle. The style is data: routes/styles/relevance.json (README "Relevance style files").
///
/// Per feature j: ground centroid c_j, footprint radius rho_j = sqrt(area_m2 / pi) (0 for lines
/// and points), height h_j. Per frame: the eye E (the camera), the bend (its frame gives the
/// forward axis and the ground plane R), the view angle alpha and the route progress s.
/// ramp(x; a, b) is 1 for x <= a, 0 for x >= b, linear between (a step at a when b <= a).
///
///   view distance   D_j = |c_j - E| on the ground. The bend rolls the sheet up along the
///                   forward axis only, keeping the ground distance ahead d and the lateral
///                   offset l, so the distance along the bent sheet is hypot(d, l) = D_j
///   distance        v_dist  = ramp(D_j; near_m, far_m)
///   view metrics    v_view  = 1 - k(alpha) (1 - v_dist),
///                   k(alpha) = mix(distance_weight_at_0_deg, distance_weight_at_90_deg,
///                   alpha / 90): steep, map-like views weight distance less
///   route corridor  v_route = ramp(max(0, dist(c_j, route[s - behind_m, s + ahead_m]) - rho_j);
///                   full_m, zero_m): the footprint's distance to the route ahead of s and a
///                   short part behind it; 0 without a route
///   regions         v_roi   = max_i w_i ramp(max(0, |c_j - o_i| - R_i - rho_j); 0, falloff_m)
///   relevance       e = max(v_route, v_roi)            (explicit: the task's regions)
///                   r = e + (1 - e) * weight * v_view  (implicit view metrics fill the rest)
/// so r = 1 along the route and inside full-weight regions, at most `weight` elsewhere, falling
/// with distance (less so at steep views).
///
/// Occluder o_j in [0, 1]: how much j hides the route just ahead. Route samples every
/// ahead_m / (samples - 1) metres over [s, s + ahead_m] that lie ahead of the eye, within
/// max_range_m and on screen (the bent sample projected by the camera, 10% margin) give sight
/// lines from the eye to the bent sample. In the bend frame (horizontal position on the bent
/// sheet, height u above R), with T_j j's bent roof centre (its centroid at height h_j through
/// the bend) and t_j the position of T_j along the sight line's ground projection (0 at the
/// eye, 1 at the sample):
///   o_j = max over sight lines with 0 < t_j < 1 of
///         (1 - min(gap_j / lateral_margin_m, 1)) * clamp((T_j.u - line_u(t_j)) / cover_m, 0, 1)
/// with gap_j = max(0, distance of T_j from the ground projection - rho_j) and line_u(t) the
/// sight line's height at t: a roof cover_m above the line, within lateral_margin_m of it,
/// hides the route. Cost: the candidates come from a uniform grid over the features with a
/// height, walked along each sight line's ground path with a conservative lateral tolerance
/// (the line's angle, and how far roofs lean in the bent zone); the bend enters through a
/// per-frame table of the CPU deformation's bend_plane() every 5 m (millimetres off), so a
/// candidate costs a table lookup, not a curve evaluation.
/// The route corridor: a uniform grid over the route segments, queried once per feature in
/// set_route() to list the stretches of route within its reach; evaluate() checks those against
/// the window [s - behind_m, s + ahead_m], exactly where the window cuts a stretch.
///
/// Appearance: each property starts neutral (height_scale 1, fade 0, emphasis 0); each rule of
/// the feature's class gives mix(low, high, w) with w the rule's trapezoid weight of its input
/// (r or o); per property the strongest rule wins (height_scale: the lowest value, fade and
/// emphasis: the highest), so the rule order does not matter. A feature flagged `landmark`
/// takes the "landmark" class's rules. Feature 0 ("none") is neutral with r = o = 0.
///
/// Defined behaviour: no route, an empty route or a route far from the scene: v_route = o = 0
/// everywhere. A one-point route is a point (its corridor a disc, one sight line). Route points
/// that are not finite or lie beyond 10,000 km are dropped; s_m is recomputed from the points
/// unless it is finite, non-decreasing and as long as pos_enu. A centroid that is not finite or
/// lies beyond 10,000 km: no distance, corridor, region or occluder term (v_dist = 0).
/// Non-finite or negative heights and areas count as 0; a non-finite view angle as 0 (and it is
/// clamped to [0, 90]); a non-finite progress as 0; a non-finite eye as infinitely far
/// (v_dist = 0, no sight lines); a bend frame that is not finite or not unit: no sight lines.
/// Every output is finite and in range.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec2.hpp>

#include <berann/core/angle.hpp>
#include <berann/core/result.hpp>
#include <berann/geo/route_file.hpp>
#include <berann/panorama/deformation.hpp>
#include <berann/render/camera.hpp>
#include <berann/scene/feature_class.hpp>
#include <berann/scene/scene.hpp>

namespace berann {

/// A circle of interest in ENU (the destination, a POI): full relevance inside radius_m, falling
/// to 0 over RelevanceParams::Regions::falloff_m beyond it, scaled by weight in [0, 1].
struct RegionOfInterest {
  glm::dvec2 center_enu{0.0};
  double radius_m = 0.0;
  double weight = 1.0;
};

/// How a trapezoid's ramps rise and fall: straight, or smoothstep (3x^2 - 2x^3).
enum class RampShape : std::uint8_t { linear, smooth };

/// The paper's trapezoid weight of x for u = (u0, u1, u2, u3), u0 <= u1 <= u2 <= u3: 0 below u0,
/// rising over [u0, u1], 1 over [u1, u2], falling over [u2, u3], 0 above u3. At a corner where
/// two of them coincide the plateau wins (x == u0 == u1 gives 1). A non-finite x gives 0.
/// Inline: evaluate() calls it for every rule of every feature.
inline double trapezoid_weight(const std::array<double, 4>& u, double x,
                               RampShape shape = RampShape::linear) {
  if (!(x >= u[0] && x <= u[3])) return 0.0;  // also NaN
  double w = 1.0;
  if (x < u[1]) {
    w = (x - u[0]) / (u[1] - u[0]);  ///< u0 <= x < u1, so u1 > u0
  } else if (x > u[2]) {
    w = (u[3] - x) / (u[3] - u[2]);  ///< u2 < x <= u3, so u3 > u2
  }
  w = std::clamp(w, 0.0, 1.0);
  return shape == RampShape::smooth ? w * w * (3.0 - 2.0 * w) : w;
}

struct RelevanceRule {
  enum class Property : std::uint8_t { height_scale, fade, emphasis };
  enum class Input : std::uint8_t { relevance, occluder };
  Property property = Property::fade;
  Input input = Input::relevance;
  std::array<double, 4> trapezoid{0.0, 0.0, 1.0, 1.0};
  double low = 0.0;   ///< the value where the weight is 0
  double high = 0.0;  ///< the value where the weight is 1
  RampShape shape = RampShape::linear;
  /// mix(low, high, trapezoid_weight(trapezoid, x, shape))
  double value(double x) const {
    return low + trapezoid_weight(trapezoid, x, shape) * (high - low);
  }
};

/// The "relevance" section of a style file; the defaults are the shipped values.
struct RelevanceParams {
  struct View {
    double weight = 0.6;    ///< the most r that view metrics give away from route and regions
    double near_m = 150.0;  ///< v_dist = 1 up to here
    double far_m = 1500.0;  ///< v_dist = 0 from here (> near_m)
    double distance_weight_at_0_deg = 1.0;   ///< k(alpha) at a horizontal view
    double distance_weight_at_90_deg = 0.4;  ///< ... looking straight down
  } view;
  struct Corridor {
    double full_m = 20.0;     ///< footprint distance to the route with v_route = 1
    double zero_m = 70.0;     ///< ... with v_route = 0 (>= full_m)
    double behind_m = 40.0;   ///< route behind the progress s that still counts
    double ahead_m = 4000.0;  ///< route ahead of s that counts
  } corridor;
  struct Regions {
    double falloff_m = 60.0;             ///< v_roi falls from w to 0 over this beyond the circle
    double destination_radius_m = 60.0;  ///< destination_region()
    double poi_radius_m = 30.0;          ///< poi_region()
    double poi_weight = 0.7;
  } regions;
  struct Occlusion {
    double ahead_m = 500.0;         ///< route ahead of s whose samples get sight lines
    int samples = 21;               ///< samples over [s, s + ahead_m], in [1, 64]
    double lateral_margin_m = 6.0;  ///< footprint-to-sight-line distance where o falls to 0
    double cover_m = 4.0;           ///< roof height above the sight line for full o
    double max_range_m = 1500.0;    ///< samples farther from the eye get no sight line
  } occlusion;
};

struct RelevanceStyle {
  RelevanceParams params;
  std::array<std::vector<RelevanceRule>, kFeatureClassCount> rules;  ///< by FeatureClass value
  const std::vector<RelevanceRule>& rules_for(FeatureClass c) const {
    return rules[static_cast<std::size_t>(c)];
  }
};

/// Parses a style file; `source` names it in messages, which read `source: json.path: reason`
/// ("routes/styles/x.json: classes.building[0].trapezoid: must be ordered u0 <= u1 <= u2 <= u3,
/// found [0.5, 0.2, 1, 1]"). Unknown members, classes, properties and inputs are errors.
Result<RelevanceStyle> parse_relevance_style(std::string_view text, const std::string& source);
Result<RelevanceStyle> load_relevance_style(const std::string& path);

/// Regions with the style's default radius and weight.
RegionOfInterest destination_region(const RelevanceParams& params, glm::dvec2 center_enu);
RegionOfInterest poi_region(const RelevanceParams& params, glm::dvec2 center_enu);

/// One feature's values for this frame; floats, as uploaded.
struct FeatureAppearance {
  float relevance = 0.0f;     ///< r in [0, 1]
  float occluder = 0.0f;      ///< o in [0, 1]
  float height_scale = 1.0f;  ///< 1 = as baked, lower = lowered towards the ground
  float fade = 0.0f;          ///< 0 = as is, 1 = fully faded toward the background
  float emphasis = 0.0f;      ///< 0 = as is, 1 = fully highlighted
};

class RelevanceModel {
 public:
  /// Copies what it needs of the scene's feature table (the scene may go away).
  RelevanceModel(const Scene& scene, RelevanceStyle style);
  ~RelevanceModel();
  RelevanceModel(RelevanceModel&&) noexcept;
  RelevanceModel& operator=(RelevanceModel&&) noexcept;

  /// The route in the scene's ENU frame (empty: none). Builds the segment grid and each
  /// feature's stretches of route within reach: O(features) grid queries, not per frame.
  void set_route(const RoutePolyline& route);
  void clear_route();
  /// Replaces the regions; their term is computed here per feature, not per frame. Regions
  /// with a non-finite centre are dropped; radius and weight are clamped to >= 0 and [0, 1].
  void set_regions_of_interest(std::vector<RegionOfInterest> regions);

  /// The frame's values, indexed by feature id (the same storage every frame). The eye and
  /// the view angle come from `camera`, the bend and its frame from `bend`.
  const std::vector<FeatureAppearance>& evaluate(const Camera& camera,
                                                 const panorama::Deformation& bend,
                                                 double route_progress_m);
  const std::vector<FeatureAppearance>& appearance() const { return out_; }

  /// What the last evaluate() did, for benchmarks and tests.
  struct FrameStats {
    int sight_lines = 0;
    std::size_t occluder_candidates = 0;  ///< feature tests, once per feature and sight line
    std::size_t occluders = 0;            ///< features with o > 0
  };
  const FrameStats& last_frame() const { return stats_; }
  const RelevanceStyle& style() const { return style_; }
  std::size_t feature_count() const { return out_.size(); }

 private:
  struct State;  ///< grids, per-feature tables, per-frame scratch (relevance.cpp)
  RelevanceStyle style_;
  std::unique_ptr<State> state_;
  std::vector<FeatureAppearance> out_;
  FrameStats stats_;
};

}  // namespace berann
