// Suite "view": what the navigation view's panorama gains over plain perspective at the same
// camera, along drives on real streets, and what the view costs.
//   - gain (here): on the synthetic default city and on real cities baked from the shared
//     data (Monaco 2023; Beausoleil and Cap-d'Ail from the 2016 extract), the vehicle is
//     placed on each drive at up to 12 places (>= 100 m apart) and every camera is rendered
//     at view angles 10..80 degrees as the panorama of each shipped preset set and as plain
//     perspective (BendMode::off, the same camera and alpha). From the G-buffer: the route
//     pixels of the next 2 km (ViewMetrics::route_visible_px), the metres of that route on
//     screen and unoccluded (sampled here through the CPU twin of the bend), the sky share
//     and the landmarks -> view_gain.csv/.png;
//   - speed and the view-angle policy: bench_view_speed.cpp;
//   - the bound, what a bend alone can give at the same camera: bench_view_bound.cpp.
// Targets (issue "Navigation view"): route visible >= 2x plain perspective; sky <= 5 % in the
// degressive panorama. The suite reports; it tunes nothing.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <tuple>

#include <glm/geometric.hpp>

#include <berann/core/file_io.hpp>
#include <berann/core/stats.hpp>
#include <berann/view/navigation_view.hpp>
#include "bench_view_common.hpp"
#include "egl/egl_device.hpp"
#include "suites.hpp"

