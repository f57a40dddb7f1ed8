// berann-bench scale: what a scene pack's size costs. For each pack (baked once under
// out/bench/scale/packs/, reused while its scene.json stands), berann-nav runs as its own
// process, as a user starts it, driving north from the suggested start over the city:
//   start-up    from the bench's fork to the child's "first frame" line on its stdout (the
//               process start, its dynamic loading and its one re-exec included, to the first
//               frame written), and berann-nav's own figure beside it (from its first main());
//               the median of 5 starts (the drive's and 4 of one frame; quick: 1), its spread
//   peak RSS    berann-nav's own VmHWM ("peak RSS N MB"): the child's ru_maxrss would count the
//               bench's pages it was forked with (a pack baked in this process: ~1 GB)
//   frames      the wall time of render_frame + present per frame (frames.csv frame_wall_ms),
//               median and p99 after the first
//   the hitch   p99 of the frames during which tiles streamed (queued or uploaded) against the
//               p99 of the steady frames of the same run
// Writes scale.csv and scale.png (gnuplot).
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <berann/core/stats.hpp>
#include <berann/scene/scene_pack.hpp>
#include <berann/scene/scene_pack_format.hpp>
#include "bake/bake_pipeline.hpp"
#include "bake/synth/synth_city.hpp"
#include "bench_view_common.hpp"
#include "suites.hpp"

