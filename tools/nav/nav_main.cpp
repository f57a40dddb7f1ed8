// berann-nav: the runtime executable. Renders a camera path over a scene headless (EGL
// surfaceless by default) and writes PNG frames, frames.csv and a one-line summary.
#include <malloc.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <memory>
#include <numbers>
#include <string>

#include <berann/core/file_io.hpp>
#include <berann/core/log.hpp>
#include <berann/core/stats.hpp>
#include <berann/panorama/preset.hpp>
#include <berann/pose/drive_replay.hpp>
#include <berann/view/navigation_view.hpp>
#include "egl/egl_device.hpp"
#include "nav_paths.hpp"

namespace {

using namespace berann;

struct NavOptions {
  std::string preset = "routes/presets/view_angle_table.json";
  double view_angle_deg = 25.0;
  std::string sweep;  // "A:B": view angle from A to B over the frames
  std::string size = "1280x720";
  int frames = 60;
  int png_every = 1;  // write every k-th frame as PNG (0 = none)
  std::string out = "out/nav";
  std::string mode = "lut";
  int lut = 256;
  std::string egl = "surfaceless";
  double speed_mps = 14.0;
  double fps = 30.0;      // simulated clock: frame i is at t = start + i / fps
  double realtime = 0.0;  // > 0: the path's clock follows the wall clock at this rate
  std::uint64_t seed = 1;
  std::string scene;  // scene pack folder; empty = the procedural city
  std::string loa = "G0";
  std::string drive;  // drive folder (berann-sim or recorded); empty = a straight path
  std::string route;  // route file (GPX/GeoJSON); default: the drive folder's route.gpx
  std::string policy = "routes/presets/view_policy.json";
  bool fixed_angle = false;  // --view-angle or --sweep given: override the policy
  bool metrics = true;
};

Result<glm::ivec2> parse_size(const std::string& s) {
  int w = 0, h = 0;
  char x = 0;
  if (std::sscanf(s.c_str(), "%d%c%d", &w, &x, &h) != 3 || (x != 'x' && x != 'X') || w <= 0 ||
      h <= 0)
    return Error{"--size " + s + ": expected WxH, e.g. 1280x720"};
  return glm::ivec2(w, h);
}

Result<BendMode> parse_mode(const std::string& s) {
  if (s == "lut") return BendMode::lut;
  if (s == "arcs") return BendMode::arcs;
  if (s == "off" || s == "plain") return BendMode::off;
  return Error{"--mode " + s + ": expected lut, arcs or off"};
}

int run(const NavOptions& o) {
  auto size = parse_size(o.size);
  if (!size) return std::fprintf(stderr, "berann-nav: %s\n", size.error().message.c_str()), 2;
  auto mode = parse_mode(o.mode);
  if (!mode) return std::fprintf(stderr, "berann-nav: %s\n", mode.error().message.c_str()), 2;
  double sweep_from = o.view_angle_deg, sweep_to = o.view_angle_deg;
  if (!o.sweep.empty() && std::sscanf(o.sweep.c_str(), "%lf:%lf", &sweep_from, &sweep_to) != 2)
    return std::fprintf(stderr, "berann-nav: --sweep %s: expected FROM:TO degrees\n",
                        o.sweep.c_str()),
           2;
  auto presets = panorama::load_preset_set(o.preset);
  if (!presets) return std::fprintf(stderr, "berann-nav: %s\n", presets.error().message.c_str()), 2;
  if (auto st = make_directories(o.out); !st.ok())
    return std::fprintf(stderr, "berann-nav: %s\n", st.error().message.c_str()), 2;

  auto policy = load_view_policy(o.policy);
  if (!policy) return std::fprintf(stderr, "berann-nav: %s\n", policy.error().message.c_str()), 2;

  EglOptions egl;
  egl.kind = o.egl == "pbuffer" ? EglSurfaceKind::pbuffer : EglSurfaceKind::surfaceless;
  egl.width = size->x;
  egl.height = size->y;
  auto device = create_egl_device(egl);
  if (!device) return std::fprintf(stderr, "berann-nav: %s\n", device.error().message.c_str()), 3;
  ViewOptions vo;
  vo.size = *size;
  vo.lut_resolution = o.lut;
  vo.mode = *mode;
  vo.measure_gpu_time = true;  // frames.csv reports GPU time
  vo.metrics = o.metrics;
  vo.presets = std::move(presets).value();
  vo.policy = std::move(policy).value();
  auto view = NavigationView::create(**device, vo);
  if (!view) return std::fprintf(stderr, "berann-nav: %s\n", view.error().message.c_str()), 3;

  std::string description;
  if (o.scene.empty()) {
    (*view)->load_procedural_city(o.seed);
    description = "procedural city (seed " + std::to_string(o.seed) + ")";
  } else {
    LoadReport report;
    if (auto st = (*view)->load_scene_pack(o.scene, o.loa, &report); !st.ok())
      return std::fprintf(stderr, "berann-nav: %s\n", st.error().message.c_str()), 2;
    description = "scene pack " + o.scene + " (" + o.loa + ", " +
                  std::to_string((*view)->scene().features.size()) + " features, " +
                  std::to_string(report.tiles_loaded) + " tiles" +
                  (report.tiles_failed ? ", " + std::to_string(report.tiles_failed) + " failed"
                                       : std::string()) +
                  ")";
  }
  BERANN_LOG_INFO("scene: %s, %zu vertices; %s", description.c_str(),
                  (*view)->renderer().vertex_count(), (*device)->description().c_str());
  // The procedural city's path runs east along the street at y = -52 m; a pack's runs north
  // through where its features are.
  std::unique_ptr<nav::VehiclePath> path =
      o.scene.empty()
          ? nav::straight_path({-900.0, -52.0, 0.0}, std::numbers::pi / 2.0, o.speed_mps)
          : nav::straight_path((*view)->suggested_start_enu() - glm::dvec3(0, 300, 0), 0.0,
                               o.speed_mps);
  if (!o.drive.empty()) {
    auto drive = nav::drive_path(o.drive, (*view)->origin(), o.route);
    if (!drive) return std::fprintf(stderr, "berann-nav: %s\n", drive.error().message.c_str()), 2;
    path = std::move(drive).value();
  }
  std::optional<Route> route = path->route();
  if (!o.route.empty()) {
    auto r = load_route(o.route);
    if (!r) return std::fprintf(stderr, "berann-nav: %s\n", r.error().message.c_str()), 2;
    route = std::move(r).value();
  }
  if (route) {
    if (auto st = (*view)->set_route(*route); !st.ok())
      return std::fprintf(stderr, "berann-nav: %s\n", st.error().message.c_str()), 2;
  }

  std::ofstream csv(o.out + "/frames.csv");
  csv << "frame,t_s,view_angle_deg,view_mode,pose,speed_mps,route_s_m,cpu_ms,view_cpu_ms,gpu_ms,"
         "frame_ms,meshes_drawn,meshes_culled,triangles,route_visible_px,sky_share,"
         "landmarks_visible\n";
  std::vector<double> frame_ms;
  int rendered = 0;
  // As fast as possible (frame i at i / fps), or in real time from the wall clock.
  ReplayClock clock(path->start_time_s(), o.realtime);
  const auto wall0 = std::chrono::steady_clock::now();
  for (int i = 0; i < o.frames; ++i) {
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    const double t =
        o.realtime > 0.0 ? clock.drive_time_s(wall_s) : path->start_time_s() + i / o.fps;
    if (!path->step(t, **view)) break;
    if (o.fixed_angle) {
      const double alpha =
          o.frames > 1 ? sweep_from + (sweep_to - sweep_from) * i / (o.frames - 1) : sweep_from;
      (*view)->set_view_angle_override(Degrees(alpha));
    }
    auto stats = (*view)->render_frame(t);
    if (!stats)
      return std::fprintf(stderr, "berann-nav: frame %d: %s\n", i, stats.error().message.c_str()),
             4;
    const FrameStats& r = stats->render;
    const double total = r.cpu_ms + r.gpu_ms;
    frame_ms.push_back(total);
    ++rendered;
    csv << i << ',' << (t - path->start_time_s()) << ',' << stats->view_angle.value << ','
        << to_string(stats->view_mode) << ',' << stats->pose_status << ',' << stats->speed_mps
        << ',' << stats->route_progress_m << ',' << r.cpu_ms << ',' << stats->view_cpu_ms << ','
        << r.gpu_ms << ',' << total << ',' << r.meshes_drawn << ',' << r.meshes_culled << ','
        << r.triangles_drawn << ',' << stats->metrics.route_visible_px << ','
        << stats->metrics.sky_share << ',' << stats->metrics.landmarks_visible << '\n';
    if (auto st = (*view)->present(); !st.ok())
      return std::fprintf(stderr, "berann-nav: %s\n", st.error().message.c_str()), 4;
    if (o.png_every > 0 && i % o.png_every == 0) {
      char name[64];
      std::snprintf(name, sizeof name, "/frame_%04d.png", i);
      if (auto st = write_png(o.out + name, (*view)->read_color()); !st.ok())
        return std::fprintf(stderr, "berann-nav: %s\n", st.error().message.c_str()), 4;
    }
  }
  const double med = median(frame_ms), p99 = percentile(frame_ms, 99.0);
  std::printf("berann-nav: %d frames %dx%d mode=%s: median %.2f ms, p99 %.2f ms, %.1f fps -> %s\n",
              rendered, size->x, size->y, o.mode.c_str(), med, p99, med > 0.0 ? 1000.0 / med : 0.0,
              o.out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // Keep llvmpipe's per-frame allocations instead of returning them to the OS every frame.
  mallopt(M_TRIM_THRESHOLD, 512 * 1024 * 1024);
  mallopt(M_MMAP_THRESHOLD, 512 * 1024 * 1024);
  CLI::App app{"berann-nav: multi-perspective 3D panorama navigation display (headless)"};
  NavOptions o;
  app.add_option("--preset", o.preset, "panorama preset set (JSON)")->capture_default_str();
  app.add_option("--view-angle", o.view_angle_deg,
                 "fixed camera view angle, degrees below the horizon (overrides the policy)");
  app.add_option("--sweep", o.sweep,
                 "view angle sweep FROM:TO over the frames (overrides the policy)");
  app.add_option("--policy", o.policy, "view-angle policy (JSON)")->capture_default_str();
  app.add_option("--route", o.route,
                 "route to highlight (GPX/GeoJSON); default: the drive folder's route.gpx");
  app.add_flag("!--no-metrics", o.metrics, "skip the per-frame metrics read-back");
  app.add_option("--size", o.size, "frame size WxH")->capture_default_str();
  app.add_option("--frames", o.frames, "frames to render")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--png-every", o.png_every, "write every k-th frame as PNG (0: none)")
      ->capture_default_str();
  app.add_option("--out", o.out, "output folder")->capture_default_str();
  app.add_option("--mode", o.mode,
                 "bend evaluation: lut, arcs (analytic) or off (plain perspective)")
      ->capture_default_str();
  app.add_option("--lut", o.lut, "curve LUT texels")->capture_default_str();
  app.add_option("--egl", o.egl, "EGL surface: surfaceless or pbuffer")->capture_default_str();
  app.add_option("--seed", o.seed, "procedural scene seed")->capture_default_str();
  app.add_option("--scene", o.scene,
                 "scene pack folder (berann-bake); default: the procedural city");
  app.add_option("--drive", o.drive,
                 "drive folder to replay (drive.nmea, drive.candump, vehicle.dbc, vehicle.json)");
  app.add_option("--loa", o.loa, "level of abstraction of a pack's buildings: G0, G1 or G2")
      ->capture_default_str();
  app.add_option("--speed", o.speed_mps, "speed along the straight path (m/s)")
      ->capture_default_str();
  app.add_option("--realtime", o.realtime,
                 "follow the wall clock at this rate (1 = real time; 0 = as fast as possible)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--fps", o.fps, "simulated frames per second of the camera path")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  o.fixed_angle = app.count("--view-angle") > 0 || app.count("--sweep") > 0;
  try {
    return run(o);
  } catch (const std::exception& e) {  // a library that throws on bad input: report, do not abort
    std::fprintf(stderr, "berann-nav: unexpected error: %s\n", e.what());
    return 5;
  }
}
