// berann-bench carto: what the cartographic panorama costs, feature by feature, and what its
// LoA blend buys.
//   (a) carto_overhead: the default city at the suite's frame size (1280x720), the route and
//       the relevance style in every variant, five views interleaved frame by frame in
//       rotating order along the default route (wall time per render_frame, glFinish):
//       bare (G0 everywhere, feature-class colours) -> + stylization zones -> + map style ->
//       + street labels -> + adaptive landmarks (the full frame). Each row gives the median, the
//       ratio to bare and the share the feature adds; the target is the full frame <= 1.3x bare
//       -> carto_overhead.csv/.png;
//   (b) carto_blend: the full frame with the zones' blend widths scaled 0..4x the shipped ones,
//       driven 1 m a frame: the frame time against the LoA popping. As many building pixels
//       change LoA per metre driven whatever the blend (the zones move with the camera); what
//       the blend changes is how they change: a hard edge moves as a seam, a line of pixels
//       flipping together, the screen door scatters the flips over the blend. Measured: the
//       share of building pixels that change LoA a frame, and of those flipped between two
//       flipped horizontal neighbours (the seam) -> carto_blend.csv/.png.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <numeric>

#include <berann/core/elapsed.hpp>
#include <berann/core/file_io.hpp>
#include <berann/core/stats.hpp>
#include <berann/view/navigation_view.hpp>
#include "bench_view_common.hpp"
#include "egl/egl_device.hpp"
#include "suites.hpp"

