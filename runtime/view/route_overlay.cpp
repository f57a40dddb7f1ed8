#include <berann/view/route_overlay.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <glm/geometric.hpp>

namespace berann {
namespace {

struct Sample {
  double s_m;
  glm::dvec2 pos;
  glm::dvec2 dir;  // unit tangent (averaged at polyline vertices)
  double miter;    // 1 / cos(half the turn) at polyline vertices, clamped
};

// The point and segment direction at s along the route (clamped to the route).
Sample at(const RoutePolyline& r, double s, std::size_t& seg) {
  const std::size_t n = r.pos_enu.size();
  while (seg + 2 < n && r.s_m[seg + 1] < s) ++seg;
  const double len = r.s_m[seg + 1] - r.s_m[seg];
  const double t = len > 0.0 ? std::clamp((s - r.s_m[seg]) / len, 0.0, 1.0) : 0.0;
  const glm::dvec2 d = r.pos_enu[seg + 1] - r.pos_enu[seg];
  const double dl = glm::length(d);
  return {s, glm::mix(r.pos_enu[seg], r.pos_enu[seg + 1], t),
          dl > 0.0 ? d / dl : glm::dvec2(1.0, 0.0), 1.0};
}

// Samples of [s0, s1]: every step, every polyline vertex inside (with the averaged
// direction and a miter, so corners stay sharp and the width constant), and the cut points.
void resample(const RoutePolyline& r, double s0, double s1, double step, const double* cuts,
              int cut_count, std::vector<Sample>& out) {
  struct Mark {
    double s;
    int vertex;  // polyline vertex index, or -1
  };
  thread_local std::vector<Mark> marks;
  marks.clear();
  for (double s = s0; s < s1; s += step) marks.push_back({s, -1});
  marks.push_back({s1, -1});
  for (int i = 0; i < cut_count; ++i)
    if (cuts[i] > s0 && cuts[i] < s1) marks.push_back({cuts[i], -1});
  for (std::size_t v = 1; v + 1 < r.s_m.size(); ++v)
    if (r.s_m[v] > s0 && r.s_m[v] < s1) marks.push_back({r.s_m[v], static_cast<int>(v)});
  std::sort(marks.begin(), marks.end(), [](const Mark& a, const Mark& b) {
    return a.s < b.s || (a.s == b.s && a.vertex > b.vertex);
  });
  out.clear();
  std::size_t seg = 0;
  for (const Mark& m : marks) {
    if (!out.empty() && m.s - out.back().s_m < 1e-3) continue;  // the vertex sorts first
    if (m.vertex < 0) {
      out.push_back(at(r, m.s, seg));
      continue;
    }
    const std::size_t v = static_cast<std::size_t>(m.vertex);
    const glm::dvec2 a = r.pos_enu[v] - r.pos_enu[v - 1];
    const glm::dvec2 b = r.pos_enu[v + 1] - r.pos_enu[v];
    const glm::dvec2 ua = glm::length(a) > 0.0 ? glm::normalize(a) : glm::dvec2(1.0, 0.0);
    const glm::dvec2 ub = glm::length(b) > 0.0 ? glm::normalize(b) : ua;
    glm::dvec2 mid = ua + ub;
    const double ml = glm::length(mid);
    mid = ml > 1e-9 ? mid / ml : glm::dvec2(-ua.y, ua.x);
    const double c = std::max(glm::dot(mid, ua), 0.5);  // miter limit 2
    out.push_back({m.s, r.pos_enu[v], mid, 1.0 / c});
  }
}

class MeshWriter {
 public:
  MeshWriter(Mesh& mesh, const glm::dvec3& origin) : mesh_(mesh), origin_(origin) {
    mesh_.origin_enu = origin;
    mesh_.vertices.clear();
    mesh_.indices.clear();
  }
  std::uint32_t vertex(const glm::dvec3& p, std::uint32_t id, FeatureClass c) {
    MeshVertex v;
    v.position = glm::vec3(p - origin_);
    v.normal = {0.0f, 0.0f, 1.0f};
    v.feature_id = id;
    v.feature_class = static_cast<std::uint8_t>(c);
    mesh_.vertices.push_back(v);
    return static_cast<std::uint32_t>(mesh_.vertices.size() - 1);
  }
  void triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    mesh_.indices.insert(mesh_.indices.end(), {a, b, c});
  }

 private:
  Mesh& mesh_;
  glm::dvec3 origin_;
};

}  // namespace

double metres_per_pixel(const Camera& camera, const panorama::Deformation& deformation,
                        const glm::dvec3& p_enu) {
  const glm::dvec3 bent = deformation.point(p_enu);
  const double distance = glm::length(bent - camera.position_enu);
  const double fov = std::clamp(camera.vertical_fov.radians().value, 1e-3, 3.0);
  const double pixel = 2.0 * std::tan(0.5 * fov) / std::max(camera.viewport.y, 1);
  return std::max(distance * pixel, 1e-3);
}

