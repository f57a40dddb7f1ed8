// berann-nav's command line: its options with their defaults, and the parsers of the values
// that CLI11 does not check itself (a size, a UTC time, a bend mode). Errors name the option.
#pragma once

#include <CLI/CLI.hpp>
#include <cstddef>
#include <cstdint>
#include <string>

#include <glm/vec2.hpp>

#include <berann/core/result.hpp>
#include <berann/render/bend_mode.hpp>
#include "nav_live.hpp"
#include "nav_video.hpp"

namespace berann::nav {

struct NavOptions {
  std::string preset = "routes/presets/view_angle_table.json";
  double view_angle_deg = 25.0;
  std::string sweep;  // "A:B": view angle from A to B over the frames
  std::string size = "1280x720";
  std::string profile = "car";  // car or phone (display_profile.hpp)
  int frames = 60;
  int png_every = 1;  // write every k-th frame as PNG (0 = none)
  std::string out = "out/nav";
  std::string mode = "lut";
  int lut = 256;
  std::string egl = "surfaceless";
  std::string window = "none";  // none (offscreen), wayland or kms
  bool fullscreen = false;      // --window wayland: the whole output
  std::string drm_device;       // --window kms: the card; empty: the first that opens
  double speed_mps = 14.0;
  double fps = 30.0;      // simulated clock: frame i is at t = start + i / fps
  double realtime = 0.0;  // > 0: the path's clock follows the wall clock at this rate
  std::uint64_t seed = 1;
  std::string scene;  // scene pack folder; empty = the procedural city
  std::string loa;    // empty: the presets' stylization zones
  std::string drive;  // drive folder (berann-sim or recorded); empty = a straight path
  std::string route;  // route file (GPX/GeoJSON); default: the drive folder's route.gpx
  std::string policy = "routes/presets/view_policy.json";
  std::string style = "routes/styles/relevance.json";  // relevance styles; "none": off
  std::string map_style = "routes/styles/map.json";    // map colours and patterns; "none": off
  std::string labels = "routes/styles/labels.json";    // street labels, landmarks; "none": off
  bool fixed_angle = false;  // --view-angle or --sweep given: override the policy
  bool metrics = true;
  double duration_s = 0.0;  // > 0: stop after this much wall time
  bool frames_given = false;
  bool size_given = false;
  LiveOptions live;               // --gnss, --can/--can-fd, --gpio-*, --vehicle, --dbc
  std::string gpio_lines;         // "day_night=N,reverse=N,view=N"
  std::string daylight = "auto";  // auto, day or night
  std::string utc;                // the UTC time of the first frame (the sun); empty: none
  double gpu_budget_mb = 0.0;     // tile streaming budgets (0: TileStreamingOptions' default)
  double cpu_budget_mb = 0.0;
  double upload_mb = 0.0;  // per frame
  bool sync_tiles = false;
  VideoOptions video;  // --video: the frames as a video at the drive's time
};

// Every option on `app`, bound to `o`.
void add_nav_options(CLI::App& app, NavOptions& o);
// After parsing: which options were given (the defaults that depend on it).
void note_given_options(const CLI::App& app, NavOptions& o);

Result<glm::ivec2> parse_size(const std::string& s);
// "2026-12-16T17:30:00Z" (or without the Z, or with a space) or seconds since 1970, as UTC.
Result<double> parse_utc(const std::string& s);
Result<BendMode> parse_mode(const std::string& s);
std::size_t mib_to_bytes(double mb);

}  // namespace berann::nav
