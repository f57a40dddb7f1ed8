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
#include <berann/render/follow_camera.hpp>
#include <berann/render/renderer.hpp>
#include "egl/egl_device.hpp"
#include "nav_scene.hpp"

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

  EglOptions egl;
  egl.kind = o.egl == "pbuffer" ? EglSurfaceKind::pbuffer : EglSurfaceKind::surfaceless;
  egl.width = size->x;
  egl.height = size->y;
  auto device = create_egl_device(egl);
  if (!device) return std::fprintf(stderr, "berann-nav: %s\n", device.error().message.c_str()), 3;
  RendererOptions ropt;
  ropt.measure_gpu_time = true;  // frames.csv and the benchmarks report GPU time
  ropt.size = *size;
  ropt.lut_resolution = o.lut;
  auto renderer = Renderer::create(ropt);
  if (!renderer)
    return std::fprintf(stderr, "berann-nav: %s\n", renderer.error().message.c_str()), 3;

  nav::NavScene scene;
  if (o.scene.empty()) {
    scene = nav::upload_procedural_scene(o.seed, **renderer);
  } else {
    auto pack = nav::upload_scene_pack(o.scene, o.loa, **renderer);
    if (!pack) return std::fprintf(stderr, "berann-nav: %s\n", pack.error().message.c_str()), 2;
    scene = std::move(pack).value();
  }
  BERANN_LOG_INFO("scene: %s, %zu vertices; %s", scene.description.c_str(),
                  (*renderer)->vertex_count(), (*device)->description().c_str());
  // The procedural city's path runs east along the street at y = -52 m; a pack's runs south
  // to north through the middle.
  std::unique_ptr<nav::CameraPath> path =
      o.scene.empty()
          ? nav::straight_path({-900.0, -52.0, 0.0}, std::numbers::pi / 2.0, o.speed_mps)
          : nav::scene_path(scene, o.speed_mps);
  if (!o.drive.empty()) {
    auto drive = nav::drive_path(o.drive, scene.origin, scene.ground_z_m);
    if (!drive) return std::fprintf(stderr, "berann-nav: %s\n", drive.error().message.c_str()), 2;
    path = std::move(drive).value();
  }

  std::ofstream csv(o.out + "/frames.csv");
  csv << "frame,t_s,view_angle_deg,pose,cpu_ms,gpu_ms,frame_ms,meshes_drawn,meshes_culled,"
         "triangles\n";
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
    nav::PathPose pose;
    if (!path->pose_at(t, pose)) break;
    const double alpha =
        o.frames > 1 ? sweep_from + (sweep_to - sweep_from) * i / (o.frames - 1) : sweep_from;
    pose.target_enu.z = scene.ground_height_at(glm::dvec2(pose.target_enu));
    FrameParams frame;
    frame.camera = chase_camera(pose.target_enu, pose.compass_rad, Degrees(alpha), *size);
    frame.config = panorama::interpolate(*presets, Degrees(alpha));
    frame.mode = *mode;
    frame.ground_z_m = scene.ground_z_m;
    auto stats = (*renderer)->draw(frame);
    if (!stats)
      return std::fprintf(stderr, "berann-nav: frame %d: %s\n", i, stats.error().message.c_str()),
             4;
    const double total = stats->cpu_ms + stats->gpu_ms;
    frame_ms.push_back(total);
    ++rendered;
    csv << i << ',' << (t - path->start_time_s()) << ',' << alpha << ',' << pose.status << ','
        << stats->cpu_ms << ',' << stats->gpu_ms << ',' << total << ',' << stats->meshes_drawn
        << ',' << stats->meshes_culled << ',' << stats->triangles_drawn << '\n';
    if (auto st = (*renderer)->present(**device); !st.ok())
      return std::fprintf(stderr, "berann-nav: %s\n", st.error().message.c_str()), 4;
    if (o.png_every > 0 && i % o.png_every == 0) {
      char name[64];
      std::snprintf(name, sizeof name, "/frame_%04d.png", i);
      if (auto st = write_png(o.out + name, (*renderer)->read_color()); !st.ok())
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
  app.add_option("--view-angle", o.view_angle_deg, "camera view angle, degrees below the horizon")
      ->capture_default_str();
  app.add_option("--sweep", o.sweep, "view angle sweep FROM:TO over the frames");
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
  try {
    return run(o);
  } catch (const std::exception& e) {  // a library that throws on bad input: report, do not abort
    std::fprintf(stderr, "berann-nav: unexpected error: %s\n", e.what());
    return 5;
  }
}
