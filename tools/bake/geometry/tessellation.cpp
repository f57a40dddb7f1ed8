#include "bake/geometry/tessellation.hpp"

#include <algorithm>
#include <cmath>

#include <berann/panorama/arc_length_curve.hpp>
#include <berann/panorama/bspline.hpp>
#include <berann/panorama/preset.hpp>

namespace berann::bake {

double sag_m(double chord_m, double curvature_per_m) {
  return chord_m * chord_m * curvature_per_m / 8.0;
}

namespace {
// The longest chord whose sag stays under the pixel budget anywhere on one preset's bend: at
// arc length a the bend has curvature kappa(a) and lies at least s + a ahead of the camera,
// so the allowed sag there is rad_per_px * sag_px * (s + a).
// Only from `nearest_m` ahead on (0: the whole bend).
void follow_preset(const panorama::Preset& p, double rad_per_px, const ViewBudget& view,
                   TessellationBudget& b, double nearest_m = 0.0) {
  const double length = p.end_m - p.start_m;
  if (!(length > 0.0)) return;
  const panorama::ArcLengthCurve curve(panorama::BSpline(p.control_points), length);
  constexpr int kSteps = 512;
  const double h = length / kSteps;
  for (int i = 0; i < kSteps; ++i) {
    const double a = i * h;
    if (p.start_m + a + h < nearest_m) continue;
    const double kappa = std::abs(curve.angle(a + h) - curve.angle(a)) / h;
    if (kappa <= 1e-12) continue;
    const double distance = std::max(p.start_m + a, 1.0);
    const double tolerance = view.max_sag_px * rad_per_px * distance;
    const double edge = std::sqrt(8.0 * tolerance / kappa);
    if (b.max_edge_m == 0.0 || edge < b.max_edge_m) {
      b.max_edge_m = edge;
      b.tolerance_m = tolerance;
      b.binding_distance_m = distance;
    }
    b.curvature_per_m = std::max(b.curvature_per_m, kappa);
  }
}
}  // namespace

double TessellationBudget::max_edge_for(const std::string& loa) const {
  for (const LoaEdge& e : loa_edges)
    if (e.loa == loa) return e.max_edge_m;
  return max_edge_m;
}

Result<TessellationBudget> tessellation_budget_from_presets(const std::vector<std::string>& files,
                                                            const ViewBudget& view) {
  constexpr double kPi = 3.14159265358979323846;
  const double rad_per_px = view.vertical_fov_deg * kPi / 180.0 / view.height_px;
  TessellationBudget b;
  b.nearest_bend_m = 1e300;
  std::vector<panorama::PresetSet> sets;
  for (const std::string& file : files) {
    auto set = panorama::load_preset_set(file);
    if (!set.ok()) return set.error();
    for (const auto& p : set->presets) {
      b.nearest_bend_m = std::min(b.nearest_bend_m, p.start_m);
      follow_preset(p, rad_per_px, view, b);
    }
    sets.push_back(std::move(set).value());
  }
  if (b.nearest_bend_m == 1e300) return Error{"tessellation budget: no presets given"};
  // Zone k >= 1 starts at its first tag minus the blend; the nearest start over every preset
  // of every set (interpolated presets lie between them), then the bend from there on.
  for (const panorama::PresetSet& set : sets) {
    for (std::size_t k = 1; k < set.zone_loas.size(); ++k) {
      const std::string& loa = set.zone_loas[k];
      auto it = std::find_if(b.loa_edges.begin(), b.loa_edges.end(),
                             [&loa](const TessellationBudget::LoaEdge& e) { return e.loa == loa; });
      if (it == b.loa_edges.end()) it = b.loa_edges.insert(it, {loa, 1e300, 0.0});
      for (const panorama::Preset& p : set.presets) {
        if (k - 1 >= p.zone_tags.size()) continue;
        const panorama::ZoneTag& tag = p.zone_tags[k - 1];
        it->nearest_m =
            std::min(it->nearest_m, p.start_m + (tag.t - tag.delta) * (p.end_m - p.start_m));
      }
    }
  }
  // A LoA that is some set's first zone is drawn from the camera on: the global budget.
  for (const panorama::PresetSet& set : sets)
    if (!set.zone_loas.empty())
      std::erase_if(b.loa_edges, [&set](const TessellationBudget::LoaEdge& e) {
        return e.loa == set.zone_loas.front();
      });
  for (TessellationBudget::LoaEdge& e : b.loa_edges) {
    TessellationBudget part;
    for (const panorama::PresetSet& set : sets)
      for (const auto& p : set.presets) follow_preset(p, rad_per_px, view, part, e.nearest_m);
    e.max_edge_m = part.max_edge_m;
  }
  if (b.max_edge_m == 0.0) b.tolerance_m = view.max_sag_px * rad_per_px * b.nearest_bend_m;
  // Quantization shares the tightest sag budget: the nearest bend's.
  b.quantization_m = view.max_sag_px * rad_per_px * b.nearest_bend_m;
  return b;
}

}  // namespace berann::bake
