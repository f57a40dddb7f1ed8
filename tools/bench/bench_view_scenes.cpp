#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <numbers>

#include <glm/geometric.hpp>

#include <berann/core/file_io.hpp>
#include <berann/geo/local_frame.hpp>
#include "bake/bake_pipeline.hpp"
#include "bake/synth/synth_city.hpp"
#include "bench_view_common.hpp"
#include "egl/egl_device.hpp"

namespace berann::bench {
namespace {

using Line = std::vector<glm::dvec2>;

constexpr double kJoinM = 3.0;            // endpoints / junction vertices this close meet
constexpr double kDirectionSpanM = 20.0;  // a line's direction at an end, over this length
constexpr double kMaxSameStreetTurnRad = 75.0 * std::numbers::pi / 180.0;
constexpr double kMaxCrossingTurnRad = 60.0 * std::numbers::pi / 180.0;
constexpr double kMinContinuationM = 80.0;  // a crossing street continued for at least this

double line_length(const Line& p) {
  double l = 0.0;
  for (std::size_t i = 1; i < p.size(); ++i) l += glm::length(p[i] - p[i - 1]);
  return l;
}

// The unit direction leaving p[from] towards increasing (step +1) or decreasing (-1) index,
// measured over kDirectionSpanM (or what there is).
glm::dvec2 direction_from(const Line& p, std::size_t from, int step) {
  std::size_t j = from;
  double l = 0.0;
  while (l < kDirectionSpanM) {
    if ((step > 0 && j + 1 >= p.size()) || (step < 0 && j == 0)) break;
    const std::size_t next = step > 0 ? j + 1 : j - 1;
    l += glm::length(p[next] - p[j]);
    j = next;
  }
  const glm::dvec2 d = p[j] - p[from];
  const double n = glm::length(d);
  return n > 0.0 ? d / n : glm::dvec2(0.0);
}

// The direction a line arrives at its last point with.
glm::dvec2 arrival_direction(const Line& p) {
  return -direction_from(p, p.size() - 1, -1);
}

double turn_rad(const glm::dvec2& a, const glm::dvec2& b) {
  return std::acos(std::clamp(glm::dot(a, b), -1.0, 1.0));
}

bool drivable(const Scene& scene, const SceneFeature& f) {
  const std::string_view kind = scene.kind(f);
  if (f.feature_class != FeatureClass::street || kind.find(":tunnel") != std::string::npos)
    return false;
  const std::string_view base = kind.substr(0, kind.find(':'));
  for (const char* k : {"motorway", "trunk", "primary", "secondary", "tertiary", "residential"})
    if (base == k) return true;
  return false;
}

struct Street {
  std::string name;
  Line points;
  double length_m = 0.0;
};

// The pieces of one name chained end to end, longest first, never turning sharper than
// kMaxSameStreetTurnRad where they meet.
std::vector<Street> chain_same_name(const std::string& name, std::vector<Line> pieces) {
  std::sort(pieces.begin(), pieces.end(),
            [](const Line& a, const Line& b) { return line_length(a) > line_length(b); });
  std::vector<bool> used(pieces.size(), false);
  std::vector<Street> out;
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    if (used[i]) continue;
    used[i] = true;
    Line line = pieces[i];
    for (int side = 0; side < 2; ++side) {
      for (bool grew = true; grew;) {
        grew = false;
        const glm::dvec2 tail = line.back(), dir = arrival_direction(line);
        std::size_t best = pieces.size();
        bool best_reversed = false;
        double best_turn = kMaxSameStreetTurnRad;
        for (std::size_t j = 0; j < pieces.size(); ++j) {
          if (used[j]) continue;
          const Line& q = pieces[j];
          for (const bool reversed : {false, true}) {
            const glm::dvec2 start = reversed ? q.back() : q.front();
            if (glm::length(start - tail) > kJoinM) continue;
            const glm::dvec2 leave =
                reversed ? direction_from(q, q.size() - 1, -1) : direction_from(q, 0, +1);
            const double t = turn_rad(dir, leave);
            if (t < best_turn) best = j, best_turn = t, best_reversed = reversed;
          }
        }
        if (best == pieces.size()) break;
        used[best] = true;
        Line q = pieces[best];
        if (best_reversed) std::reverse(q.begin(), q.end());
        line.insert(line.end(), q.begin() + 1, q.end());
        grew = true;
      }
      std::reverse(line.begin(), line.end());  // the other end; twice restores the order
    }
    out.push_back({name, line, line_length(line)});
  }
  return out;
}

// Continues `drive` at its end into the unused street that meets it (at one of that street's
// vertices) with the straightest way on; false when none does.
// `last_name` is the name of the street the drive ends on.
bool continue_into_crossing(Street& drive, std::string& last_name, std::vector<Street>& streets,
                            std::vector<bool>& used) {
  const glm::dvec2 tail = drive.points.back(), dir = arrival_direction(drive.points);
  std::size_t best = streets.size(), best_at = 0;
  int best_step = 0;
  double best_turn = kMaxCrossingTurnRad;
  for (std::size_t c = 0; c < streets.size(); ++c) {
    if (used[c]) continue;
    const Line& p = streets[c].points;
    for (std::size_t k = 0; k < p.size(); ++k) {
      if (glm::length(p[k] - tail) > kJoinM) continue;
      for (const int step : {+1, -1}) {
        const Line rest = step > 0 ? Line(p.begin() + long(k), p.end())
                                   : Line(p.rbegin() + long(p.size() - 1 - k), p.rend());
        if (line_length(rest) < kMinContinuationM) continue;
        const double t = turn_rad(dir, direction_from(p, k, step));
        if (t < best_turn) best = c, best_at = k, best_step = step, best_turn = t;
      }
    }
  }
  if (best == streets.size()) return false;
  used[best] = true;
  const Line& p = streets[best].points;
  const Line rest = best_step > 0 ? Line(p.begin() + long(best_at), p.end())
                                  : Line(p.rbegin() + long(p.size() - 1 - best_at), p.rend());
  drive.points.insert(drive.points.end(), rest.begin() + 1, rest.end());
  if (streets[best].name != last_name) drive.name += " / " + streets[best].name;
  last_name = streets[best].name;
  drive.length_m = line_length(drive.points);
  return true;
}

// `in` with what every bench bake shares: the shipped presets, out_dir; no glyph atlas unless
// `glyphs` (the street labels' polylines are written either way).
bake::BakeInputs bake_inputs(const std::string& out_dir, bake::BakeInputs in, bool glyphs) {
  in.no_labels = !glyphs;
  in.preset_paths = bake::shipped_preset_paths(BERANN_SOURCE_DIR);
  in.out_dir = out_dir;
  return in;
}

}  // namespace

