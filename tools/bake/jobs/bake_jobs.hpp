// Tile jobs: a bake split into N jobs that a batch engine runs anywhere (Slurm job arrays,
// Kubernetes Indexed Jobs; tools/slurm/, docs/bake_jobs.md), then merged into the pack the
// single-process bake writes, byte for byte.
//   plan:  imports the inputs once, or strip by strip (plan_strips.hpp), builds the feature table
//          (no meshing), weighs each cell (tile_size_m square) by the
//          features whose centroid lies in it, and cuts the cells, row by row, into N
//          contiguous ranges of about equal weight. Writes into DIR what the jobs and the merge
//          cannot see of the whole input from their share of it: table/ (the feature table
//          and labels as a pack without tiles), and for each job I in inputs/job_I/:
//          keys.bin (the key, id and bounds of each feature reaching into its cells),
//          cells.bin (the LoAs' block cells reaching in), sea.bin (the sea reaching its
//          region, assembled once from the coastlines), extract.osm.pbf (what job I's
//          import keeps of the OSM input, with the node locations on the ways:
//          osm_extracts.hpp; one more pass over the input), and, last, plan.json with the
//          inputs (as absolute paths), the origin, the whole input's terms (SceneTerms) and
//          every file's checksum.
//   job I: checks what it reads (its inputs/job_I/ and the inputs but the OSM file) against
//          their checksums, imports only what reaches into its cells' region
//          grown by the halo (halo_m) from its extract, takes the block cells and the sea
//          reaching in, meshes its cells (SceneBuildOptions::owns: each triangle in exactly
//          one cell, so no duplicates and no gaps), gives each vertex the plan's id of its
//          feature (found by key among the plan's features reaching into the cells; a meshed
//          feature the plan does not have is an error naming it), and writes DIR/job_I/: its
//          tiles, areas.bin (the plan's ids and the areas it measured) and, last, job.json
//          (its tile entries): a job without job.json has not finished.
//   merge: checks every job.json against the plan (a missing job is an error naming it, or
//          listed as missing when allowed; a tile two jobs wrote is an error), reads the
//          plan's feature table (no import), takes each feature's area from the jobs, and
//          writes scene.json, index.bin and the glyph atlas with the jobs' tiles copied in.
// A cell outside the plan's rectangle belongs to the job of the nearest cell inside it; a
// job's region reaches without end across the rectangle's sides its cells lie on.
// What a job reads and holds grows with its region (plus each sea polygon, city model file and
// the DEM reaching it, read whole); the plan imports a large input strip by strip
// (plan_strips.hpp), holding one strip's model and the feature table.
// Not a scheduler (no retries, no placement): the batch engine is.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <berann/core/result.hpp>
#include "bake/bake_pipeline.hpp"

