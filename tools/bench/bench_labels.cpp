// berann-bench labels: the street labels' and adaptive landmarks' share of the cartographic
// panorama.
//   (a) placement accuracy against cost: Monaco 2016's 1,243 street labels (the synthetic
//       default city with --quick or without ../shared/data) placed along drives on its named
//       streets, the bent polyline densified every 2..32 m: the thread CPU time of a frame's
//       placement (culling, projection, anchors, collisions, quads) against the placement
//       error, the distance (px at 1280x720) of each placed glyph's centre from the exactly bent
//       street centreline (bent every metre) -> label_placement.csv/.png;
//   (b) the frame: the view with labels and landmarks against the same view without them on
//       the default city, interleaved frame by frame (wall time per call, glFinish)
//       -> label_overhead.csv.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include <time.h>

#include <glm/geometric.hpp>

#include <berann/core/elapsed.hpp>
#include <berann/core/file_io.hpp>
#include <berann/core/polyline.hpp>
#include <berann/core/stats.hpp>
#include <berann/view/navigation_view.hpp>
#include <berann/view/street_labels.hpp>
#include "bench_view_common.hpp"
#include "egl/egl_device.hpp"
#include "suites.hpp"

namespace berann::bench {
namespace {

using Clock = SteadyClock;

constexpr double kAlphaDeg = 25.0;
constexpr double kSpeedMps = 12.0;
constexpr double kTargetPlacementMs = 1.0;
constexpr double kExactStepM = 1.0;

// The calling thread's CPU time (ms): the placement's own cost, not the machine's load.
double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * double(ts.tv_sec) + 1e-6 * double(ts.tv_nsec);
}

Result<std::unique_ptr<NavigationView>> make_view(GpuDevice& device, const std::string& pack,
                                                  glm::ivec2 size,
                                                  const std::optional<LabelStyle>& labels) {
  ViewOptions o;
  o.tiles.synchronous = true;  // a still per place: every tile it wants is drawn
  o.size = size;
  o.metrics = false;
  o.measure_gpu_time = true;
  auto presets = panorama::load_preset_set(std::string(BERANN_SOURCE_DIR) +
                                           "/routes/presets/view_angle_table.json");
  if (!presets) return presets.error();
  o.presets = *presets;
  o.labels = labels;
  auto view = NavigationView::create(device, o);
  if (!view) return view.error();
  if (Status s = (*view)->load_scene_pack(pack); !s.ok()) return s.error();
  (*view)->set_view_angle_override(Degrees(kAlphaDeg));
  return std::move(view).value();
}

struct Variant {
  double densify_m;
  StreetLabeler labeler;
  std::vector<double> ms, error_px;
  std::size_t placed = 0, candidates = 0, frames = 0;
};

int placement(const BenchContext& context, GpuDevice& device, const std::string& city,
              const std::string& pack, CsvTable& table) {
  // Cameras from the view (drawn small: only the camera and the bend are used), labels placed
  // for the full frame size.
  auto view = make_view(device, pack, {320, 180}, std::nullopt);
  if (!view) return std::fprintf(stderr, "labels: %s\n", view.error().message.c_str()), 1;
  NavigationView& v = **view;
  const Scene& scene = v.scene();
  const auto height = [&v](const glm::dvec2& p) { return v.ground_height_at(p); };
  std::vector<Variant> variants;
  for (const double d : {2.0, 4.0, 8.0, 16.0, 32.0}) {
    StreetLabelStyle style;
    style.densify_m = d;
    variants.push_back({d, StreetLabeler(style), {}, {}, 0, 0, 0});
    variants.back().labeler.set_scene(scene, height);
  }
  const std::vector<ViewDrive> drives =
      street_drives(scene, GeoBox{}, context.quick ? 1 : 3, context.quick ? 400.0 : 800.0);
  if (drives.empty()) return std::fprintf(stderr, "labels: %s has no drive\n", city.c_str()), 1;
  const LocalFrame frame(*v.origin());
  StreetLabelFrame out;
  const double step_m = 40.0;
  for (const ViewDrive& drive : drives) {
    const RoutePolyline line = to_enu_polyline(drive.route, frame);
    for (Variant& var : variants) var.labeler.reset_history();
    for (double s = 20.0; s < line.length_m(); s += step_m) {
      v.set_pose(pose_on_route(line, s, kSpeedMps, s / kSpeedMps));
      auto stats = v.render_frame(s / kSpeedMps);
      if (!stats) return std::fprintf(stderr, "labels: %s\n", stats.error().message.c_str()), 1;
      Camera cam = stats->camera;
      cam.viewport = {context.width, context.height};
      for (Variant& var : variants) {
        const double t0 = thread_cpu_ms();
        var.labeler.place(cam, v.deformation(), {}, out);
        var.ms.push_back(thread_cpu_ms() - t0);
        ++var.frames;
        var.candidates += out.candidates;
        for (const PlacedLabel& l : out.labels) {
          if (!l.placed) continue;
          ++var.placed;
          std::vector<glm::dvec2> exact;
          const std::vector<glm::dvec2>& src = scene.labels[l.label].polyline_enu;
          for (std::size_t i = 0; i + 1 < src.size(); ++i) {
            const int n =
                std::max(1, int(std::ceil(glm::length(src[i + 1] - src[i]) / kExactStepM)));
            for (int k = 0; k <= n; ++k) {
              const glm::dvec2 p = glm::mix(src[i], src[i + 1], double(k) / n);
              if (auto px = cam.project(v.deformation().point({p, height(p)})))
                exact.push_back(*px);
            }
          }
          for (std::size_t g = l.first_glyph; g < l.first_glyph + l.glyph_count; ++g)
            var.error_px.push_back(
                distance_to_polyline(exact, glm::dvec2(out.glyphs[g].centre_px)));
        }
      }
    }
  }
  std::printf("  (a) %s: %zu labels, %zu drives, alpha %.0f deg, %dx%d:\n", city.c_str(),
              scene.labels.size(), drives.size(), kAlphaDeg, context.width, context.height);
  for (const Variant& var : variants) {
    const double med = median(var.ms), p99 = percentile(var.ms, 99.0);
    table.add_row({city, std::to_string(scene.labels.size()), fmt(var.densify_m, 0),
                   std::to_string(var.frames), fmt(med, 4), fmt(p99, 4),
                   fmt(percentile(var.ms, 100.0), 4), fmt(median(var.error_px), 4),
                   fmt(percentile(var.error_px, 99.0), 4), fmt(percentile(var.error_px, 100.0), 4),
                   fmt(double(var.placed) / std::max<std::size_t>(1, var.frames), 1),
                   fmt(double(var.candidates) / std::max<std::size_t>(1, var.frames), 1)});
    std::printf(
        "    densify %4.0f m: placement median %.3f ms, p99 %.3f ms; error median %.3f px, "
        "p99 %.3f px, max %.3f px; %.1f placed of %.1f candidates a frame%s\n",
        var.densify_m, med, p99, median(var.error_px), percentile(var.error_px, 99.0),
        percentile(var.error_px, 100.0), double(var.placed) / std::max<std::size_t>(1, var.frames),
        double(var.candidates) / std::max<std::size_t>(1, var.frames),
        p99 <= kTargetPlacementMs ? "  [p99 <= 1 ms]" : "  [p99 > 1 ms]");
  }
  return 0;
}

int overhead(const BenchContext& context, GpuDevice& device, const ViewCity& city) {
  const glm::ivec2 size{context.width, context.height};
  auto style = load_label_style(std::string(BERANN_SOURCE_DIR) + "/routes/styles/labels.json");
  if (!style) return std::fprintf(stderr, "labels: %s\n", style.error().message.c_str()), 1;
  auto bare = make_view(device, city.pack_dir, size, std::nullopt);
  auto labelled = make_view(device, city.pack_dir, size, *style);
  if (!bare || !labelled) {
    std::fprintf(stderr, "labels: %s\n", (!bare ? bare.error() : labelled.error()).message.c_str());
    return 1;
  }
  const LocalFrame frame(*(*bare)->origin());
  const RoutePolyline line = to_enu_polyline(city.drives.front().route, frame);
  const int frames = context.quick ? 12 : 60;
  std::vector<double> wall[2], labels_ms, glyphs;
  for (int pass = 0; pass < 2; ++pass) {  // pass 0 warms up
    for (int i = 0; i < frames; ++i) {
      const double t = 0.1 * i;
      for (int k = 0; k < 2; ++k) {
        const int which = (i + k) % 2;
        NavigationView& v = which == 0 ? **bare : **labelled;
        v.set_pose(pose_on_route(line, 50.0 + kSpeedMps * t, kSpeedMps, t));
        const auto t0 = Clock::now();
        auto s = v.render_frame(t);
        const double ms = ms_since(t0);
        if (!s) return std::fprintf(stderr, "labels: %s\n", s.error().message.c_str()), 1;
        if (pass == 0) continue;
        wall[which].push_back(ms);
        if (which == 1) {
          labels_ms.push_back(s->labels_ms);
          glyphs.push_back(double(s->label_glyphs));
        }
      }
    }
  }
  CsvTable table({"measure", "scene", "size", "frames", "median_ms", "p99_ms", "ratio_median",
                  "labels_cpu_median_ms", "labels_cpu_p99_ms", "glyphs_median"});
  const std::string size_text = std::to_string(size.x) + "x" + std::to_string(size.y);
  const double base = median(wall[0]);
  const char* names[2] = {"view without labels", "view with labels and landmarks"};
  std::printf("  (b) %s %s, alpha %.0f deg, %d frames interleaved:\n", city.name.c_str(),
              size_text.c_str(), kAlphaDeg, frames);
  for (int k = 0; k < 2; ++k) {
    const double med = median(wall[k]);
    table.add_row({names[k], city.name, size_text, std::to_string(wall[k].size()), fmt(med),
                   fmt(percentile(wall[k], 99.0)), fmt(med / base),
                   k ? fmt(median(labels_ms), 4) : "", k ? fmt(percentile(labels_ms, 99.0), 4) : "",
                   k ? fmt(median(glyphs), 0) : ""});
    std::printf("    %-32s median %7.2f ms  p99 %7.2f ms  x%.3f%s\n", names[k], med,
                percentile(wall[k], 99.0), med / base,
                k ? (" (label CPU median " + fmt(median(labels_ms), 3) + " ms, " +
                     fmt(median(glyphs), 0) + " glyphs)")
                        .c_str()
                  : "");
  }
  table.write(context.out_dir + "/label_overhead.csv");
  return 0;
}

}  // namespace

