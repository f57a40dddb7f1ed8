// Suite "render": (1) plain perspective vs bent frame time on the same geometry, modes
// interleaved in one run; (2) curve LUT resolution vs the deformation error it causes
// (px at the frame size, against the exact CPU deformation) vs frame time, with the
// analytic circular-arc evaluation as one more row.
#include <cmath>
#include <cstdio>
#include <string_view>
#include <vector>

#include <berann/core/stats.hpp>
#include <berann/panorama/curve_lut.hpp>
#include <berann/panorama/deformation.hpp>
#include <berann/scene/procedural_city.hpp>
#include "render_fixture.hpp"
#include "suites.hpp"

namespace berann::bench {
namespace {

// A straight "bend": the shader does all its work, the image equals plain perspective. Its
// frame time against plain is the cost of the bend itself on identical rasterisation.
const std::vector<glm::dvec2> kFlatCurve = {{0, 0}, {0.3, 0}, {0.6, 0}, {0.85, 0}, {1.0, 0}};

struct ErrorStats {
  double max_px = 0.0, mean_px = 0.0;
};

// Max/mean pixel distance between the exact bent point and the sampled one, over a grid of
// points ahead of the camera (ground to 100 m high), at three view angles.
template <typename Sampler>
ErrorStats deformation_error(const RenderFixture& fx, BendMode mode, Sampler make_sampler) {
  ErrorStats e;
  std::size_t n = 0;
  for (double alpha : {10.0, 30.0, 60.0}) {
    const FrameParams f = fx.frame(0, alpha, mode);
    Camera cam = f.camera;
    const auto bf = panorama::BendFrame::from_compass(cam.position_enu, cam.compass_rad, 0.0);
    const panorama::Deformation def(f.config, bf);
    auto sample = make_sampler(def);
    for (double d = 0.0; d <= 2000.0; d += 7.3) {
      for (double l = -300.0; l <= 300.0; l += 60.0) {
        for (double h : {0.0, 30.0, 100.0}) {
          const glm::dvec2 xy =
              glm::dvec2(bf.camera_enu.x, bf.camera_enu.y) + d * bf.forward + l * bf.right();
          const glm::dvec3 p(xy.x, xy.y, h);
          const auto exact = cam.project(def.point(p));
          const auto approx = cam.project(def.point_with(p, sample));
          if (!exact || !approx) continue;
          if (exact->x < 0 || exact->y < 0 || exact->x > cam.viewport.x ||
              exact->y > cam.viewport.y)
            continue;
          const double err = glm::length(*exact - *approx);
          e.max_px = std::max(e.max_px, err);
          e.mean_px += err;
          ++n;
        }
      }
    }
  }
  if (n) e.mean_px /= double(n);
  return e;
}

}  // namespace

int bench_render(const BenchContext& context) {
  auto fx_result = make_render_fixture(context.width, context.height, 256);
  if (!fx_result) {
    std::fprintf(stderr, "render: %s\n", fx_result.error().message.c_str());
    return 1;
  }
  RenderFixture& fx = *fx_result;
  const int rounds = context.quick ? 8 : 40;
  const double alpha = 25.0;
  // Warm up.
  for (int i = 0; i < 3; ++i) (void)fx.renderer->draw(fx.frame(i, alpha, BendMode::lut));

  // (1) Overhead: plain vs LUT vs arcs, interleaved.
  // Without culling every mode draws the same vertices: the ratio is the bend's own cost.
  // With culling (as shipped) the bent view also changes what is visible.
  struct ModeRow {
    const char* name;
    BendMode mode;
    bool cull;
    std::vector<double> ms, cpu, gpu;
  };
  std::vector<ModeRow> modes = {{"plain", BendMode::off, false, {}, {}, {}},
                                {"lut256", BendMode::lut, false, {}, {}, {}},
                                {"arcs16", BendMode::arcs, false, {}, {}, {}},
                                {"lut256_flat", BendMode::lut, false, {}, {}, {}},
                                {"arcs16_flat", BendMode::arcs, false, {}, {}, {}},
                                {"plain_culled", BendMode::off, true, {}, {}, {}},
                                {"lut256_culled", BendMode::lut, true, {}, {}, {}}};
  for (int r = 0; r < rounds; ++r) {
    for (ModeRow& m : modes) {
      FrameParams fp = fx.frame(r, alpha, m.mode);
      fp.cull = m.cull;
      if (std::string_view(m.name).ends_with("_flat")) fp.config.control_points = kFlatCurve;
      auto s = fx.renderer->draw(fp);
      if (!s) {
        std::fprintf(stderr, "render: %s\n", s.error().message.c_str());
        return 1;
      }
      m.ms.push_back(s->cpu_ms + s->gpu_ms);
      m.cpu.push_back(s->cpu_ms);
      m.gpu.push_back(s->gpu_ms);
    }
  }
  const double plain_median = median(modes[0].ms);
  CsvTable overhead({"mode", "culling", "frames", "scene_vertices", "median_ms", "p99_ms",
                     "cpu_median_ms", "gpu_median_ms", "ratio_to_plain"});
  for (const ModeRow& m : modes) {
    const double base = m.cull ? median(modes[5].ms) : plain_median;
    overhead.add_row({m.name, m.cull ? "bent bounds" : "off", std::to_string(m.ms.size()),
                      std::to_string(fx.vertices), fmt(median(m.ms)), fmt(percentile(m.ms, 99.0)),
                      fmt(median(m.cpu)), fmt(median(m.gpu)), fmt(median(m.ms) / base)});
    std::printf("  %-14s median %7.2f ms  p99 %7.2f ms  x%.3f of plain (%s)\n", m.name,
                median(m.ms), percentile(m.ms, 99.0), median(m.ms) / base,
                m.cull ? "culled" : "all geometry");
  }
  // Vertex-bound: the same geometry into a 160x90 target, where fill costs almost nothing.
  {
    RendererOptions small_options;
    small_options.size = {160, 90};
    small_options.measure_gpu_time = true;
    auto small = Renderer::create(small_options);  // same context, second target
    if (small) {
      for (const Mesh& tile : build_procedural_city({}).tiles) (*small)->upload(tile);
      std::vector<double> plain_ms, lut_ms, arcs_ms;
      for (int r = 0; r < rounds; ++r) {
        for (auto [mode, out] :
             {std::pair{BendMode::off, &plain_ms}, std::pair{BendMode::lut, &lut_ms},
              std::pair{BendMode::arcs, &arcs_ms}}) {
          FrameParams fp = fx.frame(r, alpha, mode);
          fp.cull = false;
          fp.config.control_points = kFlatCurve;
          if (auto st = (*small)->draw(fp)) out->push_back(st->cpu_ms + st->gpu_ms);
        }
      }
      const double base = median(plain_ms);
      for (auto [name, v] : {std::pair{"plain_vertex_bound", &plain_ms},
                             std::pair{"lut256_flat_vertex_bound", &lut_ms},
                             std::pair{"arcs16_flat_vertex_bound", &arcs_ms}}) {
        overhead.add_row({name, "off", std::to_string(v->size()),
                          std::to_string((*small)->vertex_count()), fmt(median(*v)),
                          fmt(percentile(*v, 99.0)), "", "", fmt(median(*v) / base)});
        std::printf("  %-20s median %7.2f ms  x%.3f of plain (160x90, all geometry)\n", name,
                    median(*v), median(*v) / base);
      }
    }
  }
  const std::string overhead_csv = context.out_dir + "/render_overhead.csv";
  overhead.write(overhead_csv);
  run_gnuplot("set datafile separator ','\nset title 'Frame time by bend mode, procedural city (" +
                  std::to_string(context.width) + "x" + std::to_string(context.height) +
                  " and 160x90)'\n"
                  "set style data histograms\nset style fill solid 0.8\nset boxwidth 0.8\n"
                  "set ylabel 'median frame time (ms)'\nset xtics rotate by -30\nset grid "
                  "ytics\nset key off\n"
                  "plot '" +
                  overhead_csv +
                  "' every ::1 using 5:xticlabels(1) lc rgb '#4a7fb5', "
                  "'' every ::1 using 0:5:(sprintf('x%.2f', $9)) with labels offset 0,1 notitle\n",
              context.out_dir + "/render_overhead.png");

  // (2) LUT resolution vs deformation error vs frame time (+ the analytic arcs row).
  CsvTable accuracy({"evaluation", "lut_texels", "lut_bytes", "max_error_px", "mean_error_px",
                     "median_frame_ms", "ratio_to_plain"});
  auto frame_times = [&](BendMode mode) {
    std::vector<double> ms;
    for (int r = 0; r < rounds / 2 + 2; ++r) {
      FrameParams fp = fx.frame(r, alpha, mode);
      fp.cull = false;
      if (auto s = fx.renderer->draw(fp)) ms.push_back(s->cpu_ms + s->gpu_ms);
    }
    return ms;
  };
  const int lut_sizes[] = {4, 8, 16, 32, 64, 128, 256, 1024};
  for (int texels : lut_sizes) {
    fx.renderer->set_lut_resolution(texels);
    const std::vector<double> ms = frame_times(BendMode::lut);
    const ErrorStats e =
        deformation_error(fx, BendMode::lut, [texels](const panorama::Deformation& def) {
          auto lut = std::make_shared<std::vector<glm::vec4>>(
              panorama::build_curve_lut(def.curve(), texels));
          const double len = def.curve().length();
          return [lut, len](double a) { return panorama::sample_lut(*lut, len, a); };
        });
    accuracy.add_row({"lut", std::to_string(texels), std::to_string(texels * 16), fmt(e.max_px, 4),
                      fmt(e.mean_px, 4), fmt(median(ms)), fmt(median(ms) / plain_median)});
    std::printf("  lut %5d texels: max error %8.4f px, mean %8.4f px, %7.2f ms\n", texels, e.max_px,
                e.mean_px, median(ms));
  }
  fx.renderer->set_lut_resolution(256);
  {
    const std::vector<double> ms = frame_times(BendMode::arcs);
    const ErrorStats e =
        deformation_error(fx, BendMode::arcs, [](const panorama::Deformation& def) {
          const auto arcs = panorama::build_arc_pieces(def.curve());
          const double len = def.curve().length();
          return [arcs, len](double a) { return panorama::sample_arcs(arcs, len, a); };
        });
    accuracy.add_row({"arcs", std::to_string(panorama::kArcPieces),
                      std::to_string(panorama::kArcPieces * 16), fmt(e.max_px, 4),
                      fmt(e.mean_px, 4), fmt(median(ms)), fmt(median(ms) / plain_median)});
    std::printf("  arcs %4d pieces: max error %8.4f px, mean %8.4f px, %7.2f ms\n",
                panorama::kArcPieces, e.max_px, e.mean_px, median(ms));
  }
  const std::string csv = context.out_dir + "/render_lut.csv";
  accuracy.write(csv);
  run_gnuplot(
      "set datafile separator ','\n"
      "set title 'Bend evaluation: deformation error vs frame time (" +
          std::to_string(context.width) + "x" + std::to_string(context.height) +
          ", procedural city)'\n"
          "set xlabel 'max deformation error (px, log)'\nset ylabel 'median frame time (ms)'\n"
          "set logscale x\nset grid\nset key top right\n"
          "plot '" +
          csv +
          "' using 4:6:2 every ::1::8 with linespoints pt 7 title 'LUT (label: texels)', "
          "'' using 4:6:2 every ::1::8 with labels offset 1.5,0.8 notitle, "
          "'' using 4:6 every ::9::9 with points pt 5 ps 2 title 'analytic arcs (16)', "
          "" +
          fmt(plain_median) + " with lines dt 2 title 'plain perspective'\n",
      context.out_dir + "/render_lut.png");
  return 0;
}

}  // namespace berann::bench
