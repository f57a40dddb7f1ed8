#include "nav_startup.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include <berann/scene/scene_pack.hpp>
#include <berann/view/navigation_view.hpp>
#include "memory/huge_pages.hpp"

namespace berann::nav {

double ms_since_start() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() -
                                                   program_start_time())
      .count();
}

double peak_rss_mb() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);)
    if (line.rfind("VmHWM:", 0) == 0) return std::strtod(line.c_str() + 6, nullptr) / 1024.0;
  return 0.0;
}

glm::dvec2 start_of_pack_path(const Scene& index) {
  return suggested_start_of(index) - glm::dvec2(0.0, 300.0);
}

std::future<ReadPack> read_pack_async(std::string dir, std::string loa, bool start_known,
                                      double radius_m) {
  return std::async(
      std::launch::async, [dir = std::move(dir), loa = std::move(loa), start_known, radius_m] {
        ReadPack r{load_scene_index(dir), {}};
        r.index_ms = r.near_ms = ms_since_start();
        if (r.index && start_known) {
          r.near = prefetch_near_tiles(dir, *r.index, start_of_pack_path(*r.index), radius_m, loa);
          r.near_ms = ms_since_start();
        }
        return r;
      });
}

void print_startup(const StartupSteps& s, const TileStats& tiles, double frame_start_ms,
                   double frame_end_ms) {
  const double written_ms = ms_since_start();
  std::printf(
      "berann-nav: first frame %.1f ms after start (%zu tiles resident, %zu near "
      "left out; %zu read in %.1f ms, decoded in %.1f ms, %zu of them before the view)\n",
      written_ms, tiles.resident, tiles.near_missing, tiles.decoded, tiles.read_ms, tiles.decode_ms,
      tiles.prefetched);
  std::printf(
      "berann-nav: start-up steps (ms after start): display %.1f, view %.1f, scene index "
      "%.1f (read by %.1f, near tiles by %.1f on its own thread), route and inputs %.1f, "
      "frame drawn from %.1f to %.1f, written %.1f; heap on %s pages\n",
      s.output_ms, s.view_ms, s.scene_ms, s.index_read_ms, s.prefetch_ms, s.route_ms,
      frame_start_ms, frame_end_ms, written_ms, heap_on_huge_pages() ? "huge" : "4 KiB");
  std::fflush(stdout);
}

}  // namespace berann::nav
