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
void follow_preset(const panorama::Preset& p, double rad_per_px, const ViewBudget& view,
                   TessellationBudget& b) {
  const double length = p.end_m - p.start_m;
  if (!(length > 0.0)) return;
  const panorama::ArcLengthCurve curve(panorama::BSpline(p.control_points), length);
  constexpr int kSteps = 512;
  const double h = length / kSteps;
  for (int i = 0; i < kSteps; ++i) {
    const double a = i * h;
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

Result<TessellationBudget> tessellation_budget_from_presets(const std::vector<std::string>& files,
                                                            const ViewBudget& view) {
  constexpr double kPi = 3.14159265358979323846;
  const double rad_per_px = view.vertical_fov_deg * kPi / 180.0 / view.height_px;
  TessellationBudget b;
  b.nearest_bend_m = 1e300;
  for (const std::string& file : files) {
    auto set = panorama::load_preset_set(file);
    if (!set.ok()) return set.error();
    for (const auto& p : set->presets) {
      b.nearest_bend_m = std::min(b.nearest_bend_m, p.start_m);
      follow_preset(p, rad_per_px, view, b);
    }
  }
  if (b.nearest_bend_m == 1e300) return Error{"tessellation budget: no presets given"};
  if (b.max_edge_m == 0.0) b.tolerance_m = view.max_sag_px * rad_per_px * b.nearest_bend_m;
  // Quantization shares the tightest sag budget: the nearest bend's.
  b.quantization_m = view.max_sag_px * rad_per_px * b.nearest_bend_m;
  return b;
}

}  // namespace berann::bake
