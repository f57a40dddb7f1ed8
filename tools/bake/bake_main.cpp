// berann-bake: offline preparation of a scene pack from OSM (+ DEM, route corridor, city
// models), and the synthetic default city's sources. Progress on stderr, summary on stdout.
//   berann-bake synth --out DIR
//   berann-bake --osm X [--dem Y] [--route Z --corridor-m N] [--citymodel F ...] --out PACK
//   berann-bake --citymodel F [...] --out PACK      (city models alone)
//   berann-bake ... --by-jobs N|0|off|auto           (through tile jobs in this process)
//   berann-bake plan --jobs N --plan DIR <bake inputs>; job --plan DIR --job I;
//   merge --plan DIR --out PACK [--allow-missing]   (tile jobs: bake_jobs.hpp)
#include <CLI/CLI.hpp>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <optional>
#include <string>

#include "bake/bake_pipeline.hpp"
#include "bake/jobs/bake_jobs.hpp"
#include "bake/osm/osm_extracts.hpp"
#include "bake/synth/synth_city.hpp"

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"berann-bake: bake OSM, DEM, city models and a route corridor into a scene pack"};
  berann::bake::BakeInputs in;
  app.add_option("--osm", in.osm_path, "OpenStreetMap .osm.pbf / .osm");
  app.add_option("--dem", in.dem_path, "SRTM .hgt or .hgt.zip");
  app.add_option("--route", in.route_path, "GPX (rte or trk) or GeoJSON LineString");
  app.add_option("--corridor-m", in.corridor_m, "keep what lies within this distance of the route");
  app.add_option("--halo-m", in.halo_m,
                 "the import keeps what reaches within this of the corridor (and a tile job's "
                 "cells); at least 50 m, farther than any building reaches from its parts")
      ->default_val(berann::bake::kImportHaloM);
  app.add_option("--extent-m", in.extent_m,
                 "without a route: keep a square of +-N m around the origin (default: everything)");
  app.add_option("--citymodel,--cityjson,--citygml", in.city_model_paths,
                 "CityJSON / CityGML files; their buildings replace OSM buildings in their extent");
  app.add_option("--citymodel-crs", in.city_model_crs, "CRS of city models that name none");
  app.add_option("--citymodel-axis-order", in.city_model_axis_order,
                 "lat,lon or lon,lat: the axis order of city models in a geographic CRS "
                 "(default: the CRS's own, unless the coordinates rule it out)");
  app.add_option("--presets", in.preset_paths, "preset files the tessellation must follow")
      ->default_str("routes/presets/{degressive,progressive,view_angle_table}.json");
  app.add_option("--tolerance-m", in.tolerance_m, "chord sag / quantization budget (0 = derived)");
  app.add_flag("--no-tessellation", in.no_tessellation, "do not split edges for the bend");
  app.add_option("--tile-m", in.tile_size_m, "tile size in metres");
  app.add_flag("--no-loa", in.no_loa, "bake G0 only (no block cells)");
  app.add_flag("--no-far-base", in.no_far_base,
               "no far ground (base_far: the base layer on a coarser terrain, drawn far ahead)");
  app.add_flag("--no-labels", in.no_labels, "no street labels or glyph atlas");
  app.add_option("--out", in.out_dir, "output scene pack folder")->required();
  app.add_option("--threads", in.threads,
                 "cell batches meshed and tiles encoded on this many threads (0: every core)");
  app.add_option("--memory-mb", in.memory_budget_mb,
                 "resident memory budget (MiB): cells meshed in batches that fit (0: all at once)")
      ->default_str("2048");
  std::string node_index = "auto";
  app.add_option("--node-index", node_index,
                 "where the OSM import keeps node locations: memory, file (a mapped sparse index "
                 "in --node-index-dir), auto (file from 256 MiB of input)")
      ->default_str("auto");
  app.add_option("--node-index-dir", in.osm.node_index_dir,
                 "folder for the node index file (default: the system's temporary folder)");
  std::string by_jobs = "auto";
  app.add_option("--by-jobs", by_jobs,
                 "bake through tile jobs in this process (plan, each job in turn, merge: the "
                 "same pack, holding a strip or a job's share at a time): N jobs, 0 (as many as "
                 "--memory-mb needs), off, or auto (0 from a 64 MiB OSM input on, else off)")
      ->default_str("auto");

  auto* synth = app.add_subcommand("synth", "write the synthetic city's OSM, GPX and DEM");
  berann::bake::SynthOptions synth_options;
  std::string synth_out;
  synth->add_option("--out", synth_out, "output folder")->required();
  synth->add_option("--seed", synth_options.seed, "generator seed");
  synth->add_option("--buildings", synth_options.target_buildings, "about this many buildings");

  std::string plan_dir;
  std::size_t jobs = 0, job = 0;
  bool allow_missing = false;
  auto* plan = app.add_subcommand(
      "plan",
      "split a bake into tile jobs: the bake's inputs (as above, no --out) into DIR/plan.json");
  plan->add_option("--jobs", jobs, "how many jobs (0: as many as --memory-mb needs)")->required();
  plan->add_option("--plan", plan_dir, "plan folder")->required();
  double strip_m = berann::bake::kPlanStripsAuto;
  plan->add_option("--strip-m", strip_m,
                   "import the OSM input in strips this tall (m), one at a time; 0: at once "
                   "(default: strips by --strip-objects from a 64 MiB input on)");
  std::size_t strip_objects = 0;
  plan->add_option("--strip-objects", strip_objects,
                   "import the OSM input in strips each holding about this many buildings, "
                   "streets and areas (default from a 64 MiB input on: 100 a MiB of --memory-mb)");
  plan->fallthrough();  // the bake's own inputs
  auto* job_cmd = app.add_subcommand("job", "bake one job of a plan into DIR/job_I");
  job_cmd->add_option("--plan", plan_dir, "plan folder")->required();
  job_cmd->add_option("--job", job, "the job's index, 0..N-1")->required();
  job_cmd->fallthrough();  // --threads
  auto* merge = app.add_subcommand("merge", "join a plan's finished jobs into one scene pack");
  merge->add_option("--plan", plan_dir, "plan folder")->required();
  merge->add_flag("--allow-missing", allow_missing,
                  "merge what finished, listing the jobs that did not (a partial pack)");
  merge->fallthrough();  // --out
  app.require_subcommand(0, 1);
  // `synth --out`, `plan` and `job` must not require the bake's --out.
  if (argc > 1 && (std::string(argv[1]) == "synth" || std::string(argv[1]) == "plan" ||
                   std::string(argv[1]) == "job"))
    app.get_option("--out")->required(false);

  CLI11_PARSE(app, argc, argv);

  const auto t0 = std::chrono::steady_clock::now();
  if (auto index = berann::bake::parse_node_index(node_index); index.ok()) {
    in.osm.node_index = *index;
  } else {
    std::fprintf(stderr, "berann-bake: --node-index: %s\n", index.error().message.c_str());
    return 2;
  }
  if (synth->parsed()) {
    auto files = berann::bake::write_synth_city(synth_out, synth_options);
    if (!files.ok()) {
      std::fprintf(stderr, "berann-bake synth: %s\n", files.error().message.c_str());
      return 1;
    }
    std::printf("synthetic city: %s, %s, %s (%zu buildings) in %.2f s\n", files->osm_path.c_str(),
                files->route_path.c_str(), files->dem_path.c_str(), files->buildings,
                seconds_since(t0));
    return 0;
  }
  if (job_cmd->parsed()) {
    berann::bake::JobRun run;
    run.threads = in.threads;
    run.memory_budget_mb = in.memory_budget_mb;
    run.osm = in.osm;
    auto r = berann::bake::run_bake_job(plan_dir, job, run);
    if (!r.ok()) {
      std::fprintf(stderr, "berann-bake: %s\n", r.error().message.c_str());
      return 1;
    }
    std::printf(
        "job %zu: %zu features of its region, %zu tiles, %zu triangles, %zu bytes in %.2f s -> "
        "%s\n",
        job, r->features, r->tiles, r->triangles, r->bytes, seconds_since(t0),
        berann::bake::job_dir(plan_dir, job).c_str());
    return 0;
  }
  if (merge->parsed()) {
    auto r = berann::bake::merge_bake_jobs(plan_dir, in.out_dir, allow_missing);
    if (!r.ok()) {
      std::fprintf(stderr, "berann-bake: %s\n", r.error().message.c_str());
      return 1;
    }
    std::string missing;
    for (std::size_t k : r->missing_jobs)
      missing += (missing.empty() ? "" : ", ") + std::to_string(k);
    std::printf(
        "merged %zu tiles (%zu bytes) into %s in %.2f s%s\n", r->tiles, r->pack.total_bytes(),
        in.out_dir.c_str(), seconds_since(t0),
        missing.empty() ? "" : ("; MISSING jobs (their tiles are absent): " + missing).c_str());
    return 0;
  }
  if (in.osm_path.empty() && in.city_model_paths.empty()) {
    std::fprintf(
        stderr,
        "berann-bake: --osm (or --citymodel) is required to bake, or use `berann-bake synth`\n");
    return 2;
  }
  // Each step on its own line once the next begins, with the seconds since the start.
  in.progress = [t0, last = std::string()](const std::string& step, double fraction) mutable {
    if (!last.empty() && step != last) std::fprintf(stderr, "\n");
    last = step;
    std::fprintf(stderr, "\rberann-bake: %-12s %3.0f%%  %6.2f s", step.c_str(), fraction * 100.0,
                 seconds_since(t0));
    std::fflush(stderr);
  };
  if (plan->parsed()) {
    auto p = berann::bake::plan_bake(in, jobs, plan_dir, strip_m, strip_objects);
    if (!p.ok()) {
      std::fprintf(stderr, "\nberann-bake plan: %s\n", p.error().message.c_str());
      return 1;
    }
    std::fprintf(stderr, "\n");
    std::printf("plan: %zu jobs over %d x %d cells of %.0f m, %zu features -> %s/plan.json\n",
                p->jobs(), p->columns, p->rows, p->tile_m, p->features, plan_dir.c_str());
    if (p->strips > 0 && p->strip_m > 0.0)
      std::printf("plan: the input imported in %zu strips of %.0f m, one at a time\n", p->strips,
                  p->strip_m);
    else if (p->strips > 0)
      std::printf("plan: the input imported in %zu strips of about %zu objects, one at a time\n",
                  p->strips, p->strip_objects);
    if (p->extracts) {
      std::uint64_t bytes = 0, largest = 0;
      for (const auto& f : p->files)
        if (f.path.ends_with(".osm.pbf")) bytes += f.bytes, largest = std::max(largest, f.bytes);
      std::printf(
          "plan: each job reads its OSM extract (%s/inputs: %.1f MB, the largest %.1f MB)\n",
          plan_dir.c_str(), double(bytes) / 1e6, double(largest) / 1e6);
    } else if (!in.osm_path.empty()) {
      std::printf("plan: more than %zu jobs: each reads the whole OSM input\n",
                  berann::bake::kMaxExtracts);
    }
    return 0;
  }
  std::optional<std::size_t> by_jobs_count;  // set: bake by jobs
  if (by_jobs == "auto") {
    if (berann::bake::bake_by_jobs_by_default(in)) by_jobs_count = 0;
  } else if (by_jobs != "off") {
    std::size_t n = 0;
    const auto [end, ec] = std::from_chars(by_jobs.data(), by_jobs.data() + by_jobs.size(), n);
    if (ec != std::errc() || end != by_jobs.data() + by_jobs.size()) {
      std::fprintf(stderr, "berann-bake: --by-jobs: a count of jobs, off or auto, not \"%s\"\n",
                   by_jobs.c_str());
      return 2;
    }
    by_jobs_count = n;
  }
  // Importers return errors; a library that throws on bad input (libosmium, libcitygml) is
  // caught here as the last resort and reported in one line. 0: done, else the exit code.
  const auto run = [](auto&& bake, auto& result) {
    try {
      result = bake();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "\nberann-bake: unexpected error: %s\n", e.what());
      return 3;
    }
    if (!result.ok()) {
      std::fprintf(stderr, "\nberann-bake: %s\n", result.error().message.c_str());
      return 1;
    }
    std::fprintf(stderr, "\n");
    return 0;
  };
  if (by_jobs_count) {
    berann::Result<berann::bake::JobsBakeSummary> r = berann::Error{"not run"};
    if (const int code = run([&] { return berann::bake::bake_by_jobs(in, *by_jobs_count); }, r))
      return code;
    std::printf(
        "baked by %zu job%s in this process (%zu features%s): plan %.1f s, jobs %.1f s, merge "
        "%.1f s; %zu tiles (%zu bytes) -> %s in %.2f s\n",
        r->jobs, r->jobs == 1 ? "" : "s", r->features,
        r->strips > 0 ? (", the input in " + std::to_string(r->strips) + " strips").c_str() : "",
        r->plan_s, r->jobs_s, r->merge_s, r->merge.tiles, r->merge.pack.total_bytes(),
        in.out_dir.c_str(), seconds_since(t0));
    return 0;
  }
  berann::Result<berann::bake::BakeResult> result = berann::Error{"not run"};
  if (const int code = run([&] { return berann::bake::bake(in); }, result)) return code;
  std::printf("%s", berann::bake::bake_summary(*result, seconds_since(t0)).c_str());
  return 0;
}
