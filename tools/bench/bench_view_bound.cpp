// What any bend can give the route at the same camera: the geometric bound behind the gain
// targets, computed on the CPU (the deformation's twin and the camera's projection, no GPU
// and no buildings). For each view angle the follow camera of a vehicle at 12 m/s on a
// straight, flat road is placed as NavigationView places it, and the route ribbon of the
// next 2 km (RouteOverlayStyle: 9 m, at least 5 px) is measured as
//   - px: its screen area, sum over 2 m steps of screen length x screen width (the lateral
//     edges bent and projected, never under the minimum width) inside the viewport;
//   - metres: the part of it inside the viewport;
// for plain perspective, the shipped view_angle_table, and the best of a family of presets
// (start 20/60/120 m past the vehicle, length 400/800/1500 m, curves
// (0,0) (f,0) (0.7,c1) (1,c2), monotone, rising or falling). A family member counts only
// where the bent sheet faces the camera by at least 8 degrees along the route (or as much as
// the plain ground does, where less): steeper sheets turn the city's back to the viewer.
// Occlusion is left out on purpose: it is what the gain set on real drives measures; this
// shows how much of the target the bend alone can reach -> view_bound.csv/.png.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

#include <glm/geometric.hpp>

#include <berann/panorama/deformation.hpp>
#include <berann/view/follow_camera.hpp>
#include <berann/view/route_overlay.hpp>
#include "bench_view_common.hpp"