namespace berann::bench {
namespace {

namespace fs = std::filesystem;

struct ScalePack {
  std::string name;
  std::string dir;
};

struct RunResult {
  double startup_ms = 0.0;      // the bench's clock: fork to the first frame's line
  double nav_startup_ms = 0.0;  // berann-nav's: its first main() to the first frame written
  double peak_rss_mb = 0.0;
  std::vector<double> frame_ms, streaming_ms, steady_ms;
  std::size_t max_resident = 0;
  double gpu_mb = 0.0;
};

// Every file of the pack, or its index alone (scene.json and index.bin).
std::size_t dir_bytes(const std::string& dir, bool index_only) {
  std::size_t total = 0;
  std::error_code ec;
  for (const auto& e : fs::recursive_directory_iterator(dir, ec))
    if (e.is_regular_file() && (!index_only || e.path().filename() == scene_pack::kSceneFile ||
                                e.path().filename() == scene_pack::kIndexFile))
      total += e.file_size();
  return total;
}

// Runs `args` (argv[0] the program) as a child; its stdout into `out`.
// `first_frame_ms`: from the fork to the child's "first frame " line (-1: none).
bool run_child(const std::vector<std::string>& args, std::string& out, int& status,
               double& first_frame_ms) {
  int pipe_fd[2];
  if (pipe(pipe_fd) != 0) return false;
  first_frame_ms = -1.0;
  const auto forked = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid < 0) return false;
  if (pid == 0) {
    dup2(pipe_fd[1], STDOUT_FILENO);
    close(pipe_fd[0]);
    close(pipe_fd[1]);
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  close(pipe_fd[1]);
  char buffer[4096];
  ssize_t n = 0;
  while ((n = read(pipe_fd[0], buffer, sizeof buffer)) > 0) {
    out.append(buffer, std::size_t(n));
    if (first_frame_ms < 0.0 && out.find("first frame ") != std::string::npos)
      first_frame_ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - forked)
              .count();
  }
  close(pipe_fd[0]);
  return waitpid(pid, &status, 0) == pid;
}

// frames.csv's columns by name.
std::vector<std::map<std::string, double>> read_frames(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::vector<std::string> names;
  std::vector<std::map<std::string, double>> rows;
  if (!std::getline(in, line)) return rows;
  std::stringstream header(line);
  for (std::string cell; std::getline(header, cell, ',');) names.push_back(cell);
  while (std::getline(in, line)) {
    std::stringstream row(line);
    std::map<std::string, double> values;
    std::size_t k = 0;
    for (std::string cell; std::getline(row, cell, ',') && k < names.size(); ++k)
      values[names[k]] = std::strtod(cell.c_str(), nullptr);
    rows.push_back(std::move(values));
  }
  return rows;
}

// `frames`: 0 for the drive (450 frames; quick: 60), else that many (a start alone).
Result<RunResult> run_nav(const std::string& nav, const ScalePack& pack, const std::string& out,
                          const BenchContext& context, int frames = 0) {
  if (frames <= 0) frames = context.quick ? 60 : 450;
  const std::vector<std::string> args = {
      nav,
      "--scene",
      pack.dir,
      "--frames",
      std::to_string(frames),
      "--fps",
      "15",
      "--speed",
      "30",
      "--png-every",
      "0",
      "--out",
      out,
      "--size",
      std::to_string(context.width) + "x" + std::to_string(context.height)};
  std::string stdout_text;
  int status = 0;
  double forked_to_first_ms = -1.0;
  if (!run_child(args, stdout_text, status, forked_to_first_ms))
    return Error{"scale: could not run " + nav};
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    return Error{"scale: berann-nav on " + pack.dir + " failed (status " + std::to_string(status) +
                 "): " + stdout_text};
  RunResult r;
  const std::size_t rss_at = stdout_text.find("peak RSS ");
  if (rss_at == std::string::npos) return Error{"scale: no peak RSS line from berann-nav"};
  r.peak_rss_mb = std::strtod(stdout_text.c_str() + rss_at + 9, nullptr);
  const std::size_t at = stdout_text.find("first frame ");
  if (at == std::string::npos) return Error{"scale: no start-up line from berann-nav"};
  r.nav_startup_ms = std::strtod(stdout_text.c_str() + at + 12, nullptr);
  r.startup_ms = forked_to_first_ms;
  const auto rows = read_frames(out + "/frames.csv");
  for (std::size_t i = 1; i < rows.size(); ++i) {  // frame 0 is the start-up
    const auto& row = rows[i];
    const double ms = row.at("frame_wall_ms");
    r.frame_ms.push_back(ms);
    const bool streaming = row.at("tiles_queued") > 0 || row.at("tiles_uploaded") > 0;
    (streaming ? r.streaming_ms : r.steady_ms).push_back(ms);
    r.max_resident = std::max(r.max_resident, std::size_t(row.at("tiles_resident")));
    r.gpu_mb = std::max(r.gpu_mb, row.at("tile_gpu_mb"));
  }
  return r;
}

// A pack of the current format (one of an older version is baked again).
bool baked(const std::string& dir) {
  return fs::exists(dir + "/" + scene_pack::kIndexFile);
}

// A synthetic city of about `buildings` buildings (berann-bake synth), baked whole.
void bake_synth(const std::string& work, const std::string& name, std::size_t buildings) {
  const std::string dir = work + "/" + name;
  if (baked(dir)) return;
  std::printf("  scale: baking %s (%zu buildings) ...\n", name.c_str(), buildings);
  std::fflush(stdout);
  bake::SynthOptions options;
  options.target_buildings = buildings;
  auto files = bake::write_synth_city(work + "/" + name + "_src", options);
  if (!files) {
    std::fprintf(stderr, "  scale: %s: %s\n", name.c_str(), files.error().message.c_str());
    return;
  }
  bake::BakeInputs in = bake::synth_city_bake_inputs(*files);
  if (files->half_size_m > 3000.0) {
    // A terrain grid at the bend's tessellation over tens of kilometres exceeds what the bake
    // takes (16.8 M points): the large city is flat and untessellated.
    in.dem_path.clear();
    in.no_tessellation = true;
  }
  in.no_labels = true;
  in.preset_paths = bake::shipped_preset_paths(BERANN_SOURCE_DIR);
  in.out_dir = dir;
  if (auto pack = bake::bake(in); !pack)
    std::fprintf(stderr, "  scale: %s: %s\n", name.c_str(), pack.error().message.c_str());
}

// The packs: Monaco 2023 and 2016 (real, with the DEM) and a synthetic city of ten times
// Monaco 2016's 23,373 buildings (flat and untessellated: see bake_synth); --quick: two small
// synthetic cities.
std::vector<ScalePack> scale_packs(const std::string& work, const BenchContext& context) {
  std::vector<std::pair<std::string, std::size_t>> synth = {{"synth_10x", 233730}};
  if (context.quick) synth = {{"synth_1k", 1000}, {"synth_3k", 3000}};
  std::vector<ScalePack> packs;
  const std::string dem = shared_data_file("dem/N43E007.hgt.zip");
  const std::pair<const char*, const char*> real[] = {
      {"monaco_2023", "osm/monaco_2023-11-21.osm.pbf"},
      {"monaco_2016", "osm/monaco_2016-03-05.osm.pbf"}};
  for (const auto& [name, file] : real) {
    if (context.quick) break;
    const std::string osm = shared_data_file(file);
    if (osm.empty()) {
      std::printf("  scale: %s absent (../shared/data), skipped\n", file);
      continue;
    }
    const std::string dir = work + "/" + name;
    if (!baked(dir)) {
      std::printf("  scale: baking %s ...\n", name);
      std::fflush(stdout);
      if (auto pack = bake_osm_pack(osm, dem, dir); !pack) {
        std::fprintf(stderr, "  scale: %s: %s\n", name, pack.error().message.c_str());
        continue;
      }
    }
    packs.push_back({name, dir});
  }
  for (const auto& [name, buildings] : synth) {
    bake_synth(work, name, buildings);
    if (baked(work + "/" + name)) packs.push_back({name, work + "/" + name});
  }
  return packs;
}

// Starts of berann-nav per pack for the start-up's median (the drive's own start among them).
constexpr int kStarts = 5;

}  // namespace

