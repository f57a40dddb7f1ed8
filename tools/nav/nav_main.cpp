// berann-nav: the runtime executable. Renders a camera path over a scene headless (EGL
// surfaceless by default) and writes PNG frames, frames.csv and a one-line summary.
#include <CLI/CLI.hpp>
#include <chrono>
#include <climits>
#include <cmath>
#include <csignal>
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
#include <berann/pose/input_sources.hpp>
#include <berann/view/display_profile.hpp>
#include <berann/view/navigation_view.hpp>
#include "egl/egl_device.hpp"
#include "memory/heap_trim.hpp"
#include "memory/huge_pages.hpp"
#include "nav_live.hpp"
#include "nav_options.hpp"
#include "nav_paths.hpp"
#include "nav_startup.hpp"
#include "nav_video.hpp"
#include "nav_window.hpp"

namespace {

using namespace berann;

using Clock = std::chrono::steady_clock;
// SIGINT/SIGTERM end a live run after the frame in progress (the summary is still written).
volatile std::sig_atomic_t g_stop_requested = 0;
void request_stop(int) {
  g_stop_requested = 1;
}

// Closes the --video file and says what it holds; exit code 4 where the encoder or file fails.
int finish_video(nav::VideoWriter& video, const std::string& path) {
  if (auto st = video.finish(); !st.ok())
    return std::fprintf(stderr, "berann-nav: %s\n", st.error().message.c_str()), 4;
  const nav::VideoCounts& c = video.counts();
  std::printf("berann-nav: video %s: %llu frames (%llu dropped: same millisecond), %llu bytes\n",
              path.c_str(), static_cast<unsigned long long>(c.frames),
              static_cast<unsigned long long>(c.frames_dropped),
              static_cast<unsigned long long>(c.bytes));
  return 0;
}

int run(const nav::NavOptions& o) {
  auto size = nav::parse_size(o.size);
  if (!size) return std::fprintf(stderr, "berann-nav: %s\n", size.error().message.c_str()), 2;
  if (!o.size_given) {  // the profile's own size
    auto p = display_profile(o.profile);
    if (!p) return std::fprintf(stderr, "berann-nav: --%s\n", p.error().message.c_str()), 2;
    size = p->size;
  }
  auto mode = nav::parse_mode(o.mode);
  if (!mode) return std::fprintf(stderr, "berann-nav: %s\n", mode.error().message.c_str()), 2;
  double sweep_from = o.view_angle_deg, sweep_to = o.view_angle_deg;
  if (!o.sweep.empty() && std::sscanf(o.sweep.c_str(), "%lf:%lf", &sweep_from, &sweep_to) != 2)
    return std::fprintf(stderr, "berann-nav: --sweep %s: expected FROM:TO degrees\n",
                        o.sweep.c_str()),
           2;
  const bool live = !o.live.gnss_device.empty() || !o.live.gpsd.empty() ||
                    !o.live.can_interface.empty() || o.live.can_fd >= 0;
  if (live && !o.drive.empty())
    return std::fprintf(
               stderr,
               "berann-nav: --drive replays a recording, --gnss/--gpsd/--can/--can-fd read live "
               "input: give one\n"),
           2;
  nav::LiveOptions live_options = o.live;
  live_options.route_path = o.route;
  if (!o.gpio_lines.empty()) {
    auto lines = nav::parse_gpio_lines(o.gpio_lines);
    if (!lines) return std::fprintf(stderr, "berann-nav: %s\n", lines.error().message.c_str()), 2;
    live_options.gpio_lines = std::move(lines).value();
  }
  auto presets = panorama::load_preset_set(o.preset);
  if (!presets) return std::fprintf(stderr, "berann-nav: %s\n", presets.error().message.c_str()), 2;
  if (auto st = make_directories(o.out); !st.ok())
    return std::fprintf(stderr, "berann-nav: %s\n", st.error().message.c_str()), 2;

  auto policy = load_view_policy(o.policy);
  if (!policy) return std::fprintf(stderr, "berann-nav: %s\n", policy.error().message.c_str()), 2;

  // The pack's index is read on another thread while the display and the view come up, and
  // where the car's start is known from it (no drive, no live input: the suggested start),
  // the tiles near it are decoded there too.
  std::future<nav::ReadPack> pack;
  if (!o.scene.empty())
    pack = nav::read_pack_async(o.scene, o.loa, o.drive.empty() && !live,
                                TileStreamingOptions{}.choice.near_radius_m);

  nav::NavOutput::Options out_options;
  out_options.kind = o.window;
  out_options.egl.kind = o.egl == "pbuffer" ? EglSurfaceKind::pbuffer : EglSurfaceKind::surfaceless;
  out_options.egl.width = size->x;
  out_options.egl.height = size->y;
  out_options.size = *size;
  out_options.fullscreen = o.fullscreen;
  out_options.drm_device = o.drm_device;
  int output_exit = 0;
  auto output = nav::NavOutput::open(out_options, output_exit);
  if (!output)
    return std::fprintf(stderr, "berann-nav: %s\n", output.error().message.c_str()), output_exit;
  GpuDevice& device = (*output)->device();
  nav::StartupSteps startup;
  startup.output_ms = nav::ms_since_start();
  // A KMS display draws at its mode's size unless --size says otherwise.
  if (o.window == "kms" && !o.size_given) size = device.surface_size();
  std::unique_ptr<nav::VideoWriter> video;
  if (!o.video.path.empty()) {
    auto v = nav::VideoWriter::open(o.video, *size, o.fps);
    if (!v) return std::fprintf(stderr, "berann-nav: %s\n", v.error().message.c_str()), 2;
    video = std::move(v).value();
  }

  ViewOptions vo;
  vo.lut_resolution = o.lut;
  vo.mode = *mode;
  vo.measure_gpu_time = true;  // frames.csv reports GPU time
  vo.metrics = o.metrics;
  vo.presets = std::move(presets).value();
  vo.policy = std::move(policy).value();
  if (o.gpu_budget_mb > 0.0) vo.tiles.gpu_budget_bytes = nav::mib_to_bytes(o.gpu_budget_mb);
  if (o.cpu_budget_mb > 0.0) vo.tiles.cpu_budget_bytes = nav::mib_to_bytes(o.cpu_budget_mb);
  if (o.upload_mb > 0.0) vo.tiles.upload_bytes_per_frame = nav::mib_to_bytes(o.upload_mb);
  vo.tiles.synchronous = o.sync_tiles;
  if (o.style != "none") {
    auto style = load_relevance_style(o.style);
    if (!style) return std::fprintf(stderr, "berann-nav: %s\n", style.error().message.c_str()), 2;
    vo.relevance = std::move(style).value();
  }
  if (o.map_style != "none") {
    auto map = load_map_style(o.map_style);
    if (!map) return std::fprintf(stderr, "berann-nav: %s\n", map.error().message.c_str()), 2;
    vo.map_style = std::move(map).value();
  }
  if (o.labels != "none") {
    auto labels = load_label_style(o.labels);
    if (!labels) return std::fprintf(stderr, "berann-nav: %s\n", labels.error().message.c_str()), 2;
    vo.labels = std::move(labels).value();
  }
  if (o.daylight != "auto" && o.daylight != "day" && o.daylight != "night")
    return std::fprintf(stderr, "berann-nav: --daylight %s: expected auto, day or night\n",
                        o.daylight.c_str()),
           2;
  std::optional<double> utc0;
  if (!o.utc.empty()) {
    auto u = nav::parse_utc(o.utc);
    if (!u) return std::fprintf(stderr, "berann-nav: %s\n", u.error().message.c_str()), 2;
    utc0 = *u;
  }
  auto profile = display_profile(o.profile, *size);
  if (!profile)
    return std::fprintf(stderr, "berann-nav: --%s\n", profile.error().message.c_str()), 2;
  apply_display_profile(*profile, vo);
  auto view = NavigationView::create(device, vo);
  if (!view) return std::fprintf(stderr, "berann-nav: %s\n", view.error().message.c_str()), 3;
  if (o.daylight != "auto") (*view)->set_night_override(o.daylight == "night");
  startup.view_ms = nav::ms_since_start();
  bool light_sensor = false;  // live, with a day_night GPIO line: the sensor decides
  for (const GpioLineConfig& l : live_options.gpio_lines)
    light_sensor = light_sensor || l.role == GpioLine::day_night;

  std::string description;
  if (o.scene.empty()) {
    (*view)->load_procedural_city(o.seed);
    description = "procedural city (seed " + std::to_string(o.seed) + ")";
  } else {
    nav::ReadPack read = pack.get();
    startup.index_read_ms = read.index_ms;
    startup.prefetch_ms = read.near_ms;
    if (!read.index)
      return std::fprintf(stderr, "berann-nav: %s\n", read.index.error().message.c_str()), 2;
    if (auto st = (*view)->load_scene_pack(o.scene, std::move(read.index).value(), o.loa,
                                           std::move(read.near));
        !st.ok())
      return std::fprintf(stderr, "berann-nav: %s\n", st.error().message.c_str()), 2;
    description = "scene pack " + o.scene + " (" + (o.loa.empty() ? "zones" : o.loa) + ", " +
                  std::to_string((*view)->scene().features.size()) + " features, " +
                  std::to_string((*view)->scene().tiles.size()) + " tiles streamed)";
  }
  startup.scene_ms = nav::ms_since_start();
  BERANN_LOG_INFO("scene: %s, %zu vertices; %s", description.c_str(),
                  (*view)->renderer().vertex_count(), device.description().c_str());
  // The procedural city's path runs east along the street at y = -52 m; a pack's runs north
  // through where its features are.
  std::unique_ptr<nav::VehiclePath> path =
      o.scene.empty()
          ? nav::straight_path({-900.0, -52.0, 0.0}, std::numbers::pi / 2.0, o.speed_mps)
          : nav::straight_path(glm::dvec3(nav::start_of_pack_path((*view)->scene()),
                                          (*view)->suggested_start_enu().z),
                               0.0, o.speed_mps);
  if (!o.drive.empty()) {
    auto drive = nav::drive_path(o.drive, (*view)->origin(), o.route);
    if (!drive) return std::fprintf(stderr, "berann-nav: %s\n", drive.error().message.c_str()), 2;
    path = std::move(drive).value();
  }
  nav::LivePath* live_path = nullptr;  // the live path's pose and counts, for frames.csv
  if (live) {
    auto input = nav::live_path(live_options, (*view)->origin());
    if (!input) return std::fprintf(stderr, "berann-nav: %s\n", input.error().message.c_str()), 2;
    live_path = input->get();
    path = std::move(input).value();
    std::signal(SIGINT, request_stop);
    std::signal(SIGTERM, request_stop);
  }
  std::optional<Route> route = path->route();
  if (!route && !o.route.empty()) {  // a drive or live path has loaded it already
    auto r = load_route(o.route);
    if (!r) return std::fprintf(stderr, "berann-nav: %s\n", r.error().message.c_str()), 2;
    route = std::move(r).value();
  }
  if (route) {
    if (auto st = (*view)->set_route(*route); !st.ok())
      return std::fprintf(stderr, "berann-nav: %s\n", st.error().message.c_str()), 2;
  }

  startup.route_ms = nav::ms_since_start();
  std::ofstream csv(o.out + "/frames.csv");
  csv << "frame,t_s,view_angle_deg,view_mode,pose,speed_mps,route_s_m,cpu_ms,view_cpu_ms,"
         "draw_list_ms,gpu_ms,"
         "frame_ms,meshes_drawn,meshes_culled,triangles,route_visible_px,sky_share,"
         "landmarks_visible,pose_e_m,pose_n_m,night,drawn,tiles_wanted,tiles_resident,tiles_queued,"
         "tiles_uploaded,tiles_decoded,tiles_failed,tiles_evicted,tile_gpu_mb,tile_read_ms,"
         "tile_update_ms,frame_wall_ms\n";
  std::vector<double> frame_ms;
  int rendered = 0;
  std::uint64_t skipped = 0;  // --profile phone: frames that showed nothing new
  // A skipped frame in a paced run (a window, live, real time) waits for the next tick
  // instead of spinning: that is the battery saved.
  nav::FramePacer idle(steady_now_s(), o.fps);
  TileStats last_tiles;
  // As fast as possible (frame i at i / fps), or in real time from the wall clock.
  // Live input: frames paced by the steady clock the sources stamp with.
  ReplayClock clock(path->start_time_s(), o.realtime);
  nav::FramePacer pacer(path->start_time_s(), o.fps);
  nav::FollowLog follow;
  // A live run or a window runs until stopped (or closed) unless --frames is given.
  const bool open_ended = (live || (*output)->windowed()) && !o.frames_given;
  const int frames = open_ended ? INT_MAX : o.frames;
  if ((*output)->windowed()) {
    std::signal(SIGINT, request_stop);
    std::signal(SIGTERM, request_stop);
  }
  // The heap trimmed where it has grown (heap_trim.hpp): hours of frames must not ratchet it up.
  HeapTrimmer heap;
  const auto wall0 = std::chrono::steady_clock::now();
  for (int i = 0; i < frames && !g_stop_requested; ++i) {
    const Result<bool> due = (*output)->next_frame(g_stop_requested);  // a window's pace
    if (!due) return std::fprintf(stderr, "berann-nav: %s\n", due.error().message.c_str()), 4;
    if (!*due) break;
    const double paced_s = live ? pacer.next() : 0.0;  // the steady clock
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    if (o.duration_s > 0.0 && wall_s >= o.duration_s) break;
    const double t = live               ? paced_s
                     : o.realtime > 0.0 ? clock.drive_time_s(wall_s)
                                        : path->start_time_s() + i / o.fps;
    if (!path->step(t, **view)) break;
    if (utc0) (*view)->set_utc_time(*utc0 + (t - path->start_time_s()));
    if (live_path && light_sensor) (*view)->set_light_sensor(live_path->pose().night);
    if (o.fixed_angle) {
      const double alpha =
          o.frames > 1 ? sweep_from + (sweep_to - sweep_from) * i / (o.frames - 1) : sweep_from;
      (*view)->set_view_angle_override(Degrees(alpha));
    }
    const auto frame_start = Clock::now();
    const double frame_start_ms = i == 0 ? nav::ms_since_start() : 0.0;
    auto stats = (*view)->render_frame(t);
    if (!stats)
      return std::fprintf(stderr, "berann-nav: frame %d: %s\n", i, stats.error().message.c_str()),
             4;
    const FrameStats& r = stats->render;
    last_tiles = stats->tiles;
    const double total = r.cpu_ms + r.gpu_ms;
    if (stats->drawn) frame_ms.push_back(total);
    skipped = stats->frames.skipped;
    ++rendered;
    csv << i << ',' << (t - path->start_time_s()) << ',' << stats->view_angle.value << ','
        << to_string(stats->view_mode) << ',' << stats->pose_status << ',' << stats->speed_mps
        << ',' << stats->route_progress_m << ',' << r.cpu_ms << ',' << stats->view_cpu_ms << ','
        << r.draw_list_ms << ',' << r.gpu_ms << ',' << total << ',' << r.meshes_drawn << ','
        << r.meshes_culled << ',' << r.triangles_drawn << ',' << stats->metrics.route_visible_px
        << ',' << stats->metrics.sky_share << ',' << stats->metrics.landmarks_visible << ',';
    if (live_path && live_path->pose().valid()) {
      const glm::dvec2 p = live_path->pose().display_pos_enu();
      csv << p.x << ',' << p.y;
      follow.add(stats->camera, live_path->pose());
    } else {
      csv << ',';
    }
    const TileStats& tiles = stats->tiles;
    csv << ',' << stats->night << ',' << stats->drawn << ',' << tiles.wanted << ','
        << tiles.resident << ',' << tiles.queued << ',' << tiles.uploaded << ',' << tiles.decoded
        << ',' << tiles.failed << ',' << tiles.evicted << ',' << tiles.gpu_bytes / (1024.0 * 1024.0)
        << ',' << tiles.read_ms << ',' << tiles.update_ms << ',';
    const auto frame_end = Clock::now();
    if (auto st = (*view)->present(); !st.ok())
      return std::fprintf(stderr, "berann-nav: %s\n", st.error().message.c_str()), 4;
    heap.after_frame(steady_now_s());  // a trim, when one is due, counts in the frame
    csv << std::chrono::duration<double, std::milli>(Clock::now() - frame_start).count() << '\n';
    if (!stats->drawn && !live && ((*output)->windowed() || o.realtime > 0.0)) idle.next();
    if (video) {
      if (auto st = video->add_frame((*view)->read_color(), t); !st.ok())
        return std::fprintf(stderr, "berann-nav: %s\n", st.error().message.c_str()), 4;
    }
    if (o.png_every > 0 && i % o.png_every == 0) {
      char name[64];
      std::snprintf(name, sizeof name, "/frame_%04d.png", i);
      if (auto st = write_png(o.out + name, (*view)->read_color()); !st.ok())
        return std::fprintf(stderr, "berann-nav: %s\n", st.error().message.c_str()), 4;
    }
    if (i == 0)
      nav::print_startup(
          startup, stats->tiles, frame_start_ms,
          frame_start_ms +
              std::chrono::duration<double, std::milli>(frame_end - frame_start).count());
  }
  const double med = median(frame_ms), p99 = percentile(frame_ms, 99.0);
  std::printf("berann-nav: %d frames %dx%d mode=%s: median %.2f ms, p99 %.2f ms, %.1f fps -> %s\n",
              rendered, size->x, size->y, o.mode.c_str(), med, p99, med > 0.0 ? 1000.0 / med : 0.0,
              o.out.c_str());
  if (vo.skip_unchanged_frames)
    std::printf(
        "berann-nav: profile %s (%.0f dpi, pick radius %.0f px): %llu frames drawn, %llu "
        "skipped (nothing visible changed)\n",
        profile->name.c_str(), profile->dpi, profile->pick_radius_px(),
        static_cast<unsigned long long>(rendered - skipped),
        static_cast<unsigned long long>(skipped));
  if (const HeapTrimCounts& h = heap.counts(); h.trims > 0)
    std::printf("berann-nav: heap trimmed %llu times, %.2f ms each (at most %.2f ms)\n",
                static_cast<unsigned long long>(h.trims), h.total_ms / double(h.trims), h.max_ms);
  if (live_path)
    std::printf("berann-nav: %s; %s\n", live_path->summary().c_str(), follow.summary().c_str());
  if (!o.scene.empty() && rendered > 0) {
    const TileStats& t = last_tiles;
    std::printf(
        "berann-nav: tiles: %zu resident (%.1f MiB), %zu decoded, %zu failed, %zu "
        "retried, %zu evicted; read %.1f MiB in %.1f ms\n",
        t.resident, t.gpu_bytes / (1024.0 * 1024.0), t.decoded, t.failed, t.retried, t.evicted,
        t.bytes_read / (1024.0 * 1024.0), t.read_ms);
  }
  if (const std::string w = (*output)->summary(); !w.empty())
    std::printf("berann-nav: %s\n", w.c_str());
  std::printf("berann-nav: peak RSS %.1f MB\n", nav::peak_rss_mb());
  if (video) return finish_video(*video, o.video.path);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  use_huge_pages_for_the_heap(argv);  // may execute berann-nav again, once (huge_pages.hpp)
  keep_freed_heap_for_frames();       // the frame loop trims it
  CLI::App app{"berann-nav: multi-perspective 3D panorama navigation display (headless)"};
  nav::NavOptions o;
  nav::add_nav_options(app, o);
  CLI11_PARSE(app, argc, argv);
  nav::note_given_options(app, o);
  try {
    return run(o);
  } catch (const std::exception& e) {  // a library that throws on bad input: report, do not abort
    std::fprintf(stderr, "berann-nav: unexpected error: %s\n", e.what());
    return 5;
  }
}