namespace berann::bench {
namespace {

constexpr double kSpeedMps = 12.0;
constexpr double kMinRouteAheadM = 400.0;  // cameras stop this far before a drive's end

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct GainPlan {
  std::vector<double> alphas_deg;
  double spacing_m = 100.0;
  std::size_t max_cameras_per_drive = 12;
  int policy_frames = 150;  // the continuous drive with the policy (view CPU time)
};

struct FrameSample {
  double alpha_deg = 0.0;
  double ahead_m = 0.0;
  double route_visible_m = 0.0;
  glm::dvec3 camera_enu{0.0};
  ViewMetrics metrics;
};

constexpr double kRouteSampleM = 5.0;

// Metres of the route ahead (the metrics' next 2 km) on screen and unoccluded: the route
// sampled every kRouteSampleM, each sample bent (the frame's CPU twin) and projected, and
// counted where the G-buffer shows the route-ahead id within a pixel of it.
double route_visible_m(const NavigationView& view, const Camera& camera, const RoutePolyline& line,
                       double from_s_m, const std::vector<std::uint32_t>& ids) {
  const int w = camera.viewport.x, h = camera.viewport.y;
  const double to_s_m = std::min(line.length_m(), from_s_m + 2000.0);
  double metres = 0.0;
  for (double s = from_s_m + 0.5 * kRouteSampleM; s < to_s_m; s += kRouteSampleM) {
    const glm::dvec2 p = line.point_at(s);
    const auto px = camera.project(view.deformation().point({p, view.ground_height_at(p)}));
    if (!px) continue;
    const int x = int(std::floor(px->x)), y = int(std::floor(px->y));
    bool seen = false;
    for (int dy = -1; dy <= 1 && !seen; ++dy)
      for (int dx = -1; dx <= 1 && !seen; ++dx) {
        const int xx = x + dx, yy = y + dy;
        seen = xx >= 0 && yy >= 0 && xx < w && yy < h &&
               ids[std::size_t(yy) * std::size_t(w) + std::size_t(xx)] == kRouteAheadId;
      }
    metres += seen ? kRouteSampleM : 0.0;
  }
  return metres;
}

Result<std::unique_ptr<NavigationView>> open_view(const ViewSuite& suite, const ViewCity& city,
                                                  const panorama::PresetSet& presets, BendMode mode,
                                                  bool relevance = false) {
  ViewOptions o;
  if (relevance) o.relevance = suite.relevance;
  o.size = {suite.context->width, suite.context->height};
  o.mode = mode;
  o.metrics = true;
  o.measure_gpu_time = true;   // glFinish: no frame still rasterising on the CPU during the next
  o.tiles.synchronous = true;  // each frame shows every tile it wants
  o.presets = presets;
  o.policy = suite.policy;
  auto view = NavigationView::create(*suite.device, o);
  if (!view) return view.error();
  if (Status s = (*view)->load_scene_pack(city.pack_dir); !s.ok()) return s.error();
  return std::move(view).value();
}

// Where the cameras of a drive stand: from 30 m to kMinRouteAheadM before its end.
std::vector<double> camera_stations(double length_m, const GainPlan& plan) {
  const double from = 30.0, to = std::max(from, length_m - kMinRouteAheadM);
  const double step =
      plan.max_cameras_per_drive > 1
          ? std::max(plan.spacing_m, (to - from) / double(plan.max_cameras_per_drive - 1))
          : 1e12;
  std::vector<double> s;
  for (double x = from; x <= to + 1e-9 && s.size() < plan.max_cameras_per_drive; x += step)
    s.push_back(x);
  return s;
}

// Every camera of every drive at every alpha, in one fixed order. Display time steps back by
// 1 s per frame, so the follow camera snaps to each pose: every camera is the settled camera
// of its pose, whatever the one before, and two views fed alike have the same cameras.
Result<std::vector<FrameSample>> sweep(NavigationView& view, const ViewCity& city,
                                       const GainPlan& plan) {
  std::vector<FrameSample> out;
  double t = 1e6;
  for (const ViewDrive& drive : city.drives) {
    if (Status s = view.set_route(drive.route); !s.ok()) return s.error();
    const RoutePolyline line = *view.route();
    const std::vector<double> stations = camera_stations(line.length_m(), plan);
    for (const double alpha : plan.alphas_deg) {
      view.set_view_angle_override(Degrees(alpha));
      for (const double s : stations) {
        view.set_pose(pose_on_route(line, s, kSpeedMps, t));
        auto stats = view.render_frame(t);
        if (!stats) return stats.error();
        t -= 1.0;
        const double seen_m =
            route_visible_m(view, stats->camera, line, s, view.read_feature_ids());
        out.push_back({stats->view_angle.value, std::min(2000.0, line.length_m() - s), seen_m,
                       stats->camera.position_enu, stats->metrics});
      }
    }
  }
  return out;
}

// A continuous drive over every drive of the city with the policy (no override), at most
// `frames` frames: the view's own CPU time per frame.
Status policy_drive(NavigationView& view, const ViewCity& city, int frames, ViewCpuSamples& out) {
  view.set_view_angle_override(std::nullopt);
  double total_m = 0.0;
  for (const ViewDrive& d : city.drives) total_m += d.length_m;
  const double step_m = std::max(2.0, total_m / std::max(frames, 1));
  double t = 2e6;
  for (const ViewDrive& drive : city.drives) {
    if (Status s = view.set_route(drive.route); !s.ok()) return s;
    const RoutePolyline line = *view.route();
    for (double s = 0.0; s <= line.length_m(); s += step_m, t += step_m / kSpeedMps) {
      view.set_pose(pose_on_route(line, s, kSpeedMps, t));
      auto stats = view.render_frame(t);
      if (!stats) return stats.error();
      out.view_cpu_ms.push_back(stats->view_cpu_ms);
    }
  }
  return ok_status();
}

// Sums over the cameras of one (city, preset set, alpha).
struct GainSums {
  std::size_t cameras = 0, route_only_panorama = 0;
  double ahead_m = 0.0, px_pano = 0.0, px_plain = 0.0, m_pano = 0.0, m_plain = 0.0;
  double sky_pano = 0.0, sky_plain = 0.0;
  double sky_pano_max = 0.0, landmarks_pano = 0.0, landmarks_plain = 0.0;
  double features_pano = 0.0, features_plain = 0.0;
  std::vector<double> ratios;  // per camera where plain perspective shows the route