namespace berann::bake {

struct BakePlan {
  BakeInputs inputs;  // out_dir unused; paths absolute
  struct Checksum {
    std::string path;
    std::uint64_t bytes = 0;
    std::uint64_t fnv1a64 = 0;
  };
  std::vector<Checksum> checksums;
  std::vector<Checksum> files;  // the plan's own files, their paths relative to its folder
  double tile_m = 500.0;
  SceneTerms terms;
  BakedScene::FarBase far_base;
  int ix0 = 0, iy0 = 0, columns = 1, rows = 1;  // the rectangle of cells, row-major
  std::vector<std::size_t> starts;              // job k: cells [starts[k], starts[k + 1])
  std::size_t features = 0;
  GeoPoint origin;        // the scene's (BakeInputs::origin of every job)
  bool extracts = false;  // each job reads its OSM extract (plan_folder::extract_file)
  std::vector<std::array<std::size_t, 3>> extract_objects;  // nodes, ways, relations (plan_bake)
  // The OSM input imported in this many strips (0: at once), each strip_m tall or (strip_m 0)
  // holding about strip_objects of its objects.
  std::size_t strips = 0;
  double strip_m = 0.0;
  std::size_t strip_objects = 0;
  std::size_t jobs() const { return starts.size(); }
  // The job a cell belongs to (cells outside the rectangle: the nearest inside).
  std::size_t job_of(int ix, int iy) const;
  // A job's cells (ENU): the rectangles of its first row, the rows between and its last row,
  // without end across the sides of the plan's rectangle they lie on; none for a job
  // without cells.
  Region cells_of(std::size_t job) const;
};

// FNV-1a 64 of a file's bytes; an unreadable file is an error naming it.
Result<BakePlan::Checksum> checksum_file(const std::string& path);

// How the plan imports the OSM input (plan_strips.hpp): strip_m > 0: in strips of strip_m, one
// at a time; 0: at once; kPlanStripsAuto: where the OSM input is kPlanStripsFromBytes or more,
// in strips each holding about strip_objects_for_budget(inputs.memory_budget_mb) objects, else
// at once. strip_objects > 0 (strip_m auto): strips of about that many objects, whatever the
// input's size. City models alone are imported at once.
inline constexpr double kPlanStripsAuto = -1.0;
inline constexpr std::uintmax_t kPlanStripsFromBytes = std::uintmax_t{64} << 20;

// How many jobs a plan of `features` features takes where it is asked for none (jobs 0): about
// kJobFeaturesPerMiB features a MiB of a job's memory budget, at least 1 (budget 0: 1). A
// job of the 1M city's 8 holds 155k features in about 350 MB, meshing batches aside, so this
// is half of what a budget could hold.
inline constexpr double kJobFeaturesPerMiB = 200.0;
std::size_t jobs_for_budget(std::size_t features, double memory_budget_mb);

// Plans the bake into plan_dir (above); each job imports its cells grown by inputs.halo_m.
// jobs 0: as many as inputs.memory_budget_mb needs (jobs_for_budget).
Result<BakePlan> plan_bake(const BakeInputs& inputs, std::size_t jobs, const std::string& plan_dir,
                           double strip_m = kPlanStripsAuto, std::size_t strip_objects = 0);
Result<BakePlan> read_plan(const std::string& plan_dir);

struct JobSummary {
  std::size_t tiles = 0, triangles = 0, bytes = 0;
  std::size_t features = 0;  // the features of its region it built (of the plan's features)
  std::size_t city_models_skipped = 0;  // city model files not reaching its region, not read
};
// How this machine runs a job (not the plan's: the plan fixes what is baked).
struct JobRun {
  int threads = 0;                   // BakeInputs::threads
  double memory_budget_mb = 2048.0;  // BakeInputs::memory_budget_mb: the job's cells in batches
  double batch_weight = 0.0;         // BakeInputs::batch_weight (tests)
  OsmImportOptions osm;
};
Result<JobSummary> run_bake_job(const std::string& plan_dir, std::size_t job,
                                const JobRun& run = {});

struct MergeSummary {
  std::size_t tiles = 0;
  std::vector<std::size_t> missing_jobs;  // with allow_missing
  PackSummary pack;
};
Result<MergeSummary> merge_bake_jobs(const std::string& plan_dir, const std::string& out_dir,
                                     bool allow_missing);

// The job folder and its manifest: DIR/job_I, DIR/job_I/job.json.
std::string job_dir(const std::string& plan_dir, std::size_t job);

// The single bake's pack through tile jobs in this process, so that what it holds at a time is
// a strip of the input or a job's share of it, not the whole (a large input): the plan
// (`jobs`; 0: jobs_for_budget) in inputs.out_dir + ".jobs", each job in turn on
// inputs.threads within inputs.memory_budget_mb, the merge into inputs.out_dir. The plan's
// folder is removed after, error or not. The pack is the single bake's, byte for byte.
struct JobsBakeSummary {
  std::size_t jobs = 0, features = 0, strips = 0;
  MergeSummary merge;
  double plan_s = 0.0, jobs_s = 0.0, merge_s = 0.0;
};
Result<JobsBakeSummary> bake_by_jobs(const BakeInputs& inputs, std::size_t jobs);
// Whether `berann-bake` bakes `inputs` by jobs unless told: an OSM input of
// kPlanStripsFromBytes or more, with a memory budget.
bool bake_by_jobs_by_default(const BakeInputs& inputs);

}  // namespace berann::bake