namespace berann::bench {
namespace {

constexpr double kStepM = 2.0;
constexpr double kMinFacingDeg = 8.0;
constexpr double kSpeedMps = 12.0;

struct RibbonOnScreen {
  double px = 0.0;
  double metres = 0.0;
  double min_facing_deg = 90.0;  // the smallest angle between the sheet and a sight line
};

// The ribbon of the next `ahead_m` along +forward from `vehicle` (on the ground, z = 0).
RibbonOnScreen ribbon_on_screen(const Camera& camera, const panorama::Deformation& bend,
                                const glm::dvec3& vehicle, const RouteOverlayStyle& style) {
  const glm::dvec2 forward = camera.forward();
  const glm::dvec3 f(forward, 0.0), r(forward.y, -forward.x, 0.0);
  const glm::dvec2 size(camera.viewport);
  const auto inside = [&](const glm::dvec2& p) {
    return p.x >= 0.0 && p.y >= 0.0 && p.x < size.x && p.y < size.y;
  };
  RibbonOnScreen out;
  std::optional<glm::dvec2> last;
  for (double s = 0.0; s <= style.ahead_m; s += kStepM) {
    const glm::dvec3 p = vehicle + s * f;
    const glm::dvec3 bent = bend.point(p);
    const glm::dvec3 normal = bend.normal(p, {0.0, 0.0, 1.0});
    const glm::dvec3 sight = glm::normalize(camera.position_enu - bent);
    out.min_facing_deg =
        std::min(out.min_facing_deg, std::asin(std::clamp(glm::dot(normal, sight), -1.0, 1.0)) *
                                         180.0 / std::numbers::pi);
    const auto c = camera.project(bent);
    const auto left = camera.project(bend.point(p - 0.5 * style.width_m * r));
    const auto right = camera.project(bend.point(p + 0.5 * style.width_m * r));
    if (!c || !left || !right || !inside(*c)) {
      last.reset();
      continue;
    }
    out.metres += kStepM;
    if (last) {
      const double width = std::max(style.min_width_px, glm::length(*right - *left));
      out.px += glm::length(*c - *last) * width;
    }
    last = c;
  }
  return out;
}

// The camera NavigationView settles on for a vehicle at the origin heading north.
Camera settled_camera(Degrees alpha, glm::ivec2 viewport) {
  FollowCamera follow;
  FollowInput in;
  in.target_enu = {0.0, 0.0, 0.0};
  in.yaw_enu_rad = 0.5 * std::numbers::pi;
  in.speed_mps = kSpeedMps;
  in.view_angle = alpha;
  in.viewport = viewport;
  follow.update(in, 0.0);           // snaps
  for (int k = 1; k <= 200; ++k) {  // 20 s of driving: the look-ahead settles
    in.target_enu.y = kSpeedMps * 0.1 * k;
    follow.update(in, 0.1 * k);
  }
  return follow.camera();
}

std::string curve_text(const std::vector<glm::dvec2>& points) {
  std::ostringstream s;
  for (const glm::dvec2& p : points) s << (s.tellp() ? " " : "") << p.x << ":" << p.y;
  return s.str();
}

}  // namespace

int view_bound(const ViewSuite& suite) {
  const glm::ivec2 viewport(suite.context->width, suite.context->height);
  const RouteOverlayStyle style;
  CsvTable table({"alpha_deg", "plain_px", "plain_m", "table_px_ratio", "table_m_ratio",
                  "best_px_ratio", "best_px_m_ratio", "best_px_preset", "best_m_ratio",
                  "best_m_px_ratio", "best_m_preset"});
  std::printf(
      "  (d) the bound: what a bend alone gives the route at the same camera (straight flat road, "
      "no buildings; best of the preset family, sheet facing the camera >= %.0f deg):\n",
      kMinFacingDeg);
  for (double alpha = 0.0; alpha <= 90.0; alpha += 10.0) {
    const Camera camera = settled_camera(Degrees(alpha), viewport);
    const glm::dvec2 forward = camera.forward();
    const glm::dvec3 vehicle(0.0, kSpeedMps * 20.0, 0.0);
    const panorama::BendFrame frame =
        panorama::BendFrame::from_compass(camera.position_enu, camera.compass_rad, 0.0);
    const panorama::Deformation flat(frame);
    const RibbonOnScreen plain = ribbon_on_screen(camera, flat, vehicle, style);
    const panorama::Deformation table_bend(panorama::interpolate(*suite.table, Degrees(alpha)),
                                           frame);
    const RibbonOnScreen shipped = ribbon_on_screen(camera, table_bend, vehicle, style);
    const double vehicle_ahead_m = glm::dot(glm::dvec2(vehicle - camera.position_enu), forward);
    const double min_facing = std::min(kMinFacingDeg, plain.min_facing_deg);

    double best_px = 0.0, best_px_m = 0.0, best_m = 0.0, best_m_px = 0.0;
    std::string best_px_preset = "-", best_m_preset = "-";
    for (const double start : {20.0, 60.0, 120.0})
      for (const double length : {400.0, 800.0, 1500.0})
        for (const double f : {0.1, 0.3})
          for (const double c1 : {-0.2, -0.1, -0.05, -0.02, 0.0, 0.02, 0.05, 0.1})
            for (const double c2 : {-0.45, -0.3, -0.2, -0.1, -0.05, 0.05, 0.1, 0.2, 0.3}) {
              if (c1 * c2 < 0.0 || std::abs(c2) < std::abs(c1)) continue;
              panorama::PanoramaConfig config;
              config.control_points = {{0.0, 0.0}, {f, 0.0}, {0.7, c1}, {1.0, c2}};
              config.start_m = std::max(1.0, vehicle_ahead_m + start);
              config.end_m = config.start_m + length;
              const panorama::Deformation bend(config, frame);
              const RibbonOnScreen r = ribbon_on_screen(camera, bend, vehicle, style);
              if (r.min_facing_deg < min_facing) continue;
              const double px = r.px / plain.px, m = r.metres / plain.metres;
              const std::string name = fmt(config.start_m, 0) + ".." + fmt(config.end_m, 0) +
                                       " m " + curve_text(config.control_points);
              if (m >= 0.9 && px > best_px) best_px = px, best_px_m = m, best_px_preset = name;
              if (px >= 0.95 && m > best_m) best_m = m, best_m_px = px, best_m_preset = name;
            }
    table.add_row({fmt(alpha, 0), fmt(plain.px, 0), fmt(plain.metres, 0),
                   fmt(shipped.px / plain.px, 3), fmt(shipped.metres / plain.metres, 3),
                   fmt(best_px, 3), fmt(best_px_m, 3), best_px_preset, fmt(best_m, 3),
                   fmt(best_m_px, 3), best_m_preset});
    std::printf(
        "    alpha %2.0f: plain %6.0f px %5.0f m | table px x%.2f m x%.2f | best px x%.2f (m "
        "x%.2f) | best m x%.2f (px x%.2f)\n",
        alpha, plain.px, plain.metres, shipped.px / plain.px, shipped.metres / plain.metres,
        best_px, best_px_m, best_m, best_m_px);
  }
  const std::string csv = suite.context->out_dir + "/view_bound.csv";
  table.write(csv);
  const std::string png = suite.context->out_dir + "/view_bound.png";
  const std::string gp =
      "set terminal pngcairo size 900,520 font 'DejaVu Sans,10'\nset termoption noenhanced\n"
      "set output '" +
      png +
      "'\nset datafile separator ','\nset key top left\nset grid\nset logscale y\n"
      "set yrange [0.3:10]\nset xlabel 'view angle alpha (deg)'\nset ylabel 'ratio to plain "
      "perspective (log)'\nset title 'What a bend alone gives the route of the next 2 km at the "
      "same camera (straight road, no buildings)'\nplot '" +
      csv + "' every ::1 using 1:4 with linespoints lw 2 title 'shipped table: route px', '" + csv +
      "' every ::1 using 1:5 with linespoints lw 2 dt 2 title 'shipped table: route m', '" + csv +
      "' every ::1 using 1:6 with linespoints title 'best preset (m >= 0.9x): route px', '" + csv +
      "' every ::1 using 1:9 with linespoints dt 2 title 'best preset (px >= 0.95x): route m', "
      "2 with lines dt 3 lc rgb '#555555' title 'target 2x'\n";
  run_gnuplot(gp, png);
  return 0;
}

}  // namespace berann::bench