std::string shared_data_file(const std::string& relative) {
  const char* env = std::getenv("BERANN_SHARED_DATA");
  const std::string path = std::string(env ? env : BERANN_BENCH_SHARED_DATA) + "/" + relative;
  return std::filesystem::exists(path) ? path : std::string();
}

Result<ViewCity> bake_default_city(const std::string& work_dir, bool glyphs) {
  auto files = bake::write_synth_city(work_dir + "/default_src");
  if (!files) return files.error();
  const bake::BakeInputs in =
      bake_inputs(work_dir + "/default_pack", bake::synth_city_bake_inputs(*files), glyphs);
  auto baked = bake::bake(in);
  if (!baked) return baked.error();
  auto route = load_route(files->route_path);
  if (!route) return route.error();
  ViewCity city;
  city.name = "default";
  city.pack_dir = in.out_dir;
  const double length = to_enu_polyline(*route, LocalFrame(baked->origin)).length_m();
  city.drives.push_back({"the default route", std::move(route).value(), length});
  return city;
}

Result<FrameLoopSetup> frame_loop_setup(const std::string& work_dir, bool labels) {
  std::error_code ec;
  std::filesystem::remove_all(work_dir, ec);
  if (Status s = make_directories(work_dir); !s.ok()) return s.error();
  FrameLoopSetup out;
  auto device = create_egl_device(EglOptions{});
  if (!device) return device.error();
  out.device = std::move(device).value();
  auto city = bake_default_city(work_dir, labels);
  if (!city) return Error{"default city: " + city.error().message};
  out.city = std::move(city).value();
  auto presets =
      panorama::load_preset_set(BERANN_SOURCE_DIR "/routes/presets/view_angle_table.json");
  if (!presets) return presets.error();
  auto policy = load_view_policy(BERANN_SOURCE_DIR "/routes/presets/view_policy.json");
  if (!policy) return policy.error();
  auto style = load_relevance_style(BERANN_SOURCE_DIR "/routes/styles/relevance.json");
  if (!style) return style.error();
  out.options.presets = std::move(presets).value();
  out.options.policy = std::move(policy).value();
  out.options.relevance = std::move(style).value();
  if (labels) {
    auto label_style = load_label_style(BERANN_SOURCE_DIR "/routes/styles/labels.json");
    if (!label_style) return label_style.error();
    out.options.labels = std::move(label_style).value();
  }
  return out;
}

