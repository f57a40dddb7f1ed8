// Suite "bake": berann-bake's wall time and peak resident memory against the input's size, on
// Monaco 2023 and Monaco 2016 (OSM + the SRTM tile, from ../shared/data) and synthetic cities
// of 100,000 and 1,000,000 buildings (berann-bake synth; flat and untessellated, as the scale
// suite's large city: a terrain grid at the bend's tessellation over tens of kilometres is more
// than one DEM import takes), each baked four ways as a user runs them:
//   one core   berann-bake ... --by-jobs off --threads 1
//   all cores  berann-bake ... --by-jobs off (every core: cell batches and Draco encoding on
//              threads)
//   4 jobs     berann-bake plan --jobs 4, the four jobs nproc at a time, berann-bake merge; the
//              wall time from the plan's start to the merge's end, the peak RSS the largest of
//              its processes (each step's own in the note: the plan holds the whole input, or
//              from a 64 MiB input on two strips of it and the feature table, a job its region);
//              the merged pack compared with the single bake's, file by file;
//   by jobs    berann-bake ... --by-jobs 0: the same in one process, as many jobs as the
//              budget needs, one after the other on every core (what berann-bake does by
//              default from a 64 MiB OSM input on).
// Each process's peak RSS is the kernel's (wait4's ru_maxrss). The bake's memory budget is its
// default (2 GiB) except where the import alone exceeds it, which the CSV notes. From the two
// largest inputs, time and memory per feature extrapolate to a 4 GB .osm.pbf extract, counted
// in Monaco 2016's features per MB of .osm.pbf. --quick: synthetic cities of 3,000 and 10,000
// buildings only. CSV and chart: bake.csv, bake.png.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "bake/synth/synth_city.hpp"
#include "bench_output.hpp"
#include "bench_view_common.hpp"
#include "suites.hpp"

