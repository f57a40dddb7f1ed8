// The bake's cells: weighed for dealing out (tile jobs, batches), and meshed in batches
// within the memory budget. After the import and the feature table (built without meshing),
// a first, small batch measures what a unit of weight holds; the rest are sized from it to
// fit BakeInputs::memory_budget_mb, at least four a thread, run on BakeInputs::threads, each
// writing its tiles before it frees them. The pack is the same bytes as meshing the whole
// scene at once. Not the rule of which geometry lands in which cell (scene_builder.hpp).
#pragma once

#include <cstddef>
#include <map>
#include <utility>
#include <vector>

#include <berann/core/result.hpp>
#include "bake/bake_pipeline.hpp"

namespace berann::bake {

// The cells of a scene weighed for dealing out (tile jobs, batches): the rectangle spanned by
// the features' centroids, row by row (south to north, west to east); each cell weighs one
// plus the features whose centroid lies in it. A cell outside the rectangle is dealt with
// the nearest one inside.
struct CellGrid {
  double tile_m = 500.0;
  int ix0 = 0, iy0 = 0, columns = 1, rows = 1;
  std::vector<double> prefix;  // the weight of cells [0, i); size cells() + 1
  std::size_t cells() const { return std::size_t(columns) * std::size_t(rows); }
  std::size_t index_of(int ix, int iy) const;
  double weight(std::size_t first, std::size_t end) const { return prefix[end] - prefix[first]; }
};
CellGrid weigh_cells(const BakedScene& table, double tile_m);
// The same, feature by feature (a table not held whole: the plan's, plan_table.hpp).
class CellWeights {
 public:
  explicit CellWeights(double tile_m) : tile_m_(tile_m) {}
  void add(const SceneFeature& f);
  CellGrid grid() const;

 private:
  double tile_m_;
  std::map<std::pair<int, int>, std::size_t> weight_;  // (iy, ix): row-major
  int x0_ = 0, y0_ = 0, x1_ = 0, y1_ = 0;
};

// This process's resident memory now, and its peak so far (MiB; /proc/self): 0 where they
// cannot be read.
double resident_mb();
double peak_resident_mb();
// Hands the heap's free pages back to the system (glibc's malloc_trim): between steps that
// each free what they held (a plan's strips), so that the resident memory is what is in use.
void return_freed_memory();

// The scene's cells meshed in batches into inputs.out_dir; `table` (built without meshing)
// gets the areas the batches measured and their tessellation counts, `report` their
// rejections, `result` the batch count and the memory the import holds.
Result<PackTiles> mesh_in_batches(const BakeInputs& inputs, const CityModel& model,
                                  const SceneBuildOptions& options, BakedScene& table,
                                  ImportReport& report, BakeResult& result,
                                  const PackOptions& pack);

}  // namespace berann::bake
