// Tile jobs: a bake split into N jobs that a batch engine runs anywhere (Slurm job arrays,
// Kubernetes Indexed Jobs; tools/slurm/, docs/bake_jobs.md), then merged into the pack the
// single-process bake writes, byte for byte.
//   plan:  imports the inputs once (no meshing), weighs each cell (tile_size_m square) by the
//          features whose centroid lies in it, and cuts the cells, row by row, into N
//          contiguous ranges of about equal weight; writes DIR/plan.json with the inputs (as
//          absolute paths) and their checksums.
//   job I: checks the inputs against the plan's checksums, imports them, builds the whole
//          feature table but meshes only the cells of range I (SceneBuildOptions::owns: each
//          triangle in exactly one cell, so no duplicates and no gaps), and writes
//          DIR/job_I/: its tiles, areas.f32 (the feature areas it measured) and, last,
//          job.json (its tile entries): a job without job.json has not finished.
//   merge: checks every job.json against the plan (a missing job is an error naming it, or
//          listed as missing when allowed; a tile two jobs wrote is an error), builds the
//          feature table once more (no meshing), takes each feature's area from the jobs, and
//          writes scene.json, index.bin and the glyph atlas with the jobs' tiles copied in.
// A cell outside the plan's rectangle belongs to the job of the nearest cell inside it.
// Not a scheduler (no retries, no placement): the batch engine is.
#pragma once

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
  double tile_m = 500.0;
  int ix0 = 0, iy0 = 0, columns = 1, rows = 1;  // the rectangle of cells, row-major
  std::vector<std::size_t> starts;              // job k: cells [starts[k], starts[k + 1])
  std::size_t features = 0;
  std::uint64_t feature_checksum = 0;
  std::size_t jobs() const { return starts.size(); }
  // The job a cell belongs to (cells outside the rectangle: the nearest inside).
  std::size_t job_of(int ix, int iy) const;
};

// FNV-1a 64 of a file's bytes; an unreadable file is an error naming it.
Result<BakePlan::Checksum> checksum_file(const std::string& path);

Result<BakePlan> plan_bake(const BakeInputs& inputs, std::size_t jobs);
Status write_plan(const BakePlan& plan, const std::string& plan_dir);
Result<BakePlan> read_plan(const std::string& plan_dir);

struct JobSummary {
  std::size_t tiles = 0, triangles = 0, bytes = 0;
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

}  // namespace berann::bake