namespace berann::bench {
namespace {

using Clock = SteadyClock;

constexpr double kAlphaDeg = 25.0;
constexpr double kSpeedMps = 12.0;
constexpr double kTargetRatio = 1.3;

std::string source_path(const char* relative) {
  return std::string(BERANN_SOURCE_DIR) + "/" + relative;
}

// What a variant switches on, cumulatively.
struct Features {
  bool zones = false, map_style = false, streets = false, landmarks = false;
};

struct Styles {
  panorama::PresetSet presets;
  RelevanceStyle relevance;
  MapStyle map;
  LabelStyle labels;
};

Result<Styles> load_styles() {
  Styles s;
  auto presets = panorama::load_preset_set(source_path("routes/presets/view_angle_table.json"));
  if (!presets) return presets.error();
  auto relevance = load_relevance_style(source_path("routes/styles/relevance.json"));
  if (!relevance) return relevance.error();
  auto map = load_map_style(source_path("routes/styles/map.json"));
  if (!map) return map.error();
  auto labels = load_label_style(source_path("routes/styles/labels.json"));
  if (!labels) return labels.error();
  s.presets = std::move(presets).value();
  s.relevance = std::move(relevance).value();
  s.map = std::move(map).value();
  s.labels = std::move(labels).value();
  return s;
}

Result<std::unique_ptr<NavigationView>> carto_view(GpuDevice& device, const ViewCity& city,
                                                   glm::ivec2 size, const Styles& styles,
                                                   const panorama::PresetSet& presets,
                                                   const Features& f) {
  ViewOptions o;
  o.tiles.synchronous = true;  // a still per place: every tile it wants is drawn
  o.size = size;
  o.metrics = false;
  o.measure_gpu_time = true;
  o.presets = presets;
  o.relevance = styles.relevance;
  if (f.map_style) o.map_style = styles.map;
  if (f.streets || f.landmarks) {
    LabelStyle labels = styles.labels;
    labels.streets.enabled = f.streets;
    labels.landmarks.enabled = f.landmarks;
    labels.landmarks.names = f.landmarks && labels.landmarks.names;
    o.labels = labels;
  }
  auto view = NavigationView::create(device, o);
  if (!view) return view.error();
  if (Status s = (*view)->load_scene_pack(city.pack_dir, f.zones ? "" : "G0"); !s.ok())
    return s.error();
  if (Status s = (*view)->set_route(city.drives.front().route); !s.ok()) return s.error();
  (*view)->set_view_angle_override(Degrees(kAlphaDeg));
  return std::move(view).value();
}

int fail(const char* part, const Error& e) {
  std::fprintf(stderr, "carto: %s: %s\n", part, e.message.c_str());
  return 1;
}

int overhead(const BenchContext& context, GpuDevice& device, const ViewCity& city,
             const Styles& styles) {
  const glm::ivec2 size{context.width, context.height};
  struct Variant {
    const char* name;
    const char* adds;
    Features features;
    std::unique_ptr<NavigationView> view;
    std::vector<double> wall_ms, labels_ms, triangles;
  };
  Variant variants[] = {
      {"bare", "-", {}, nullptr, {}, {}, {}},
      {"zones", "stylization zones (G0/G1/G2; screen door)", {true}, nullptr, {}, {}, {}},
      {"zones+style", "map style (colours; edges; patterns)", {true, true}, nullptr, {}, {}, {}},
      {"zones+style+labels", "street labels", {true, true, true}, nullptr, {}, {}, {}},
      {"full", "adaptive landmarks + names", {true, true, true, true}, nullptr, {}, {}, {}},
  };
  constexpr int kVariants = int(std::size(variants));
  for (Variant& v : variants) {
    auto view = carto_view(device, city, size, styles, styles.presets, v.features);
    if (!view) return fail(v.name, view.error());
    v.view = std::move(view).value();
  }
  const LocalFrame frame(*variants[0].view->origin());
  const RoutePolyline line = to_enu_polyline(city.drives.front().route, frame);
  const int frames = context.quick ? 10 : 60;
  for (int pass = 0; pass < 2; ++pass) {  // pass 0 warms up (tiles, shader variants)
    for (int i = 0; i < frames; ++i) {
      const double t = 0.5 * i;
      for (int k = 0; k < kVariants; ++k) {
        Variant& v = variants[(i + k) % kVariants];
        v.view->set_pose(pose_on_route(line, 40.0 + kSpeedMps * t, kSpeedMps, t));
        const auto t0 = Clock::now();
        auto s = v.view->render_frame(t);
        const double ms = ms_since(t0);
        if (!s) return fail(v.name, s.error());
        if (pass == 0) continue;
        v.wall_ms.push_back(ms);
        v.labels_ms.push_back(s->labels_ms);
        v.triangles.push_back(double(s->render.triangles_drawn));
      }
    }
  }
  CsvTable table({"variant", "adds", "size", "frames", "median_ms", "p99_ms", "ratio_median",
                  "adds_ms", "share_of_bare_pct", "labels_cpu_median_ms", "triangles_median"});
  const double base = median(variants[0].wall_ms);
  const std::string size_text = std::to_string(size.x) + "x" + std::to_string(size.y);
  std::printf("  (a) %s %s, alpha %.0f deg, %d frames each, interleaved:\n", city.name.c_str(),
              size_text.c_str(), kAlphaDeg, frames);
  double previous = base;
  for (const Variant& v : variants) {
    const double med = median(v.wall_ms);
    table.add_row({v.name, v.adds, size_text, std::to_string(v.wall_ms.size()), fmt(med),
                   fmt(percentile(v.wall_ms, 99.0)), fmt(med / base), fmt(med - previous),
                   fmt(100.0 * (med - previous) / base, 1), fmt(median(v.labels_ms), 3),
                   fmt(median(v.triangles), 0)});
    std::printf(
        "    %-20s median %7.2f ms  p99 %7.2f ms  x%.3f  (+%.1f %% of bare: %s; %.0f k "
        "triangles)\n",
        v.name, med, percentile(v.wall_ms, 99.0), med / base, 100.0 * (med - previous) / base,
        v.adds, 1e-3 * median(v.triangles));
    previous = med;
  }
  const double full = median(variants[kVariants - 1].wall_ms) / base;
  std::printf("    full cartographic frame x%.3f of bare: %s\n", full,
              full <= kTargetRatio ? "[<= 1.3x]" : "[> 1.3x: target missed]");
  const std::string csv = context.out_dir + "/carto_overhead.csv";
  table.write(csv);
  const std::string gp =
      "set terminal pngcairo size 900,560 font 'DejaVu Sans,10'\nset termoption noenhanced\n"
      "set output '" +
      context.out_dir +
      "/carto_overhead.png'\nset datafile separator ','\n"
      "set title 'cartographic frame, feature by feature (" +
      city.name + " " + size_text + ", alpha " + fmt(kAlphaDeg, 0) +
      " deg, llvmpipe; each bar adds one feature)'\n"
      "set ylabel 'frame time, median (ms)'\nset style fill solid 0.75 border -1\n"
      "set boxwidth 0.6\nset yrange [0:*]\nset grid ytics\nset xtics rotate by -15\n"
      "set key top left\n"
      "plot '" +
      csv +
      "' every ::1 using 0:5:xtic(1) with boxes lc rgb '#4a7fb5' title 'frame time',"
      " '' every ::1 using 0:5:(sprintf('x%.2f (+%s %%)', $7, stringcolumn(9))) with labels "
      "offset 0,1 notitle,"
      " " +
      fmt(base * kTargetRatio) +
      " with lines dt 2 lw 2 lc rgb '#c03030' title 'target: 1.3x bare'\n";
  run_gnuplot(gp, context.out_dir + "/carto_overhead.png");
  return 0;  // a missed target is reported above, not a failed run
}

// The LoA each feature is drawn in (-1 none or several: landmarks, ground).
std::vector<int> loa_of_features(const Scene& scene) {
  std::vector<int> loa(scene.features.size(), -1);
  std::vector<char> several(scene.features.size(), 0);
  for (const SceneTile& tile : scene.tiles) {
    if (!tile.loaded || tile.layer == kBaseLayer || tile.layer.size() != 2) continue;
    const int l = tile.layer[1] - '0';
    for (const MeshVertex& v : tile.mesh.vertices) {
      if (v.feature_id >= loa.size()) continue;
      int& have = loa[v.feature_id];
      if (have != -1 && have != l) several[v.feature_id] = 1;
      have = l;
    }
  }
  for (std::size_t i = 0; i < loa.size(); ++i)
    if (several[i]) loa[i] = -1;
  return loa;
}

int blend(const BenchContext& context, GpuDevice& device, const ViewCity& city,
          const Styles& styles) {
  const glm::ivec2 size{context.width, context.height};
  CsvTable table({"blend_scale", "first_blend_m", "second_blend_m", "frames", "median_ms", "p99_ms",
                  "loa_change_pct", "seam_change_pct"});
  const int frames = context.quick ? 6 : 30;
  std::printf("  (b) blend width against frame time and LoA popping (%d frames, 1 m apart):\n",
              frames);
  for (const double scale : {0.0, 0.25, 0.5, 1.0, 2.0, 4.0}) {
    panorama::PresetSet presets = styles.presets;
    for (panorama::Preset& p : presets.presets)
      for (panorama::ZoneTag& tag : p.zone_tags) tag.delta *= scale;
    auto made = carto_view(device, city, size, styles, presets, Features{true, true, true, true});
    if (!made) return fail("blend", made.error());
    NavigationView& v = **made;
    const std::vector<int> loa = loa_of_features(v.scene());
    const LocalFrame frame(*v.origin());
    const RoutePolyline line = to_enu_polyline(city.drives.front().route, frame);
    std::vector<double> wall, change, seam_change;
    std::vector<std::uint32_t> ids;
    std::vector<int> prev, now;
    panorama::StylizationZones zones;
    for (int i = -2; i < frames; ++i) {  // two frames of warm-up
      const double s = 120.0 + std::max(i, 0) * 1.0;
      v.set_pose(pose_on_route(line, s, 1.0, s));
      const auto t0 = Clock::now();
      auto stats = v.render_frame(s);
      const double ms = ms_since(t0);
      if (!stats) return fail("blend", stats.error());
      if (i < 0) continue;
      wall.push_back(ms);
      zones = panorama::interpolate(presets, stats->view_angle).zones;
      ids = v.read_feature_ids();
      now.assign(ids.size(), -1);
      for (std::size_t p = 0; p < ids.size(); ++p) now[p] = ids[p] < loa.size() ? loa[ids[p]] : -1;
      if (!prev.empty()) {
        std::size_t both = 0, changed = 0, seam = 0;
        const auto flipped = [&](std::size_t p) {
          return now[p] >= 0 && prev[p] >= 0 && now[p] != prev[p];
        };
        for (std::size_t p = 0; p < now.size(); ++p) {
          if (now[p] < 0 || prev[p] < 0) continue;
          ++both;
          if (!flipped(p)) continue;
          ++changed;
          const std::size_t x = p % std::size_t(size.x);
          seam += x > 0 && x + 1 < std::size_t(size.x) && flipped(p - 1) && flipped(p + 1);
        }
        const double n = double(std::max<std::size_t>(both, 1));
        change.push_back(100.0 * double(changed) / n);
        seam_change.push_back(100.0 * double(seam) / n);
      }
      std::swap(prev, now);
    }
    const auto mean = [](const std::vector<double>& values) {
      return values.empty()
                 ? 0.0
                 : std::accumulate(values.begin(), values.end(), 0.0) / double(values.size());
    };
    const double mean_change = mean(change), mean_seam = mean(seam_change);
    const double b0 = zones.count > 1 ? 2.0 * zones.half_blend_m[0] : 0.0;
    const double b1 = zones.count > 2 ? 2.0 * zones.half_blend_m[1] : 0.0;
    table.add_row({fmt(scale, 2), fmt(b0, 1), fmt(b1, 1), std::to_string(wall.size()),
                   fmt(median(wall)), fmt(percentile(wall, 99.0)), fmt(mean_change, 3),
                   fmt(mean_seam, 3)});
    std::printf(
        "    blend x%.2f (%5.1f m, %5.1f m): median %7.2f ms; a frame, of the building pixels: "
        "%.3f %% change LoA, %.3f %% as a moving seam\n",
        scale, b0, b1, median(wall), mean_change, mean_seam);
  }
  const std::string csv = context.out_dir + "/carto_blend.csv";
  table.write(csv);
  const std::string gp =
      "set terminal pngcairo size 900,560 font 'DejaVu Sans,10'\nset termoption noenhanced\n"
      "set output '" +
      context.out_dir +
      "/carto_blend.png'\nset datafile separator ','\n"
      "set title 'LoA blend width: frame time against popping (" +
      city.name +
      ", driving 1 m a frame; point labels: first blend width, m)'\n"
      "set xlabel 'frame time, median (ms)'\n"
      "set ylabel 'building pixels changing LoA a frame (%, mean)'\nset grid\nset key top right\n"
      "plot '" +
      csv +
      "' every ::1 using 5:8 with linespoints pt 7 lc rgb '#c07030' title 'as a moving seam (a "
      "changed pixel between two changed ones)',"
      " '' every ::1 using 5:7 with linespoints pt 5 lc rgb '#4a7fb5' title 'all changes',"
      " '' every ::1 using 5:8:(sprintf('%s m', stringcolumn(2))) with labels offset 1.5,0.8 "
      "notitle\n";
  run_gnuplot(gp, context.out_dir + "/carto_blend.png");
  return 0;
}

}  // namespace

int bench_carto(const BenchContext& context) {
  const auto t0 = Clock::now();
  const std::string work = context.out_dir + "/carto_work";
  std::error_code ec;
  std::filesystem::remove_all(work, ec);
  if (Status s = make_directories(work); !s.ok()) return fail("work", s.error());
  auto device = create_egl_device(EglOptions{});
  if (!device) return fail("device", device.error());
  auto styles = load_styles();
  if (!styles) return fail("styles", styles.error());
  auto city = bake_default_city(work, true);
  if (!city) return fail("bake", city.error());
  int failures = overhead(context, **device, *city, *styles);
  failures += blend(context, **device, *city, *styles);
  std::filesystem::remove_all(work, ec);
  std::printf("  carto suite: %.0f s\n", std::chrono::duration<double>(Clock::now() - t0).count());
  return failures == 0 ? 0 : 1;
}

}  // namespace berann::bench