Result<std::string> bake_osm_pack(const std::string& osm_path, const std::string& dem_path,
                                  const std::string& out_dir, bool glyphs) {
  bake::BakeInputs in = bake_inputs(out_dir, {}, glyphs);
  in.osm_path = osm_path;
  in.dem_path = dem_path;
  auto baked = bake::bake(in);
  if (!baked) return baked.error();
  return out_dir;
}

std::vector<ViewDrive> street_drives(const Scene& scene, const GeoBox& box, std::size_t count,
                                     double min_length_m) {
  const LocalFrame frame(scene.origin);
  auto inside = [&](const glm::dvec2& p) {
    const GeoPoint g = frame.to_geo({p.x, p.y, 0.0});
    return g.lat_deg >= box.lat_min && g.lat_deg <= box.lat_max && g.lon_deg >= box.lon_min &&
           g.lon_deg <= box.lon_max;
  };
  std::map<std::string, std::vector<Line>> by_name;
  for (const SceneLabel& l : scene.labels) {
    if (l.polyline_enu.size() < 2 || l.text.empty() || l.feature_id >= scene.features.size() ||
        !drivable(scene, scene.features[l.feature_id]))
      continue;
    if (std::all_of(l.polyline_enu.begin(), l.polyline_enu.end(), inside))
      by_name[l.text].push_back(l.polyline_enu);
  }
  std::vector<Street> streets;
  for (auto& [name, pieces] : by_name)
    for (Street& s : chain_same_name(name, std::move(pieces))) streets.push_back(std::move(s));
  std::sort(streets.begin(), streets.end(), [](const Street& a, const Street& b) {
    return a.length_m != b.length_m ? a.length_m > b.length_m : a.name < b.name;
  });

  std::vector<bool> used(streets.size(), false);
  std::vector<ViewDrive> drives;
  std::vector<std::string> driven;  // one drive per street name (not both carriageways)
  for (std::size_t i = 0; i < streets.size() && drives.size() < count; ++i) {
    if (used[i] || std::find(driven.begin(), driven.end(), streets[i].name) != driven.end())
      continue;
    used[i] = true;
    driven.push_back(streets[i].name);
    Street drive = streets[i];
    for (int side = 0; side < 2 && drive.length_m < min_length_m; ++side) {
      std::string last_name = streets[i].name;
      while (drive.length_m < min_length_m &&
             continue_into_crossing(drive, last_name, streets, used)) {
      }
      std::reverse(drive.points.begin(), drive.points.end());  // now extend the other end
    }
    if (drive.length_m < 0.3 * min_length_m) continue;
    ViewDrive d;
    d.name = drive.name;
    d.route.name = drive.name;
    d.length_m = drive.length_m;
    for (const glm::dvec2& p : drive.points) d.route.points.push_back(frame.to_geo({p, 0.0}));
    drives.push_back(std::move(d));
  }
  return drives;
}

PoseEstimate pose_on_route(const RoutePolyline& line, double s_m, double speed_mps, double t_s) {
  PoseEstimate pose;
  const double s = std::clamp(s_m, 0.0, line.length_m());
  const glm::dvec2 p = line.point_at(s);
  const glm::dvec2 d = line.point_at(s + 10.0) - line.point_at(s - 10.0);
  pose.t_s = t_s;
  pose.status = PoseStatus::tracking;
  pose.pos_enu = p;
  pose.yaw_enu_rad = std::atan2(d.y, d.x);
  pose.speed_mps = speed_mps;
  pose.route.matched = true;
  pose.route.s_m = s;
  pose.route.remaining_m = line.length_m() - s;
  pose.route.pos_enu = p;
  pose.route.yaw_enu_rad = pose.yaw_enu_rad;
  return pose;
}

}  // namespace berann::bench
