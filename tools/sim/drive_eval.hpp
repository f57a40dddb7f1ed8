// Shared by the pose tests and the berann-bench pose suite: a synthetic city route, and the
// error of a replayed drive against its truth.
#pragma once

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include <berann/core/angle.hpp>
#include <berann/geo/route_file.hpp>
#include <berann/pose/drive_replay.hpp>

namespace berann::sim {

// A ~2.4 km loop through a grid of streets near Monaco: straights, right-angle turns, a curve.
inline Route city_route() {
  Route r;
  r.name = "test loop";
  const LocalFrame frame({43.7384, 7.4246, 0.0});
  const std::vector<glm::dvec2> corners = {{0, 0},     {400, 0},    {400, 300}, {100, 300},
                                           {100, 600}, {-200, 600}, {-200, 100}};
  auto add = [&](glm::dvec2 p) {
    const GeoPoint g = frame.to_geo({p.x, p.y, 0.0});
    r.points.push_back(g);
  };
  for (std::size_t i = 0; i + 1 < corners.size(); ++i) {
    const glm::dvec2 a = corners[i], b = corners[i + 1];
    const int n = static_cast<int>(std::ceil(glm::length(b - a) / 20.0));
    for (int k = 0; k < n; ++k) add(a + (b - a) * (static_cast<double>(k) / n));
  }
  // A quarter circle of radius 100 m back towards the start.
  for (int k = 0; k <= 20; ++k) {
    const double a = std::numbers::pi * (1.0 + 0.5 * k / 20.0);
    add(glm::dvec2(-100.0, 100.0) + 100.0 * glm::dvec2(std::cos(a), std::sin(a)));
  }
  return r;
}

struct DriveErrors {
  double pos_rms_m = 0.0;
  double pos_p95_m = 0.0;
  double pos_max_m = 0.0;
  double heading_rms_deg = 0.0;
  double outage_drift_pct = 0.0;  // worst error at the end of an outage / distance driven in it
  double outage_drift_m = 0.0;
  int samples = 0;
};

// Steps the replay at 10 Hz and compares the (displayed, if matched) pose with truth; `each`
// (if set) sees every step's time and pose.
inline DriveErrors evaluate(
    DriveReplay& replay, bool displayed = false,
    const std::function<void(double, const PoseEstimate&)>& each = nullptr) {
  DriveErrors e;
  std::vector<double> errs;
  double sum2 = 0.0, hsum2 = 0.0;
  int hn = 0;
  bool was_out = false;
  double out_start_s = 0.0;
  double last_err = 0.0;
  for (double t = replay.start_time_s(); replay.step_until(t); t += 0.1) {
    const auto truth = replay.truth_at(t);
    const PoseEstimate& p = replay.pose();
    if (each) each(t, p);
    if (!truth || !p.valid() || p.status == PoseStatus::position_only) continue;
    const glm::dvec2 pos = displayed ? p.display_pos_enu() : p.pos_enu;
    const double err = glm::length(pos - truth->pos_enu);
    if (truth->in_outage && !was_out) out_start_s = truth->s_m;
    if (!truth->in_outage && was_out) {
      const double driven = truth->s_m - out_start_s;
      if (driven > 50.0 && last_err / driven * 100.0 > e.outage_drift_pct) {
        e.outage_drift_pct = last_err / driven * 100.0;
        e.outage_drift_m = last_err;
      }
    }
    was_out = truth->in_outage;
    last_err = err;
    errs.push_back(err);
    sum2 += err * err;
    if (truth->speed_mps > 3.0) {
      const double hd =
          wrap_pi((displayed ? p.display_yaw_enu_rad() : p.yaw_enu_rad) - truth->yaw_enu_rad);
      hsum2 += hd * hd;
      ++hn;
    }
  }
  e.samples = static_cast<int>(errs.size());
  if (errs.empty()) return e;
  std::sort(errs.begin(), errs.end());
  e.pos_rms_m = std::sqrt(sum2 / static_cast<double>(errs.size()));
  e.pos_p95_m = errs[errs.size() * 95 / 100];
  e.pos_max_m = errs.back();
  e.heading_rms_deg = hn > 0 ? Radians(std::sqrt(hsum2 / hn)).degrees().value : 0.0;
  return e;
}

}  // namespace berann::sim