RouteOverlayStats build_route_overlay(const RouteOverlayInput& in, const RouteOverlayStyle& style,
                                      const Camera& camera,
                                      const panorama::Deformation& deformation,
                                      RouteOverlayMeshes& out) {
  RouteOverlayStats stats;
  const double ground_z = deformation.frame().ground_z_m;
  auto height = [&](const glm::dvec2& p) {
    const double z = in.ground_height ? in.ground_height(p) : ground_z;
    return std::isfinite(z) ? z : ground_z;
  };
  const glm::dvec3 cam = camera.position_enu;
  MeshWriter w(out.route, {cam.x, cam.y, ground_z});
  auto on_ground = [&](const glm::dvec2& p) {
    const double lift = style.lift_m + style.lift_per_m * glm::length(p - glm::dvec2(cam.x, cam.y));
    return glm::dvec3(p, height(p) + std::min(lift, 50.0));
  };

  const RoutePolyline* r = in.route;
  if (r != nullptr && r->pos_enu.size() >= 2 && r->length_m() > 0.0) {
    const double progress =
        std::clamp(std::isfinite(in.progress_s_m) ? in.progress_s_m : 0.0, 0.0, r->length_m());
    const double s0 = std::max(0.0, progress - style.behind_m);
    const double s1 = std::min(r->length_m(), progress + style.max_ahead_m);
    const double cuts[] = {progress, progress + style.ahead_m};
    thread_local std::vector<Sample> samples;
    resample(*r, s0, s1, std::max(style.step_m, 0.5), cuts, 2, samples);
    stats.drawn_from_s_m = s0;
    stats.drawn_to_s_m = s1;
    for (std::size_t i = 0; i + 1 < samples.size(); ++i) {
      const Sample& a = samples[i];
      const Sample& b = samples[i + 1];
      if (b.s_m <= a.s_m) continue;
      const double mid = 0.5 * (a.s_m + b.s_m);
      const bool travelled = mid < progress;
      const std::uint32_t id = travelled                        ? kRouteTravelledId
                               : mid < progress + style.ahead_m ? kRouteAheadId
                                                                : kRouteBeyondId;
      const FeatureClass c = travelled ? FeatureClass::route_travelled : FeatureClass::route;
      std::uint32_t v[4];
      int k = 0;
      for (const Sample* s : {&a, &b}) {
        const glm::dvec3 p = on_ground(s->pos);
        const double width =
            std::max(style.width_m, style.min_width_px * metres_per_pixel(camera, deformation, p));
        const glm::dvec2 side = glm::dvec2(-s->dir.y, s->dir.x) * (0.5 * width * s->miter);
        v[k++] = w.vertex(on_ground(s->pos + side), id, c);
        v[k++] = w.vertex(on_ground(s->pos - side), id, c);
      }
      w.triangle(v[0], v[1], v[3]);
      w.triangle(v[0], v[3], v[2]);
    }
    stats.ribbon_vertices = out.route.vertices.size();

    if (in.has_next_turn && in.next_turn_s_m > progress && in.next_turn_s_m < s1) {
      std::size_t seg = 0;
      const glm::dvec3 centre = on_ground(at(*r, in.next_turn_s_m, seg).pos);
      const double radius =
          std::max(style.manoeuvre_radius_m,
                   0.5 * style.manoeuvre_min_px * metres_per_pixel(camera, deformation, centre));
      constexpr int kSides = 16;
      const std::uint32_t hub = w.vertex(centre, kManoeuvreId, FeatureClass::marker);
      for (int k = 0; k <= kSides; ++k) {
        const double a = 2.0 * std::numbers::pi * k / kSides;
        const glm::dvec2 p = glm::dvec2(centre) + radius * glm::dvec2(std::cos(a), std::sin(a));
        const std::uint32_t v = w.vertex(on_ground(p), kManoeuvreId, FeatureClass::marker);
        if (k > 0) w.triangle(hub, v - 1, v);
      }
    }
  }

  MeshWriter vw(out.vehicle, {cam.x, cam.y, ground_z});
  if (in.vehicle_valid && std::isfinite(in.vehicle_enu.x) && std::isfinite(in.vehicle_enu.y) &&
      std::isfinite(in.vehicle_yaw_enu_rad)) {
    const glm::dvec3 at_vehicle = on_ground(in.vehicle_enu);
    const double length =
        std::max(style.vehicle_length_m,
                 style.vehicle_min_px * metres_per_pixel(camera, deformation, at_vehicle));
    const glm::dvec2 f(std::cos(in.vehicle_yaw_enu_rad), std::sin(in.vehicle_yaw_enu_rad));
    const glm::dvec2 l(-f.y, f.x);
    const glm::dvec2 c = in.vehicle_enu;
    // A chevron: tip ahead, two back corners, a notch at the back.
    const glm::dvec2 pts[4] = {c + 0.6 * length * f, c - 0.4 * length * f + 0.35 * length * l,
                               c - 0.2 * length * f, c - 0.4 * length * f - 0.35 * length * l};
    std::uint32_t v[4];
    for (int k = 0; k < 4; ++k)
      v[k] = vw.vertex(on_ground(pts[k]) + glm::dvec3(0.0, 0.0, style.vehicle_lift_m), kVehicleId,
                       FeatureClass::vehicle);
    vw.triangle(v[0], v[1], v[2]);
    vw.triangle(v[0], v[2], v[3]);
  }
  return stats;
}

}  // namespace berann
