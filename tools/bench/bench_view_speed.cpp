// The view suite's cost and policy parts:
//   - view_speed: (a) the full view (route, marker; metrics off, and on) against the bare
//     renderer drawing the same meshes from the same camera without overlays, on the default
//     city at the suite's frame size, interleaved frame by frame in rotating order (wall time
//     per call, with glFinish; the triangles and draw calls each drew); (b) the view's own CPU time
//     per frame (camera, policy, overlay: ViewFrameStats::view_cpu_ms) per city, from the gain
//     part's policy drives;
//   - view_policy: the default drive, synthesised as berann-sim does for tools/demo.sh (5 Hz
//     GNSS, a 20 s outage at 60 s, CAN at 50 Hz), replayed through DriveReplay and the view
//     with the shipped policy: alpha, mode, speed and the next turn over time.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include <glm/geometric.hpp>

#include <berann/core/elapsed.hpp>
#include <berann/core/stats.hpp>
#include <berann/pose/drive_replay.hpp>
#include <berann/render/renderer.hpp>
#include <berann/scene/scene_pack.hpp>
#include <berann/view/navigation_view.hpp>
#include <berann/view/tile_choice.hpp>
#include "bench_view_common.hpp"
#include "sim/drive_synth.hpp"

namespace berann::bench {
namespace {

using Clock = SteadyClock;

constexpr double kSpeedMps = 12.0;
constexpr double kSpeedAlphaDeg = 25.0;  // as the render suite
constexpr double kTargetFrameRatio = 1.10;
constexpr double kTargetViewCpuMs = 1.0;

Result<std::unique_ptr<NavigationView>> speed_view(const ViewSuite& suite, const ViewCity& city,
                                                   glm::ivec2 size, bool metrics) {
  ViewOptions o;
  o.size = size;
  o.mode = BendMode::lut;
  o.measure_gpu_time = true;
  o.metrics = metrics;
  o.tiles.synchronous = true;  // the frame's cost with every tile it wants
  o.presets = *suite.table;
  o.policy = suite.policy;
  auto view = NavigationView::create(*suite.device, o);
  if (!view) return view.error();
  if (Status s = (*view)->load_scene_pack(city.pack_dir); !s.ok()) return s.error();
  if (Status s = (*view)->set_route(city.drives.front().route); !s.ok()) return s.error();
  (*view)->set_view_angle_override(Degrees(kSpeedAlphaDeg));
  return std::move(view).value();
}

struct Timing {
  const char* name;
  std::vector<double> wall_ms, cpu_ms, gpu_ms, view_cpu_ms, triangles, draws;
};

}  // namespace

int view_speed(const ViewSuite& suite, const ViewCity& city,
               const std::vector<ViewCpuSamples>& cpu) {
  const BenchContext& context = *suite.context;
  const glm::ivec2 size{context.width, context.height};
  auto view = speed_view(suite, city, size, false);
  auto view_metrics = speed_view(suite, city, size, true);
  LoadReport report;
  auto scene = load_scene_pack(city.pack_dir, report);
  RendererOptions ro;
  ro.size = size;
  ro.measure_gpu_time = true;
  auto bare = Renderer::create(ro);
  if (!view || !view_metrics || !scene || !bare) {
    const Error& e = !view           ? view.error()
                     : !view_metrics ? view_metrics.error()
                     : !scene        ? scene.error()
                                     : bare.error();
    std::fprintf(stderr, "view: speed: %s\n", e.message.c_str());
    return 1;
  }
  // The bare frame: the same meshes (the base layer — per cell its fine tile or, far ahead,
  // its far ground, as the view chooses them — and G0), the same reference plane, the
  // renderer building its own bend.
  const TileCells cells(*scene);
  std::vector<std::size_t> slot_of(scene->tiles.size(), SIZE_MAX);
  for (std::size_t i = 0; i < scene->tiles.size(); ++i) {
    const SceneTile& tile = scene->tiles[i];
    if (tile.loaded && (is_base_layer(tile.layer) || tile.layer == "G0"))
      slot_of[i] = (*bare)->upload(tile.mesh);
  }
  std::vector<std::uint8_t> bare_enabled;
  auto choose_bases = [&](const Camera& camera, glm::dvec2 car) {
    bare_enabled.assign((*bare)->mesh_count(), 1);
    TileView tv;
    tv.camera = camera;
    for (const TileCell& cell : cells.cells()) {
      if (cell.base < 0 || cell.far_base < 0) continue;
      const bool near =
          ground_distance_m(car, cell.bounds_enu) <= TileChoiceOptions{}.near_radius_m;
      const bool far =
          far_ground_wanted(tile_reach(cell.bounds_enu, tv), near, cells.far_base_from_m());
      const std::size_t off = slot_of[std::size_t(far ? cell.base : cell.far_base)];
      if (off != SIZE_MAX) bare_enabled[off] = 0;
    }
  };
  const double ground_z_m = std::clamp(scene->bounds_enu.min.z, -500.0, 500.0);
  const panorama::PanoramaConfig config =
      panorama::interpolate(*suite.table, Degrees(kSpeedAlphaDeg));
  const RoutePolyline line = *(*view)->route();

  // A continuous drive at 12 m/s, 10 frames a second, from 50 m along the route. Pass 0
  // warms up and records the cameras; pass 1 is measured, the three interleaved in rotating
  // order. Each pass starts back in time, so the follow camera snaps alike.
  const int frames = context.quick ? 12 : 120;
  auto pose_at = [&](int i) {
    return pose_on_route(line, 50.0 + kSpeedMps * 0.1 * i, kSpeedMps, 0.1 * i);
  };
  std::vector<Camera> cameras;
  for (int i = 0; i < frames; ++i) {
    (*view)->set_pose(pose_at(i));
    (*view_metrics)->set_pose(pose_at(i));
    auto a = (*view)->render_frame(0.1 * i);
    auto b = (*view_metrics)->render_frame(0.1 * i);
    if (!a || !b) {
      std::fprintf(stderr, "view: speed: %s\n", (!a ? a.error() : b.error()).message.c_str());
      return 1;
    }
    cameras.push_back(a->camera);
  }
  Timing bare_t{"bare renderer", {}, {}, {}, {}, {}, {}},
      view_t{"view (metrics off)", {}, {}, {}, {}, {}, {}},
      metrics_t{"view (metrics on)", {}, {}, {}, {}, {}, {}};
  std::size_t camera_mismatches = 0;
  auto run_view = [&](NavigationView& v, Timing& out, int i) -> bool {
    v.set_pose(pose_at(i));
    const auto t0 = Clock::now();
    auto s = v.render_frame(0.1 * i);
    const double wall = ms_since(t0);
    if (!s) return std::fprintf(stderr, "view: speed: %s\n", s.error().message.c_str()), false;
    camera_mismatches += glm::length(s->camera.position_enu - cameras[i].position_enu) > 1e-6;
    out.wall_ms.push_back(wall);
    out.cpu_ms.push_back(s->view_cpu_ms + s->render.cpu_ms);
    out.gpu_ms.push_back(s->render.gpu_ms);
    out.view_cpu_ms.push_back(s->view_cpu_ms);
    out.triangles.push_back(double(s->render.triangles_drawn));
    out.draws.push_back(double(s->render.meshes_drawn));
    return true;
  };
  auto run_bare = [&](int i) -> bool {
    FrameParams fp;
    fp.camera = cameras[i];
    fp.config = config;
    fp.mode = BendMode::lut;
    fp.ground_z_m = ground_z_m;
    choose_bases(cameras[i], pose_at(i).pos_enu);
    fp.enabled = bare_enabled;
    const auto t0 = Clock::now();
    auto s = (*bare)->draw(fp);
    const double wall = ms_since(t0);
    if (!s) return std::fprintf(stderr, "view: speed: %s\n", s.error().message.c_str()), false;
    bare_t.wall_ms.push_back(wall);
    bare_t.cpu_ms.push_back(s->cpu_ms);
    bare_t.gpu_ms.push_back(s->gpu_ms);
    bare_t.triangles.push_back(double(s->triangles_drawn));
    bare_t.draws.push_back(double(s->meshes_drawn));
    return true;
  };
  for (int i = 0; i < frames; ++i) {
    for (int k = 0; k < 3; ++k) {
      const int which = (i + k) % 3;
      const bool ok = which == 0   ? run_bare(i)
                      : which == 1 ? run_view(**view, view_t, i)
                                   : run_view(**view_metrics, metrics_t, i);
      if (!ok) return 1;
    }
  }
  if (camera_mismatches)
    std::fprintf(stderr, "view: speed: %zu measured frames had another camera\n",
                 camera_mismatches);

  CsvTable table({"part", "measure", "scene", "features", "size", "frames", "median_ms", "p99_ms",
                  "max_ms", "cpu_median_ms", "gpu_median_ms", "view_cpu_median_ms", "ratio_median",
                  "ratio_p99", "frames_over_target", "target", "triangles_median", "draws_median"});
  const std::string size_text = std::to_string(size.x) + "x" + std::to_string(size.y);
  const double bare_median = median(bare_t.wall_ms), bare_p99 = percentile(bare_t.wall_ms, 99.0);
  std::printf("  (a) frame time on %s, %s, alpha %.0f deg (%s), %d frames interleaved:\n",
              city.name.c_str(), size_text.c_str(), kSpeedAlphaDeg, suite.table->name.c_str(),
              frames);
  for (const Timing* t : {&bare_t, &view_t, &metrics_t}) {
    const double med = median(t->wall_ms), p99 = percentile(t->wall_ms, 99.0);
    const bool is_bare = t == &bare_t;
    table.add_row({"a", t->name, city.name, std::to_string(scene->features.size()), size_text,
                   std::to_string(t->wall_ms.size()), fmt(med), fmt(p99),
                   fmt(percentile(t->wall_ms, 100.0)), fmt(median(t->cpu_ms)),
                   fmt(median(t->gpu_ms)), is_bare ? "" : fmt(median(t->view_cpu_ms), 4),
                   fmt(med / bare_median), fmt(p99 / bare_p99), "",
                   t == &view_t ? "<= 1.10x median" : "", fmt(median(t->triangles), 0),
                   fmt(median(t->draws), 0)});
    std::printf(
        "    %-20s median %7.2f ms  p99 %7.2f ms  (cpu %6.2f, gpu %6.2f; %.0f triangles in %.0f "
        "draws)  x%.3f median, x%.3f p99 of bare%s\n",
        t->name, med, p99, median(t->cpu_ms), median(t->gpu_ms), median(t->triangles),
        median(t->draws), med / bare_median, p99 / bare_p99,
        t == &view_t
            ? (med / bare_median <= kTargetFrameRatio ? "  [target met]" : "  [target missed]")
            : "");
  }
  std::printf(
      "  (b) the view's own CPU per frame (view_cpu_ms: camera, policy, overlay), policy "
      "drives:\n");
  for (const ViewCpuSamples& c : cpu) {
    const double med = median(c.view_cpu_ms), p99 = percentile(c.view_cpu_ms, 99.0);
    const double max = percentile(c.view_cpu_ms, 100.0);
    const auto over = std::count_if(c.view_cpu_ms.begin(), c.view_cpu_ms.end(),
                                    [](double ms) { return ms > kTargetViewCpuMs; });
    table.add_row({"b", "view_cpu_ms", c.city, std::to_string(c.features), size_text,
                   std::to_string(c.view_cpu_ms.size()), fmt(med, 4), fmt(p99, 4), fmt(max, 4), "",
                   "", fmt(med, 4), "", "", std::to_string(over), "<= 1 ms", "", ""});
    std::printf(
        "    %-16s %6zu features: median %.3f ms, p99 %.3f ms, max %.3f ms; %ld of %zu "
        "frames over 1 ms%s\n",
        c.city.c_str(), c.features, med, p99, max, long(over), c.view_cpu_ms.size(),
        p99 <= kTargetViewCpuMs ? "  [p99 <= 1 ms]" : "  [p99 > 1 ms]");
  }
  const std::string csv = context.out_dir + "/view_speed.csv";
  table.write(csv);
  const std::size_t cpu_rows = cpu.size();
  double max_p99 = 0.0;
  for (const ViewCpuSamples& c : cpu) max_p99 = std::max(max_p99, percentile(c.view_cpu_ms, 99.0));
  std::string gp =
      "set terminal pngcairo size 1400,650 font 'DejaVu Sans,10'\nset termoption noenhanced\nset "
      "output '" +
      context.out_dir +
      "/view_speed.png'\nset datafile separator ','\nset multiplot layout 1,2\n"
      "set style data histograms\nset style histogram clustered gap 1\nset style fill solid 0.8\n"
      "set boxwidth 0.9\nset grid ytics\nset key top left\nset yrange [0:*]\n"
      "set title '(a) frame time, " +
      city.name + " " + size_text +
      " (wall per call, glFinish; label: median vs bare)'\nset ylabel 'ms'\n"
      "plot '" +
      csv +
      "' every ::1::3 using 7:xticlabels(2) lc rgb '#4a7fb5' title 'median', '' every ::1::3 "
      "using 8 lc rgb '#a0c0e0' title 'p99', '' every ::1::3 using ($0-0.2):7:(sprintf('x%.3f', "
      "$13)) with labels offset 0,1 notitle\n"
      "set title '(b) view CPU per frame (camera, policy, overlay)'\nset ylabel 'ms'\n"
      "set yrange [0:" +
      fmt(std::max(1.2, 1.15 * max_p99), 2) + "]\n";
  if (cpu_rows > 0)
    gp += "plot '" + csv +
          "' every ::4 using 7:xticlabels(3) lc rgb '#4a7fb5' title 'median', "
          "'' every ::4 using 8 lc rgb '#a0c0e0' title 'p99', 1.0 with lines dt 2 lw 2 lc rgb "
          "'#c03030' title 'target 1 ms'\n";
  gp += "unset multiplot\n";
  run_gnuplot(gp, context.out_dir + "/view_speed.png");
  return 0;
}

int view_policy(const ViewSuite& suite, const ViewCity& city) {
  const BenchContext& context = *suite.context;
  const Route& route = city.drives.front().route;
  sim::SimConfig config;  // as tools/demo.sh: berann-sim --seed 1 --gnss-hz 5 --outage 60:20
  config.seed = 1;
  config.gnss_rate_hz = 5.0;
  config.outages = {{60.0, 20.0}};
  auto drive = sim::synthesize_drive(route, config);
  const std::string dir = suite.work_dir + "/default_drive";
  if (!drive) {
    std::fprintf(stderr, "view: policy: %s\n", drive.error().message.c_str());
    return 1;
  }
  if (Status s = sim::write_drive_folder(*drive, dir); !s.ok()) {
    std::fprintf(stderr, "view: policy: %s\n", s.error().message.c_str());
    return 1;
  }
  ViewOptions o;
  o.size = {640, 360};  // alpha does not depend on the frame size
  o.metrics = false;
  o.tiles.synchronous = true;
  o.presets = *suite.table;
  o.policy = suite.policy;
  auto view = NavigationView::create(*suite.device, o);
  if (!view) {
    std::fprintf(stderr, "view: policy: %s\n", view.error().message.c_str());
    return 1;
  }
  if (Status s = (*view)->load_scene_pack(city.pack_dir);
      !s.ok() || !(*view)->set_route(route).ok()) {
    std::fprintf(stderr, "view: policy: cannot load %s with its route\n", city.pack_dir.c_str());
    return 1;
  }
  DriveReplayOptions ro;
  ro.session.origin = (*view)->origin();
  auto replay = DriveReplay::open(dir, ro);
  if (!replay) {
    std::fprintf(stderr, "view: policy: %s\n", replay.error().message.c_str());
    return 1;
  }
  const double fps = context.quick ? 1.0 : 4.0;
  const double duration_s = replay->end_time_s() - replay->start_time_s();
  const double until_s = context.quick ? std::min(90.0, duration_s) : duration_s;
  CsvTable table({"t_s", "view_angle_deg", "view_mode", "pose", "speed_mps", "truth_speed_mps",
                  "route_s_m", "next_turn_m", "gnss_outage"});
  double alpha_min = 1e9, alpha_max = -1e9;
  for (int i = 0;; ++i) {
    const double rel = i / fps;
    if (rel > until_s) break;
    const double t = replay->start_time_s() + rel;
    const bool more = replay->step_until(t);
    const PoseEstimate& pose = replay->pose();
    (*view)->set_pose(pose);
    auto stats = (*view)->render_frame(t);
    if (!stats) {
      std::fprintf(stderr, "view: policy: %s\n", stats.error().message.c_str());
      return 1;
    }
    const auto truth = replay->truth_at(t);
    const bool turn = pose.route.matched && pose.route.has_next_turn;
    table.add_row({fmt(rel, 2), fmt(stats->view_angle.value, 2), to_string(stats->view_mode),
                   std::string(stats->pose_status), fmt(stats->speed_mps, 2),
                   truth ? fmt(truth->speed_mps, 2) : "", fmt(pose.route.s_m, 1),
                   turn ? fmt(pose.route.next_turn_m, 1) : "",
                   truth && truth->in_outage ? "1" : "0"});
    alpha_min = std::min(alpha_min, stats->view_angle.value);
    alpha_max = std::max(alpha_max, stats->view_angle.value);
    if (!more) break;
  }
  std::printf(
      "  (c) policy over the default drive (%.0f m, %.0f s): %zu frames at %.0f Hz, alpha "
      "%.1f..%.1f deg\n",
      drive->length_m, duration_s, table.rows().size(), fps, alpha_min, alpha_max);
  const std::string csv = context.out_dir + "/view_policy.csv";
  table.write(csv);
  const auto& p = suite.policy.automatic;
  const bool any_turn = std::any_of(table.rows().begin(), table.rows().end(),
                                    [](const auto& r) { return !r[7].empty(); });
  std::string gp =
      "set terminal pngcairo size 1300,800 font 'DejaVu Sans,10'\nset termoption noenhanced\n"
      "set output '" +
      context.out_dir +
      "/view_policy.png'\nset datafile separator ','\n"
      "set multiplot layout 2,1 title 'View-angle policy (" +
      suite.policy.name +
      ") over the default drive: berann-sim, 5 Hz GNSS, 20 s outage at 60 s, CAN 50 Hz'\n"
      "set grid\nset autoscale xfix\nset xlabel 'drive time (s)'\nset key top right\n"
      "set ylabel 'view angle alpha (deg)'\nset yrange [0:90]\nplot '" +
      csv + "' every ::1 using 1:2 with lines lw 2 lc rgb '#1f77b4' title 'alpha', " +
      fmt(p.open_road.value, 0) + " with lines dt 2 lc rgb '#2ca02c' title 'open_road_deg', " +
      fmt(p.slow.value, 0) + " with lines dt 2 lc rgb '#ff7f0e' title 'slow_deg', " +
      fmt(p.turn.value, 0) + " with lines dt 2 lc rgb '#9467bd' title 'turn_deg', '" + csv +
      "' every ::1 using 1:($9 > 0 ? 85 : NaN) with points pt 5 ps 0.4 lc rgb 'gray50' title "
      "'GNSS outage'\n"
      "set key bottom right\nset ylabel 'speed (m/s)'\nset yrange [0:*]\nset title '" +
      std::string(any_turn ? "policy inputs: speed and the next turn"
                           : "policy inputs: speed (no turn over 30 deg on this route)") +
      "'\n" + (any_turn ? "set y2label 'next turn (m)'\nset y2tics\nset ytics nomirror\n" : "") +
      "plot '" + csv +
      "' every ::1 using 1:5 with lines lw 2 lc rgb '#d62728' title 'speed (displayed pose)', '" +
      csv + "' every ::1 using 1:6 with lines dt 2 lc rgb '#ff9896' title 'speed (truth)', " +
      fmt(p.slow_speed_mps, 1) + " with lines dt 3 lc rgb '#ff7f0e' title 'slow_speed_mps', " +
      fmt(p.open_road_speed_mps, 1) +
      " with lines dt 3 lc rgb '#2ca02c' title 'open_road_speed_mps'" +
      (any_turn ? ", '" + csv +
                      "' every ::1 using 1:8 axes x1y2 with lines lc rgb '#9467bd' title "
                      "'next turn'"
                : std::string()) +
      "\nunset multiplot\n";
  run_gnuplot(gp, context.out_dir + "/view_policy.png");
  return 0;
}

}  // namespace berann::bench