  void add(const FrameSample& pano, const FrameSample& plain) {
    ++cameras;
    ahead_m += pano.ahead_m;
    const double p = double(pano.metrics.route_visible_px);
    const double q = double(plain.metrics.route_visible_px);
    px_pano += p;
    px_plain += q;
    m_pano += pano.route_visible_m;
    m_plain += plain.route_visible_m;
    if (q > 0.0) ratios.push_back(p / q);
    route_only_panorama += q == 0.0 && p > 0.0;
    sky_pano += pano.metrics.sky_share;
    sky_plain += plain.metrics.sky_share;
    sky_pano_max = std::max(sky_pano_max, pano.metrics.sky_share);
    landmarks_pano += double(pano.metrics.landmarks_visible);
    landmarks_plain += double(plain.metrics.landmarks_visible);
    features_pano += double(pano.metrics.features_visible);
    features_plain += double(plain.metrics.features_visible);
  }
  void add(const GainSums& o) {
    cameras += o.cameras;
    route_only_panorama += o.route_only_panorama;
    ahead_m += o.ahead_m;
    px_pano += o.px_pano;
    px_plain += o.px_plain;
    m_pano += o.m_pano;
    m_plain += o.m_plain;
    sky_pano += o.sky_pano;
    sky_plain += o.sky_plain;
    sky_pano_max = std::max(sky_pano_max, o.sky_pano_max);
    landmarks_pano += o.landmarks_pano;
    landmarks_plain += o.landmarks_plain;
    features_pano += o.features_pano;
    features_plain += o.features_plain;
    ratios.insert(ratios.end(), o.ratios.begin(), o.ratios.end());
  }
  double mean(double sum) const { return cameras ? sum / double(cameras) : 0.0; }
  double ratio() const { return px_plain > 0.0 ? px_pano / px_plain : 0.0; }
  double ratio_m() const { return m_plain > 0.0 ? m_pano / m_plain : 0.0; }
};

const std::vector<std::string> kGainColumns = {"city",
                                               "preset_set",
                                               "alpha_deg",
                                               "cameras",
                                               "route_ahead_m",
                                               "route_px_panorama",
                                               "route_px_plain",
                                               "route_px_ratio",
                                               "route_px_ratio_median",
                                               "route_m_panorama",
                                               "route_m_plain",
                                               "route_m_ratio",
                                               "sky_panorama",
                                               "sky_plain",
                                               "sky_panorama_max",
                                               "landmarks_panorama",
                                               "landmarks_plain",
                                               "features_panorama",
                                               "features_plain",
                                               "cameras_route_only_in_panorama"};

// The gnuplot column ($n) of a view_gain.csv column.
std::string gain_column(const std::string& name) {
  const auto it = std::find(kGainColumns.begin(), kGainColumns.end(), name);
  std::string column = std::to_string(1 + (it - kGainColumns.begin()));
  column.insert(column.begin(), '$');
  return column;
}

const char* const kCityColours[] = {"#1f77b4", "#d62728", "#2ca02c",
                                    "#9467bd", "#ff7f0e", "#000000"};

void gain_chart(const std::string& csv, const std::vector<std::string>& cities,
                const std::vector<panorama::PresetSet>& sets, const std::string& png) {
  std::string gp =
      "set terminal pngcairo size 1500,900 font 'DejaVu Sans,10'\nset termoption noenhanced\nset "
      "output '" +
      png + "'\nset datafile separator ','\nset multiplot layout 2," + std::to_string(sets.size()) +
      " title 'Panorama vs plain perspective at the same camera, along drives (route of the "
      "next 2 km visible, sky share)'\nset grid\nset xlabel 'view angle alpha (deg)'\n"
      "set xrange [5:85]\n";
  auto series = [&](const std::string& city, const std::string& set, const char* column) {
    return "'" + csv + "' every ::1 using 3:((strcol(1) eq '" + city + "' && strcol(2) eq '" + set +
           "') ? " + gain_column(column) + " : NaN)";
  };
  for (const auto& set : sets) {
    gp += "set title '" + set.name +
          ": route, panorama/plain (px solid, m dashed)'\n"
          "set ylabel 'ratio (log)'\nset logscale y\nset key top right\nplot ";
    for (std::size_t c = 0; c < cities.size(); ++c) {
      const std::string style = std::string(" lw ") + (cities[c] == "all" ? "3" : "1.5") +
                                " lc rgb '" + kCityColours[c % 6] + "'";
      gp += series(cities[c], set.name, "route_px_ratio") + " with linespoints pt 7" + style +
            " title '" + cities[c] + "', " + series(cities[c], set.name, "route_m_ratio") +
            " with linespoints pt 6 dt 2" + style + " notitle, ";
    }
    gp += "2 with lines dt 2 lw 2 lc rgb 'gray40' title 'target 2x'\nunset logscale y\n";
  }
  for (const auto& set : sets) {
    gp += "set title '" + set.name +
          ": sky (solid panorama, dashed plain)'\nset ylabel 'share of pixels'\n"
          "set yrange [0:*]\nset key top left\nplot ";
    for (std::size_t c = 0; c < cities.size(); ++c) {
      const std::string colour = kCityColours[c % 6];
      gp += series(cities[c], set.name, "sky_panorama") + " with linespoints lw 1.5 pt 7 lc rgb '" +
            colour + "' title '" + cities[c] + "', " + series(cities[c], set.name, "sky_plain") +
            " with lines dt 2 lc rgb '" + colour + "' notitle, ";
    }
    gp +=
        "0.05 with lines dt 3 lw 2 lc rgb 'gray40' title 'target 5 % (degressive)'\n"
        "set yrange [*:*]\n";
  }
  gp += "unset multiplot\n";
  run_gnuplot(gp, png);
}

int view_gain(const ViewSuite& suite, std::vector<ViewCity>& cities, const GainPlan& plan,
              std::vector<ViewCpuSamples>& cpu) {
  const BenchContext& context = *suite.context;
  // (city, set index, alpha) -> sums; the cities pooled under "all".
  std::map<std::tuple<std::string, std::size_t, double>, GainSums> sums;
  std::vector<std::string> city_names;
  std::size_t camera_mismatches = 0;
  for (ViewCity& city : cities) {
    const auto t0 = Clock::now();
    auto plain_view = open_view(suite, city, suite.preset_sets.front(), BendMode::off);
    if (!plain_view) {
      std::fprintf(stderr, "view: %s: %s\n", city.name.c_str(), plain_view.error().message.c_str());
      return 1;
    }
    city.features = (*plain_view)->scene().features.size();
    if (city.drives.empty())
      city.drives = street_drives((*plain_view)->scene(), city.box, 2, 1000.0);
    if (city.drives.empty()) {
      std::fprintf(stderr, "view: %s: no drivable named street in the box; skipped\n",
                   city.name.c_str());
      continue;
    }
    std::size_t cameras = 0;
    for (const ViewDrive& d : city.drives) {
      cameras += camera_stations(d.length_m, plan).size();
      const GeoPoint &a = d.route.points.front(), &b = d.route.points.back();
      std::printf("  %s: drive \"%s\", %.0f m, (%.5f, %.5f) -> (%.5f, %.5f)\n", city.name.c_str(),
                  d.name.c_str(), d.length_m, a.lat_deg, a.lon_deg, b.lat_deg, b.lon_deg);
    }
    auto plain = sweep(**plain_view, city, plan);
    plain_view->reset();
    if (!plain) {
      std::fprintf(stderr, "view: %s: plain: %s\n", city.name.c_str(),
                   plain.error().message.c_str());
      return 1;
    }
    city_names.push_back(city.name);
    for (std::size_t k = 0; k < suite.preset_sets.size(); ++k) {
      auto view =
          open_view(suite, city, suite.preset_sets[k], BendMode::lut, k == suite.relevance_set);
      if (!view) {
        std::fprintf(stderr, "view: %s: %s\n", city.name.c_str(), view.error().message.c_str());
        return 1;
      }
      auto pano = sweep(**view, city, plan);
      if (!pano || pano->size() != plain->size()) {
        std::fprintf(stderr, "view: %s: panorama: %s\n", city.name.c_str(),
                     pano ? "frame count differs" : pano.error().message.c_str());
        return 1;
      }
      for (std::size_t i = 0; i < pano->size(); ++i) {
        const FrameSample &p = (*pano)[i], &q = (*plain)[i];
        camera_mismatches += glm::length(p.camera_enu - q.camera_enu) > 1e-6;
        sums[{city.name, k, p.alpha_deg}].add(p, q);
      }
      if (&suite.preset_sets[k] == suite.table) {
        ViewCpuSamples samples;
        samples.city = city.name;
        samples.features = city.features;
        if (Status s = policy_drive(**view, city, plan.policy_frames, samples); !s.ok()) {
          std::fprintf(stderr, "view: %s: policy drive: %s\n", city.name.c_str(),
                       s.error().message.c_str());
          return 1;
        }
        cpu.push_back(std::move(samples));
      }
    }
    std::printf(
        "  %s: %zu features, %zu drives, %zu cameras x %zu view angles x (plain + %zu "
        "panoramas) in %.1f s\n",
        city.name.c_str(), city.features, city.drives.size(), cameras, plan.alphas_deg.size(),
        suite.preset_sets.size(), seconds_since(t0));
  }
  if (camera_mismatches)
    std::fprintf(stderr, "view: %zu panorama frames had another camera than plain\n",
                 camera_mismatches);
  if (city_names.empty()) return 1;
  if (city_names.size() > 1) {
    for (const auto& [key, s] : std::map(sums))
      sums[{"all", std::get<1>(key), std::get<2>(key)}].add(s);
    city_names.push_back("all");
  }

  CsvTable table(kGainColumns);
  auto row = [&](const std::string& city, std::size_t k, double alpha) {
    const GainSums& s = sums[{city, k, alpha}];
    table.add_row({city,
                   suite.preset_sets[k].name,
                   fmt(alpha, 0),
                   std::to_string(s.cameras),
                   fmt(s.mean(s.ahead_m), 0),
                   fmt(s.mean(s.px_pano), 0),
                   fmt(s.mean(s.px_plain), 0),
                   fmt(s.ratio()),
                   fmt(s.ratios.empty() ? 0.0 : median(s.ratios)),
                   fmt(s.mean(s.m_pano), 0),
                   fmt(s.mean(s.m_plain), 0),
                   fmt(s.ratio_m()),
                   fmt(s.mean(s.sky_pano), 4),
                   fmt(s.mean(s.sky_plain), 4),
                   fmt(s.sky_pano_max, 4),
                   fmt(s.mean(s.landmarks_pano), 2),
                   fmt(s.mean(s.landmarks_plain), 2),
                   fmt(s.mean(s.features_pano), 0),
                   fmt(s.mean(s.features_plain), 0),
                   std::to_string(s.route_only_panorama)});
  };
  // The CSV runs city, set, alpha (one chart line per city and set); the console alpha-major.
  for (const std::string& city : city_names)
    for (std::size_t k = 0; k < suite.preset_sets.size(); ++k)
      for (const double alpha : plan.alphas_deg) row(city, k, alpha);
  std::printf(
      "  panorama / plain: route pixels, route metres visible (sky share of the panorama); "
      "plain's sky:\n  %-16s %5s",
      "city", "alpha");
  for (const auto& set : suite.preset_sets) std::printf(" %29s", set.name.c_str());
  std::printf(" %7s\n", "plain");
  for (const std::string& city : city_names) {
    for (const double alpha : plan.alphas_deg) {
      std::printf("  %-16s %5.0f", city.c_str(), alpha);
      for (std::size_t k = 0; k < suite.preset_sets.size(); ++k) {
        const GainSums& s = sums[{city, k, alpha}];
        std::printf("  px x%5.2f m x%5.2f (%5.1f %%)", s.ratio(), s.ratio_m(),
                    100.0 * s.mean(s.sky_pano));
      }
      const GainSums& s = sums[{city, 0, alpha}];
      std::printf(" %5.1f %%\n", 100.0 * s.mean(s.sky_plain));
    }
  }
  // The targets, against the pooled cameras (or the one city).
  const std::string pooled = city_names.back();
  for (std::size_t k = 0; k < suite.preset_sets.size(); ++k) {
    for (const bool metres : {false, true}) {
      std::string met;
      double worst = 1e300, worst_alpha = 0.0, best = 0.0, best_alpha = 0.0;
      for (const double alpha : plan.alphas_deg) {
        const GainSums& s = sums[{pooled, k, alpha}];
        const double r = metres ? s.ratio_m() : s.ratio();
        if (r >= 2.0) met += (met.empty() ? "" : ", ") + fmt(alpha, 0);
        if (r < worst) worst = r, worst_alpha = alpha;
        if (r > best) best = r, best_alpha = alpha;
      }
      std::printf(
          "  target route >= 2x plain (%s), %s, %s: met at alpha [%s]; best x%.2f at %.0f deg, "
          "lowest x%.2f at %.0f deg\n",
          metres ? "metres visible" : "route_visible_px", suite.preset_sets[k].name.c_str(),
          pooled.c_str(), met.c_str(), best, best_alpha, worst, worst_alpha);
    }
  }
  for (std::size_t k = 0; k < suite.preset_sets.size(); ++k) {
    if (suite.preset_sets[k].name != "degressive") continue;
    std::string above;
    double worst = 0.0;
    for (const double alpha : plan.alphas_deg) {
      const GainSums& s = sums[{pooled, k, alpha}];
      worst = std::max(worst, s.sky_pano_max);
      if (s.mean(s.sky_pano) > 0.05)
        above += (above.empty() ? "" : ", ") + fmt(alpha, 0) + " (" +
                 fmt(100.0 * s.mean(s.sky_pano), 1) + " %)";
    }
    std::printf(
        "  target sky <= 5 %% in the degressive panorama (%s, mean per alpha): %s; worst single "
        "frame %.2f %%\n",
        pooled.c_str(), above.empty() ? "met at every alpha" : ("missed at alpha " + above).c_str(),
        100.0 * worst);
  }
  const std::string csv = context.out_dir + "/view_gain.csv";
  table.write(csv);
  gain_chart(csv, city_names, suite.preset_sets, context.out_dir + "/view_gain.png");
  return 0;
}

}  // namespace

int bench_view(const BenchContext& context) {
  const auto t0 = Clock::now();
  ViewSuite suite;
  suite.context = &context;
  suite.preset_sets.reserve(4);  // suite.table points into it
  for (const char* name : {"degressive", "progressive", "view_angle_table"}) {
    auto set = panorama::load_preset_set(std::string(BERANN_SOURCE_DIR "/routes/presets/") + name +
                                         ".json");
    if (!set) {
      std::fprintf(stderr, "view: %s\n", set.error().message.c_str());
      return 1;
    }
    suite.preset_sets.push_back(std::move(set).value());
  }
  auto style = load_relevance_style(BERANN_SOURCE_DIR "/routes/styles/relevance.json");
  if (!style) {
    std::fprintf(stderr, "view: %s\n", style.error().message.c_str());
    return 1;
  }
  suite.relevance = std::move(style).value();
  panorama::PresetSet with_relevance = suite.preset_sets.back();
  with_relevance.name += "+relevance";
  suite.preset_sets.push_back(std::move(with_relevance));
  suite.relevance_set = suite.preset_sets.size() - 1;
  suite.table = &suite.preset_sets[suite.relevance_set - 1];
  auto policy = load_view_policy(BERANN_SOURCE_DIR "/routes/presets/view_policy.json");
  if (!policy) {
    std::fprintf(stderr, "view: %s\n", policy.error().message.c_str());
    return 1;
  }
  suite.policy = std::move(policy).value();
  suite.work_dir = context.out_dir + "/view_work";
  std::error_code ec;
  std::filesystem::remove_all(suite.work_dir, ec);
  if (Status s = make_directories(suite.work_dir); !s.ok()) {
    std::fprintf(stderr, "view: %s\n", s.error().message.c_str());
    return 1;
  }
  auto device = create_egl_device(EglOptions{});
  if (!device) {
    std::fprintf(stderr, "view: %s\n", device.error().message.c_str());
    return 1;
  }
  suite.device = device->get();

  std::vector<ViewCity> cities;
  auto default_city = bake_default_city(suite.work_dir);
  if (!default_city) {
    std::fprintf(stderr, "view: default city: %s\n", default_city.error().message.c_str());
    return 1;
  }
  cities.push_back(*default_city);
  if (!context.quick) {
    const std::string dem = shared_data_file("dem/N43E007.hgt.zip");
    const std::string osm_2023 = shared_data_file("osm/monaco_2023-11-21.osm.pbf");
    const std::string osm_2016 = shared_data_file("osm/monaco_2016-03-05.osm.pbf");
    if (osm_2023.empty() || osm_2016.empty())
      std::printf("  real data absent (../shared/data/osm, see its README): synthetic city only\n");
    for (const auto& [osm, year] : {std::pair{osm_2023, "2023"}, std::pair{osm_2016, "2016"}}) {
      if (osm.empty()) continue;
      const auto tb = Clock::now();
      auto pack = bake_osm_pack(osm, dem, suite.work_dir + "/monaco_" + year);
      if (!pack) {
        std::fprintf(stderr, "view: %s: %s\n", osm.c_str(), pack.error().message.c_str());
        return 1;
      }
      std::printf("  baked %s%s in %.1f s\n", osm.c_str(), dem.empty() ? "" : " + DEM",
                  seconds_since(tb));
      if (std::string(year) == "2023") {
        cities.push_back({"monaco_2023", *pack, {}, GeoBox{}, 0});
      } else {
        // The French towns beside Monaco (boxes kept clear of the border).
        cities.push_back(
            {"beausoleil_2016", *pack, {}, GeoBox{43.7450, 43.7600, 7.4100, 7.4350}, 0});
        cities.push_back(
            {"cap_d_ail_2016", *pack, {}, GeoBox{43.7100, 43.7270, 7.3800, 7.4070}, 0});
      }
    }
  }

  GainPlan plan;
  if (context.quick) {
    plan.alphas_deg = {10, 30, 50, 70};
    plan.max_cameras_per_drive = 3;
    plan.spacing_m = 300.0;
    plan.policy_frames = 12;
  } else {
    plan.alphas_deg = {10, 20, 30, 40, 50, 60, 70, 80};
  }
  std::vector<ViewCpuSamples> cpu;
  int failures = view_gain(suite, cities, plan, cpu);
  failures += view_speed(suite, cities.front(), cpu);
  failures += view_policy(suite, cities.front());
  failures += view_bound(suite);
  std::filesystem::remove_all(suite.work_dir, ec);
  std::printf("  view suite: %.0f s\n", seconds_since(t0));
  return failures == 0 ? 0 : 1;
}

}  // namespace berann::bench