int bench_scale(const BenchContext& context) {
  const std::string work = context.out_dir + "/scale";
  const std::string nav =
      (fs::read_symlink("/proc/self/exe").parent_path() / "berann-nav").string();
  if (!fs::exists(nav)) {
    std::fprintf(stderr, "  scale: %s not built\n", nav.c_str());
    return 1;
  }
  const std::vector<ScalePack> packs = scale_packs(work + "/packs", context);
  if (packs.size() < 2) {
    std::fprintf(stderr, "  scale: fewer than two packs to compare\n");
    return 1;
  }
  CsvTable table({"scene",
                  "features",
                  "tiles",
                  "pack_mb",
                  "index_mb",
                  "index_ms",
                  "startup_ms",
                  "startup_min_ms",
                  "startup_max_ms",
                  "starts",
                  "nav_startup_ms",
                  "peak_rss_mb",
                  "frame_median_ms",
                  "frame_p99_ms",
                  "streaming_frames",
                  "streaming_p99_ms",
                  "steady_p99_ms",
                  "hitch_ratio",
                  "max_resident_tiles",
                  "max_tile_gpu_mb"});
  int failures = 0;
  for (const ScalePack& pack : packs) {
    const auto t_index = std::chrono::steady_clock::now();
    auto index = load_scene_index(pack.dir);
    const double index_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_index)
            .count();
    if (!index) {
      std::fprintf(stderr, "  scale: %s\n", index.error().message.c_str());
      ++failures;
      continue;
    }
    auto run = run_nav(nav, pack, work + "/run_" + pack.name, context);
    if (!run) {
      std::fprintf(stderr, "  %s\n", run.error().message.c_str());
      ++failures;
      continue;
    }
    // The start-up again, alone (one frame each): one start is at the mercy of the machine,
    // the median of several is the figure; the spread goes beside it.
    std::vector<double> starts{run->startup_ms}, nav_starts{run->nav_startup_ms};
    for (int k = 1; k < (context.quick ? 1 : kStarts); ++k) {
      auto start = run_nav(nav, pack, work + "/start_" + pack.name, context, 1);
      if (!start) {
        std::fprintf(stderr, "  %s\n", start.error().message.c_str());
        ++failures;
        break;
      }
      starts.push_back(start->startup_ms);
      nav_starts.push_back(start->nav_startup_ms);
    }
    run->startup_ms = median(starts);
    run->nav_startup_ms = median(nav_starts);
    const auto [lo, hi] = std::minmax_element(starts.begin(), starts.end());
    const double mb = 1024.0 * 1024.0;
    const double stream_p99 = percentile(run->streaming_ms, 99.0);
    const double steady_p99 = percentile(run->steady_ms, 99.0);
    const double ratio = steady_p99 > 0.0 ? stream_p99 / steady_p99 : 0.0;
    table.add_row({pack.name,
                   std::to_string(index->features.size() - 1),
                   std::to_string(index->tiles.size()),
                   fmt(dir_bytes(pack.dir, false) / mb, 1),
                   fmt(dir_bytes(pack.dir, true) / mb, 1),
                   fmt(index_ms, 1),
                   fmt(run->startup_ms, 1),
                   fmt(*lo, 1),
                   fmt(*hi, 1),
                   std::to_string(starts.size()),
                   fmt(run->nav_startup_ms, 1),
                   fmt(run->peak_rss_mb, 1),
                   fmt(median(run->frame_ms), 2),
                   fmt(percentile(run->frame_ms, 99.0), 2),
                   std::to_string(run->streaming_ms.size()),
                   fmt(stream_p99, 2),
                   fmt(steady_p99, 2),
                   fmt(ratio, 3),
                   std::to_string(run->max_resident),
                   fmt(run->gpu_mb, 1)});
    std::printf(
        "    %-12s %7zu features %5zu tiles %6.1f MB (index %.1f ms): start-up %6.1f ms (median of "
        "%zu, %.1f-%.1f; %.1f from main()), peak RSS "
        "%6.1f MB, frame median %.2f p99 %.2f ms; streaming p99 %.2f (%zu frames) vs steady "
        "%.2f: %.2fx\n",
        pack.name.c_str(), index->features.size() - 1, index->tiles.size(),
        dir_bytes(pack.dir, false) / mb, index_ms, run->startup_ms, starts.size(), *lo, *hi,
        run->nav_startup_ms, run->peak_rss_mb, median(run->frame_ms),
        percentile(run->frame_ms, 99.0), stream_p99, run->streaming_ms.size(), steady_p99, ratio);
    std::fflush(stdout);
  }
  const std::string csv = context.out_dir + "/scale.csv";
  table.write(csv);
  const std::string png = context.out_dir + "/scale.png";
  // Columns: 4 pack_mb, 6 index_ms, 7 startup_ms, 8-9 its min and max, 11 nav_startup_ms,
  // 12 peak_rss_mb, 13 median, 14 p99, 18 hitch.
  const std::string plot = "plot '" + csv + "' every ::1 using 4:";
  const std::string gp =
      "set terminal pngcairo size 1100,780 font 'DejaVu Sans,10'\nset termoption noenhanced\n"
      "set output '" +
      png +
      "'\nset datafile separator ','\nset grid\nset key top left\nset logscale x\n"
      "set xlabel 'scene pack size (MB, log)'\nset multiplot layout 2,2 title 'berann-nav against "
      "the scene pack size (tiles streamed; Mesa llvmpipe, 2 cores)'\n"
      "set title 'start-up: process start to the first frame written'\nset ylabel 'ms'\n"
      "set yrange [0:*]\n" +
      plot +
      "7:8:9 with yerrorlines lw 2 pt 7 title 'start-up (median, min-max)', '' every ::1 using "
      "4:7:1 with labels "
      "offset 0,1 notitle, '' every ::1 using 4:11 with linespoints dt 4 title 'berann-nav: "
      "from its main()', '' every ::1 using 4:6 with linespoints dt 2 title 'reading the index "
      "(in the bench)', 300 with lines dt 3 title '300 ms'\n"
      "set title 'peak RSS (berann-nav VmHWM)'\nset ylabel 'MB'\n" +
      plot +
      "12 with linespoints lw 2 pt 7 title 'peak RSS', 200 with lines dt 3 title '200 MB'\n"
      "set title 'frame time over the drive (render_frame + present)'\nset ylabel 'ms'\n" +
      plot +
      "13 with linespoints lw 2 pt 7 title 'median', '' every ::1 using 4:14 with linespoints "
      "lw 2 pt 5 title 'p99'\n"
      "set title 'the streaming hitch: p99 while tiles stream / steady p99'\nset ylabel "
      "'ratio'\nset yrange [0:2]\n" +
      plot +
      "18 with linespoints lw 2 pt 7 title 'hitch ratio', 1.2 with lines dt 3 title '1.2x'\n"
      "unset multiplot\n";
  run_gnuplot(gp, png);
  return failures == 0 ? 0 : 1;
}

}  // namespace berann::bench