int bench_labels(const BenchContext& context) {
  const auto t0 = Clock::now();
  const std::string work = context.out_dir + "/labels_work";
  std::error_code ec;
  std::filesystem::remove_all(work, ec);
  if (Status s = make_directories(work); !s.ok())
    return std::fprintf(stderr, "labels: %s\n", s.error().message.c_str()), 1;
  auto device = create_egl_device(EglOptions{});
  if (!device) return std::fprintf(stderr, "labels: %s\n", device.error().message.c_str()), 1;
  auto default_city = bake_default_city(work, true);
  if (!default_city)
    return std::fprintf(stderr, "labels: %s\n", default_city.error().message.c_str()), 1;
  CsvTable table({"scene", "labels", "densify_m", "frames", "placement_median_ms",
                  "placement_p99_ms", "placement_max_ms", "error_median_px", "error_p99_px",
                  "error_max_px", "placed_per_frame", "candidates_per_frame"});
  int failures = 0;
  const std::string osm = shared_data_file("osm/monaco_2016-03-05.osm.pbf");
  if (context.quick || osm.empty()) {
    if (!context.quick) std::printf("  real data absent: the synthetic city only\n");
    failures += placement(context, **device, "default", default_city->pack_dir, table);
  } else {
    auto pack =
        bake_osm_pack(osm, shared_data_file("dem/N43E007.hgt.zip"), work + "/monaco_2016", true);
    if (!pack) return std::fprintf(stderr, "labels: %s\n", pack.error().message.c_str()), 1;
    failures += placement(context, **device, "monaco_2016", *pack, table);
  }
  const std::string csv = context.out_dir + "/label_placement.csv";
  table.write(csv);
  const std::string gp =
      "set terminal pngcairo size 900,600 font 'DejaVu Sans,10'\nset termoption noenhanced\n"
      "set output '" +
      context.out_dir +
      "/label_placement.png'\nset datafile separator ','\n"
      "set title 'street label placement: error against thread CPU time per frame (" +
      table.rows().front()[0] + ", " + table.rows().front()[1] +
      " labels; point labels: densify step, m)'\nset xlabel 'placement per frame, median (ms)'\n"
      "set ylabel 'glyph centre to the exactly bent street (px at " +
      std::to_string(context.width) + "x" + std::to_string(context.height) +
      ")'\nset logscale y\nset grid\nset key top right\n"
      "plot '" +
      csv +
      "' every ::1 using 5:8 with linespoints pt 7 lc rgb '#4a7fb5' title 'median',"
      " '' every ::1 using 5:9 with linespoints pt 5 lc rgb '#c07030' title 'p99',"
      " '' every ::1 using 5:9:(sprintf('%s m', stringcolumn(3))) with labels offset 1.5,0.8 "
      "notitle,"
      " '' every ::1 using 6:8 with points pt 6 lc rgb '#80a0c0' title 'median at the p99 time'\n";
  run_gnuplot(gp, context.out_dir + "/label_placement.png");
  failures += overhead(context, **device, *default_city);
  std::filesystem::remove_all(work, ec);
  std::printf("  labels suite: %.0f s\n", std::chrono::duration<double>(Clock::now() - t0).count());
  return failures == 0 ? 0 : 1;
}

}  // namespace berann::bench
