#include "nav_options.hpp"

#include <cmath>
#include <cstdio>
#include <ctime>

namespace berann::nav {
namespace {

void add_video_options(CLI::App& app, VideoOptions& v) {
  app.add_option("--video", v.path,
                 "also encode the frames to a video (.mp4, .mkv) at the drive's time (FFmpeg)");
  app.add_option("--video-encoder", v.encoder, "FFmpeg video encoder")->capture_default_str();
  app.add_option("--video-crf", v.crf, "encoder quality (libx264: 0 best .. 51 worst)")
      ->capture_default_str()
      ->check(CLI::Range(0, 51));
}

}  // namespace

void add_nav_options(CLI::App& app, NavOptions& o) {
  app.add_option("--preset", o.preset, "panorama preset set (JSON)")->capture_default_str();
  app.add_option("--view-angle", o.view_angle_deg,
                 "fixed camera view angle, degrees below the horizon (overrides the policy)");
  app.add_option("--sweep", o.sweep,
                 "view angle sweep FROM:TO over the frames (overrides the policy)");
  app.add_option("--policy", o.policy, "view-angle policy (JSON)")->capture_default_str();
  app.add_option("--style", o.style, "relevance style (JSON), or none")->capture_default_str();
  app.add_option("--map-style", o.map_style,
                 "map style (JSON): kind colours, edges, tree signatures, hachures; or none")
      ->capture_default_str();
  app.add_option("--labels", o.labels, "street label and landmark style (JSON), or none")
      ->capture_default_str();
  app.add_option("--route", o.route,
                 "route to highlight (GPX/GeoJSON); default: the drive folder's route.gpx");
  app.add_flag("!--no-metrics", o.metrics, "skip the per-frame metrics read-back");
  app.add_option("--size", o.size, "frame size WxH (default: the profile's)")
      ->capture_default_str();
  app.add_option("--profile", o.profile,
                 "display profile: car (1280x720 landscape) or phone (portrait 1080x2340, or "
                 "--size 720x1600; touch-sized picking, frames drawn only when something changes)")
      ->capture_default_str();
  app.add_option("--frames", o.frames, "frames to render (live: no limit unless given)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--png-every", o.png_every, "write every k-th frame as PNG (0: none)")
      ->capture_default_str();
  app.add_option("--out", o.out, "output folder")->capture_default_str();
  app.add_option("--daylight", o.daylight,
                 "palette: auto (light sensor, else the sun at --utc, else day), day or night")
      ->capture_default_str();
  app.add_option("--utc", o.utc,
                 "UTC time of the first frame, YYYY-MM-DDTHH:MM:SSZ or seconds since 1970 (the "
                 "sun decides day or night where the scene is geographic)");
  app.add_option("--mode", o.mode,
                 "bend evaluation: lut, arcs (analytic) or off (plain perspective)")
      ->capture_default_str();
  app.add_option("--lut", o.lut, "curve LUT texels")->capture_default_str();
  app.add_option("--egl", o.egl, "EGL surface: surfaceless or pbuffer")->capture_default_str();
  app.add_option("--window", o.window,
                 "where frames go: none (offscreen, --egl), wayland (a window on the running "
                 "compositor, paced by its frame callbacks) or kms (a bare display, page flips on "
                 "vblank)")
      ->capture_default_str();
  app.add_flag("--fullscreen", o.fullscreen, "--window wayland: ask for the whole output");
  app.add_option("--drm-device", o.drm_device,
                 "--window kms: the DRM card (default: the first of /dev/dri/card* that opens)");
  app.add_option("--seed", o.seed, "procedural scene seed")->capture_default_str();
  app.add_option("--scene", o.scene,
                 "scene pack folder (berann-bake); default: the procedural city");
  app.add_option("--drive", o.drive,
                 "drive folder to replay (drive.nmea, drive.candump, vehicle.dbc, vehicle.json)");
  app.add_option("--loa", o.loa,
                 "one level of abstraction for a pack's buildings near the car (G0, G1, G2), "
                 "the pack's coarsest past the bend start; default: the presets' stylization "
                 "zones (G0 near, coarser far)");
  app.add_option("--gpu-budget-mb", o.gpu_budget_mb,
                 "tile streaming: MiB of uploaded tiles (default 96)")
      ->check(CLI::PositiveNumber);
  app.add_option("--cpu-budget-mb", o.cpu_budget_mb,
                 "tile streaming: MiB of decoded tiles waiting for upload (default 32)")
      ->check(CLI::PositiveNumber);
  app.add_option("--upload-mb", o.upload_mb,
                 "tile streaming: MiB uploaded per frame beyond the near tiles (default 3)")
      ->check(CLI::PositiveNumber);
  app.add_flag("--sync-tiles", o.sync_tiles,
               "every tile a frame wants is read before it draws (stills; no streaming)");
  app.add_option("--speed", o.speed_mps, "speed along the straight path (m/s)")
      ->capture_default_str();
  app.add_option("--realtime", o.realtime,
                 "follow the wall clock at this rate (1 = real time; 0 = as fast as possible)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--fps", o.fps,
                 "frames per second: of the simulated clock, or live the wall-clock pace")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--duration", o.duration_s, "stop after this many seconds of wall time")
      ->check(CLI::PositiveNumber);
  // Live input (any of --gnss, --can, --can-fd selects it): paced by the wall clock at --fps.
  app.add_option("--gnss", o.live.gnss_device, "live: GNSS receiver tty (NMEA 0183)");
  app.add_option("--gpsd", o.live.gpsd,
                 "live: GNSS from gpsd's socket, HOST:PORT (localhost:2947), instead of --gnss");
  app.add_option("--baud", o.live.gnss_baud, "live: GNSS baud rate")->capture_default_str();
  app.add_option("--can", o.live.can_interface, "live: SocketCAN interface (e.g. can0)");
  app.add_option("--can-fd", o.live.can_fd,
                 "live: an open SocketCAN-style descriptor to read CAN frames from (tests)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--gpio-chip", o.live.gpio_chip, "live: GPIO chip (name, path or number)");
  app.add_option("--gpio-lines", o.gpio_lines,
                 "live: GPIO line offsets, e.g. day_night=17,reverse=27:low,view=22");
  app.add_option("--vehicle", o.live.vehicle_path, "live: vehicle profile (vehicle.json)");
  app.add_option("--dbc", o.live.dbc_path, "live: the vehicle's DBC (with --vehicle)");
  add_video_options(app, o.video);
}

void note_given_options(const CLI::App& app, NavOptions& o) {
  o.frames_given = app.count("--frames") > 0;
  o.size_given = app.count("--size") > 0;
  o.fixed_angle = app.count("--view-angle") > 0 || app.count("--sweep") > 0;
}

Result<glm::ivec2> parse_size(const std::string& s) {
  int w = 0, h = 0;
  char x = 0;
  if (std::sscanf(s.c_str(), "%d%c%d", &w, &x, &h) != 3 || (x != 'x' && x != 'X') || w <= 0 ||
      h <= 0)
    return Error{"--size " + s + ": expected WxH, e.g. 1280x720"};
  return glm::ivec2(w, h);
}

Result<double> parse_utc(const std::string& s) {
  char* end = nullptr;
  const double seconds = std::strtod(s.c_str(), &end);
  if (end != s.c_str() && *end == '\0' && std::isfinite(seconds)) return seconds;
  std::tm tm{};
  int consumed = 0;
  if (std::sscanf(s.c_str(), "%4d-%2d-%2d%*1[T ]%2d:%2d:%2d%n", &tm.tm_year, &tm.tm_mon,
                  &tm.tm_mday, &tm.tm_hour, &tm.tm_min, &tm.tm_sec, &consumed) == 6 &&
      (s.c_str()[consumed] == '\0' ||
       (s.c_str()[consumed] == 'Z' && s.c_str()[consumed + 1] == '\0')) &&
      tm.tm_mon >= 1 && tm.tm_mon <= 12 && tm.tm_mday >= 1 && tm.tm_mday <= 31 &&
      tm.tm_hour <= 23 && tm.tm_min <= 59 && tm.tm_sec <= 60) {
    tm.tm_year -= 1900;
    tm.tm_mon -= 1;
    return double(timegm(&tm));
  }
  return Error{"--utc " + s + ": expected YYYY-MM-DDTHH:MM:SSZ or seconds since 1970"};
}

Result<BendMode> parse_mode(const std::string& s) {
  if (s == "lut") return BendMode::lut;
  if (s == "arcs") return BendMode::arcs;
  if (s == "off" || s == "plain") return BendMode::off;
  return Error{"--mode " + s + ": expected lut, arcs or off"};
}

std::size_t mib_to_bytes(double mb) {
  return std::size_t(mb * 1024.0 * 1024.0);
}

}  // namespace berann::nav
