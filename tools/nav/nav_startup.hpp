// berann-nav's start-up: its clock (from the program's first main(), a re-exec included), the
// steps it reports, and the pack read beside the display: the index, and where the car's start
// is known from it, the tiles near it (docs/view.md, "A fast start").
#pragma once

#include <future>
#include <string>

#include <berann/core/result.hpp>
#include <berann/scene/scene.hpp>
#include <berann/view/tile_streamer.hpp>

namespace berann::nav {

// Milliseconds since the program's first main() (program_start_time, huge_pages.hpp).
double ms_since_start();
// This process's peak resident set (VmHWM, MB): the high-water mark of its own address space,
// not of the one it was forked from (ru_maxrss counts a parent's pages a child inherited).
double peak_rss_mb();

// What the start-up spent its time on: ms_since_start() at each step.
struct StartupSteps {
  double output_ms = 0.0, view_ms = 0.0, scene_ms = 0.0, route_ms = 0.0;
  double index_read_ms = 0.0, prefetch_ms = 0.0;  // on the pack's thread, beside the display
};

// Without a drive, a pack's path starts 300 m south of the suggested start and runs north
// through it.
glm::dvec2 start_of_pack_path(const Scene& index);

struct ReadPack {
  Result<Scene> index;
  PrefetchedTiles near;
  double index_ms = 0.0, near_ms = 0.0;  // when each was ready (ms_since_start)
};
// Reads `dir`'s index on a thread of its own; with `start_known` (no drive, no live input) it
// then decodes the tiles within `radius_m` of start_of_pack_path there too, at `loa`.
std::future<ReadPack> read_pack_async(std::string dir, std::string loa, bool start_known,
                                      double radius_m);

// The two lines after the first frame: when it was written and what its tiles were, and the
// steps (`frame_start_ms`, `frame_end_ms`: when it was drawn).
void print_startup(const StartupSteps& steps, const TileStats& tiles, double frame_start_ms,
                   double frame_end_ms);

}  // namespace berann::nav