namespace berann::bench {
namespace {

namespace fs = std::filesystem;

struct Child {
  int status = -1;
  double wall_s = 0.0;
  double peak_mb = 0.0;
  std::string out;  // stdout
};

// `args[0]` run to its end; stdout kept, stderr to `log`.
Child run(const std::vector<std::string>& args, const std::string& log) {
  Child c;
  int pipe_fd[2];
  if (pipe(pipe_fd) != 0) return c;
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid < 0) return c;
  if (pid == 0) {
    dup2(pipe_fd[1], STDOUT_FILENO);
    close(pipe_fd[0]);
    close(pipe_fd[1]);
    if (FILE* f = std::fopen(log.c_str(), "w")) dup2(fileno(f), STDERR_FILENO);
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  close(pipe_fd[1]);
  char buffer[4096];
  for (ssize_t n; (n = read(pipe_fd[0], buffer, sizeof buffer)) > 0;)
    c.out.append(buffer, std::size_t(n));
  close(pipe_fd[0]);
  rusage usage{};
  wait4(pid, &c.status, 0, &usage);
  c.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  c.peak_mb = double(usage.ru_maxrss) / 1024.0;
  return c;
}

bool ok(const Child& c) {
  return WIFEXITED(c.status) && WEXITSTATUS(c.status) == 0;
}

struct Input {
  std::string name;
  std::vector<std::string> args;  // the bake's inputs
  double input_mb = 0.0;          // the OSM file
  std::size_t buildings = 0;      // synthetic: what synth wrote
};

struct Way {
  const char* name;
  double wall_s = 0.0, peak_mb = 0.0;
  bool ok = false;
  std::string note;
};

std::size_t features_of(const std::string& summary) {
  const std::size_t at = summary.find("features: ");
  return at == std::string::npos ? 0 : std::strtoul(summary.c_str() + at + 10, nullptr, 10);
}

bool same_files(const std::string& a, const std::string& b) {
  std::size_t n = 0;
  for (const auto& e : fs::recursive_directory_iterator(a)) {
    if (!e.is_regular_file()) continue;
    const fs::path other = b / fs::relative(e.path(), a);
    std::ifstream x(e.path(), std::ios::binary), y(other, std::ios::binary);
    if (!y) return false;
    const std::string bx((std::istreambuf_iterator<char>(x)), {}),
        by((std::istreambuf_iterator<char>(y)), {});
    if (bx != by) return false;
    ++n;
  }
  std::size_t m = 0;
  for (const auto& e : fs::recursive_directory_iterator(b)) m += e.is_regular_file();
  return n == m && n > 0;
}

}  // namespace

int bench_bake(const BenchContext& context) {
  const std::string work = context.out_dir + "/bake";
  const std::string bake =
      (fs::read_symlink("/proc/self/exe").parent_path() / "berann-bake").string();
  if (!fs::exists(bake)) {
    std::fprintf(stderr, "  bake: %s not built\n", bake.c_str());
    return 1;
  }
  fs::create_directories(work);
  const std::string presets = std::string(BERANN_SOURCE_DIR) + "/routes/presets/";
  const std::vector<std::string> preset_args = {"--presets", presets + "degressive.json",
                                                presets + "progressive.json",
                                                presets + "view_angle_table.json"};

  std::vector<Input> inputs;
  const std::string dem = shared_data_file("dem/N43E007.hgt.zip");
  if (!context.quick) {
    for (const auto& [name, file] : {std::pair{"monaco_2023", "osm/monaco_2023-11-21.osm.pbf"},
                                     std::pair{"monaco_2016", "osm/monaco_2016-03-05.osm.pbf"}}) {
      const std::string osm = shared_data_file(file);
      if (osm.empty() || dem.empty()) {
        std::printf("  bake: %s absent (../shared/data, see its README), skipped\n", file);
        continue;
      }
      inputs.push_back({name, {"--osm", osm, "--dem", dem}, double(fs::file_size(osm)) / 1e6, 0});
    }
  }
  const std::vector<std::size_t> synth = context.quick ? std::vector<std::size_t>{3000, 10000}
                                                       : std::vector<std::size_t>{100000, 1000000};
  for (const std::size_t buildings : synth) {
    const std::string name = "synth_" + std::to_string(buildings / 1000) + "k";
    const std::string src = work + "/src_" + name;
    bake::SynthOptions options;
    options.target_buildings = buildings;
    if (!fs::exists(src + "/city.osm")) {
      std::printf("  bake: writing %s ...\n", name.c_str());
      std::fflush(stdout);
    }
    // Sources written by an earlier run are used again (the same options give the same bytes).
    bake::SynthFiles f;
    f.osm_path = src + "/city.osm";
    f.route_path = src + "/route.gpx";
    f.half_size_m = bake::synth_half_size_m(buildings);
    if (!fs::exists(f.osm_path)) {
      auto files = bake::write_synth_city(src, options);
      if (!files.ok()) {
        std::fprintf(stderr, "  bake: %s: %s\n", name.c_str(), files.error().message.c_str());
        continue;
      }
      f = *files;
    }
    const bake::BakeInputs in = bake::synth_city_bake_inputs(f);
    inputs.push_back({name,
                      {"--osm", f.osm_path, "--route", f.route_path, "--corridor-m",
                       fmt(in.corridor_m, 0), "--no-tessellation", "--no-labels"},
                      double(fs::file_size(f.osm_path)) / 1e6,
                      buildings});
  }

  CsvTable table({"input", "input_mb", "features", "way", "wall_s", "peak_rss_mb", "ok",
                  "identical_to_single", "note"});
  struct Point {
    double features, wall_s, peak_mb;
  };
  std::vector<Point> single_points;
  // Rows by way (the chart's lines), each in input order; the table gets them grouped.
  std::map<std::string, std::vector<std::vector<std::string>>> by_way;
  for (const Input& input : inputs) {
    std::printf("  bake: %s (%.1f MB of OSM) ...\n", input.name.c_str(), input.input_mb);
    std::fflush(stdout);
    const std::string dir = work + "/" + input.name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    auto bake_args = [&](const std::vector<std::string>& extra) {
      std::vector<std::string> a = {bake};
      a.insert(a.end(), input.args.begin(), input.args.end());
      a.insert(a.end(), preset_args.begin(), preset_args.end());
      a.insert(a.end(), extra.begin(), extra.end());
      return a;
    };
    // The default budget, unless the import alone needs more: then 8x it, noted.
    std::vector<std::string> budget;
    std::string note;
    std::vector<Way> ways;
    std::size_t features = 0;
    for (const char* way : {"one_core", "all_cores"}) {
      const bool one = std::string(way) == "one_core";
      std::vector<std::string> extra = {"--out", dir + (one ? "/one" : "/all"), "--by-jobs", "off"};
      if (one) extra.insert(extra.end(), {"--threads", "1"});
      extra.insert(extra.end(), budget.begin(), budget.end());
      Child c = run(bake_args(extra), dir + (one ? "/one.log" : "/all.log"));
      if (!ok(c) && budget.empty()) {
        std::ifstream log(dir + (one ? "/one.log" : "/all.log"));
        const std::string text((std::istreambuf_iterator<char>(log)), {});
        if (text.find("alone take") != std::string::npos) {
          budget = {"--memory-mb", "16384"};
          note = "the import alone exceeds the 2 GiB default budget: baked with --memory-mb 16384";
          extra.insert(extra.end(), budget.begin(), budget.end());
          c = run(bake_args(extra), dir + (one ? "/one.log" : "/all.log"));
        }
      }
      Way w{way, c.wall_s, c.peak_mb, ok(c), note};
      if (!w.ok) w.note = "failed: see " + dir + (one ? "/one.log" : "/all.log");
      features = std::max(features, features_of(c.out));
      ways.push_back(w);
    }
    // Four tile jobs, nproc at a time.
    {
      Way w{"4_jobs", 0.0, 0.0, true, note};
      const auto t0 = std::chrono::steady_clock::now();
      std::vector<std::string> plan = bake_args({});
      plan.insert(plan.begin() + 1, {"plan", "--jobs", "4", "--plan", dir + "/plan"});
      Child p = run(plan, dir + "/plan.log");
      w.ok = ok(p);
      w.peak_mb = p.peak_mb;
      const int at_once = std::max(1, int(sysconf(_SC_NPROCESSORS_ONLN)));
      for (int first = 0; first < 4 && w.ok; first += at_once) {
        std::vector<pid_t> pids;
        // The jobs of this round side by side, each its own process.
        for (int k = first; k < std::min(4, first + at_once); ++k) {
          const pid_t pid = fork();
          if (pid == 0) {
            const Child c = run({bake, "job", "--plan", dir + "/plan", "--job", std::to_string(k),
                                 "--threads", "1"},
                                dir + "/job_" + std::to_string(k) + ".log");
            std::ofstream(dir + "/job_" + std::to_string(k) + ".rss") << c.peak_mb;
            _exit(ok(c) ? 0 : 1);
          }
          pids.push_back(pid);
        }
        for (pid_t pid : pids) {
          int status = 0;
          waitpid(pid, &status, 0);
          w.ok = w.ok && WIFEXITED(status) && WEXITSTATUS(status) == 0;
        }
      }
      double job_mb = 0.0, merge_mb = 0.0;
      for (int k = 0; k < 4; ++k) {
        double rss = 0.0;
        std::ifstream(dir + "/job_" + std::to_string(k) + ".rss") >> rss;
        job_mb = std::max(job_mb, rss);
      }
      if (w.ok) {
        Child m = run({bake, "merge", "--plan", dir + "/plan", "--out", dir + "/jobs"},
                      dir + "/merge.log");
        w.ok = ok(m);
        merge_mb = m.peak_mb;
      }
      // Each step's own peak: the plan holds the whole input (or two strips and the table), a job
      // its region.
      w.peak_mb = std::max({p.peak_mb, job_mb, merge_mb});
      w.note = (w.note.empty() ? "" : w.note + "; ") + "plan " + fmt(p.peak_mb, 0) +
               " MB, largest job " + fmt(job_mb, 0) + " MB, merge " + fmt(merge_mb, 0) + " MB";
      w.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (!w.ok) w.note = "failed: see " + dir + "/*.log";
      ways.push_back(w);
    }
    // The plan, its jobs and the merge in one process, as many jobs as the budget needs.
    {
      std::vector<std::string> extra = {"--out", dir + "/byjobs", "--by-jobs", "0"};
      extra.insert(extra.end(), budget.begin(), budget.end());
      Child c = run(bake_args(extra), dir + "/byjobs.log");
      Way w{"by_jobs", c.wall_s, c.peak_mb, ok(c), note};
      if (w.ok) {
        const std::size_t at = c.out.find("baked by ");
        if (at != std::string::npos)
          w.note = (w.note.empty() ? "" : w.note + "; ") +
                   c.out.substr(at, c.out.find(" in this process", at) - at);
      } else {
        w.note = "failed: see " + dir + "/byjobs.log";
      }
      ways.push_back(w);
    }
    const bool identical = ways[2].ok && ways[0].ok && same_files(dir + "/one", dir + "/jobs") &&
                           (!ways[1].ok || same_files(dir + "/one", dir + "/all")) &&
                           (!ways[3].ok || same_files(dir + "/one", dir + "/byjobs"));
    for (const Way& w : ways) {
      by_way[w.name].push_back({input.name, fmt(input.input_mb, 2), std::to_string(features),
                                w.name, fmt(w.wall_s, 2), fmt(w.peak_mb, 1), w.ok ? "1" : "0",
                                std::string(w.name) == "one_core" ? "" : (identical ? "1" : "0"),
                                w.note});
      std::printf("    %-10s %8.2f s  peak RSS %8.1f MB%s%s\n", w.name, w.wall_s, w.peak_mb,
                  w.ok ? "" : "  FAILED", w.note.empty() ? "" : ("  (" + w.note + ")").c_str());
    }
    std::printf("    packs identical (all cores, 4 jobs, by jobs against one core): %s\n",
                identical ? "yes" : "NO");
    if (ways[1].ok) single_points.push_back({double(features), ways[1].wall_s, ways[1].peak_mb});
    // The packs are large; what the chart needs is in the CSV.
    for (const char* sub : {"/one", "/all", "/jobs", "/plan", "/byjobs"}) fs::remove_all(dir + sub);
  }
  // Extrapolation to a 4 GB .osm.pbf, counted in Monaco 2016's features per MB of .osm.pbf:
  // at Monaco 2016's own cost per feature (real data: the DEM, the bend's tessellation), and
  // along the slope between the two largest inputs (the synthetic cities: flat, untessellated).
  for (const char* way : {"one_core", "all_cores", "4_jobs", "by_jobs"})
    for (auto& row : by_way[way]) table.add_row(std::move(row));
  std::sort(single_points.begin(), single_points.end(),
            [](const Point& a, const Point& b) { return a.features < b.features; });
  double per_mb = 0.0;
  const Point* monaco = nullptr;
  std::vector<Point> named;
  for (const auto& row : table.rows())
    if (row[0] == "monaco_2016" && row[3] == "all_cores" && row[6] == "1") {
      named.push_back({std::stod(row[2]), std::stod(row[4]), std::stod(row[5])});
      per_mb = std::stod(row[2]) / std::stod(row[1]);
    }
  if (!named.empty()) monaco = &named.front();
  if (per_mb <= 0.0) per_mb = 16900.0;  // Monaco 2016 as measured on 2026-12-17
  const double big = 4000.0 * per_mb;
  auto extrapolate = [&](const char* basis, double wall, double rss) {
    table.add_row({"extract_4gb", "4000", fmt(big, 0), "all_cores", fmt(wall, 0), fmt(rss, 0), "",
                   "", std::string("extrapolated: ") + basis});
    std::printf(
        "  a 4 GB extract (~%.0f M features at %.0f per MB of .osm.pbf), %s: ~%.0f s "
        "(%.1f h) on this machine's cores, peak RSS ~%.0f MB as one process\n",
        big / 1e6, per_mb, basis, wall, wall / 3600.0, rss);
  };
  if (monaco != nullptr)
    extrapolate("at Monaco 2016's cost per feature", monaco->wall_s * big / monaco->features,
                monaco->peak_mb * big / monaco->features);
  if (single_points.size() >= 2) {
    const Point& a = single_points[single_points.size() - 2];
    const Point& b = single_points.back();
    const double df = std::max(1.0, b.features - a.features);
    extrapolate("along the two largest inputs' slope",
                b.wall_s + (b.wall_s - a.wall_s) / df * (big - b.features),
                b.peak_mb + (b.peak_mb - a.peak_mb) / df * (big - b.features));
  }
  const std::string csv = work + ".csv";
  table.write(csv);
  const std::string gp =
      "set terminal pngcairo size 1400,600 font 'DejaVu Sans,10'\nset termoption noenhanced\n"
      "set output '" +
      work +
      ".png'\nset datafile separator ','\nset multiplot layout 1,2\n"
      "set logscale xy\nset grid\nset key top left\nset xlabel 'features'\n"
      "set title 'berann-bake wall time (this machine)'\nset ylabel 's'\n"
      "plot for [w in 'one_core all_cores 4_jobs by_jobs'] '" +
      csv +
      "' using 3:(stringcolumn(4) eq w && $7 == 1 ? $5 : 1/0) with linespoints lw 2 title w, '' "
      "using 3:(stringcolumn(1) eq 'extract_4gb' ? $5 : 1/0) with points pt 7 ps 1.5 title "
      "'4 GB extract, extrapolated'\n"
      "set title 'peak resident memory (largest process)'\nset ylabel 'MB'\n"
      "plot for [w in 'one_core all_cores 4_jobs by_jobs'] '" +
      csv +
      "' using 3:(stringcolumn(4) eq w && $7 == 1 ? $6 : 1/0) with linespoints lw 2 title w, "
      "2048 with lines dt 2 lc rgb '#c03030' title 'default budget 2 GiB', '' using "
      "3:(stringcolumn(1) eq 'extract_4gb' ? $6 : 1/0) with points pt 7 ps 1.5 title "
      "'4 GB extract, extrapolated'\n"
      "unset multiplot\n";
  run_gnuplot(gp, work + ".png");
  return 0;
}

}  // namespace berann::bench
