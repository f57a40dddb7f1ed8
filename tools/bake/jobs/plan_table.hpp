// The plan's feature table taken row by row, none of it held (bake_jobs.hpp): the rows of the
// table built at once, or of the one assembled strip by strip (plan_strips.hpp), each as it
// comes into table/index.bin (PackIndexStream), its weight into its cell's, and its record
// (key, id, bounds: plan_folder.hpp) into PLAN/keys.records, which each job's keys.bin is cut
// from once the jobs' cells are known (removed after). What the plan holds of the table is
// the dictionaries and the cells' weights, whatever the features' count. The LoAs' block
// cells go the same way: each into PLAN/cells_g1.records or cells_g2.records as it comes
// (BlockCellBands' sink, or the cells computed at once), read back for the table's cell rows
// (by strips: the table at once has its own) and cut into each job's cells.bin (removed
// after). Private to tools/bake/jobs.
#pragma once

#include <array>
#include <cstddef>
#include <fstream>
#include <string>
#include <vector>

#include <berann/core/result.hpp>
#include "bake/cells/cell_batches.hpp"
#include "bake/jobs/bake_jobs.hpp"
#include "bake/jobs/plan_folder.hpp"
#include "bake/pack/pack_writer.hpp"
#include "bake/scene/scene_builder.hpp"

namespace berann::bake {

class PlanTable {
 public:
  PlanTable(const std::string& plan_dir, double tile_m);
  ~PlanTable();  // the records removed
  PlanTable(const PlanTable&) = delete;
  PlanTable& operator=(const PlanTable&) = delete;
  // The next row (its id the count before it, plus one; its labels' feature that id).
  Status add(const FeatureRow& row);
  // Every row of `scene` (a table built at once) in id order.
  Status add_all(const BakedScene& scene);
  std::size_t features() const { return index_.features(); }
  CellGrid cells() const { return weights_.grid(); }
  // table/scene.json and index.bin: the rows, with `rest`'s LoAs and far ground.
  Status write_table(const BakedScene& rest, const GeoPoint& origin, const PackOptions& options);
  // The next block cell of an LoA (0: G1, 1: G2), in its level's order; or every one of a
  // set computed at once.
  Status add_cell(std::size_t level, const BlockCell& cell);
  Status add_cells(const BlockCellSets& sets);
  // The cells added, level by level (SceneBuildOptions::next_block_cell): no more can be added.
  Result<NextBlockCell> read_cells();
  // Each job's keys.bin and cells.bin (plan_folder::write_job_keys and write_job_cells,
  // `files_at_once` open), their checksums into `files`.
  Status write_job_files(const BakePlan& plan, std::vector<BakePlan::Checksum>& files,
                         std::size_t files_at_once = plan_folder::kKeyFilesAtOnce);

 private:
  Status close_cells();
  std::string plan_dir_, records_;
  std::array<std::string, 2> cell_records_;
  PackIndexStream index_;
  std::ofstream keys_;
  std::array<std::ofstream, 2> cells_;
  CellWeights weights_;
};

}  // namespace berann::bake
