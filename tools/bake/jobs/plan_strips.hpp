// The plan's feature table built strip by strip (bake_jobs.hpp), so that the plan holds two
// strips of the input at most (two imported at once, or one built while the next is
// imported) and the table, not the whole input's model:
//   1. a first pass over the OSM input, kept to no region: the frame the sea is assembled in
//      (OsmImport::considered_bounds), every coastline (the sea, assembled once), the
//      multipolygon relations the extracts keep whole and the objects' count by row of ENU y
//      (OsmImport::rows); each city model file's extent;
//   2. one more pass (per kExtractsPerPass strips) cuts the input into strips (ENU y, the
//      whole width; of a height, or each holding about as many of the objects the first pass
//      counted: StripCut), each grown by a halo (the larger of halo_m and 500 m, plus
//      half a band of block squares: kBlockSquareM x kBlockBandRows / 2), into extracts in
//      WORK/ (each removed once read for the last time, WORK/ on every way out);
//   3. each strip imported from its extract with the sea and the city models reaching it,
//      clipped to the corridor: the whole input's terms from the features each strip owns
//      (model_bounds, the flat ground, the block cells' extent);
//   4. each strip imported again (the next one while this one is built): its rows of the
//      block squares handed to BlockCellBands (each band of squares from the strip holding
//      its middle), and the rows of the features it owns built and written to WORK/;
//      The bands hand each cell on to the table's records as their blocks close;
//   5. the table assembled from the strips' rows, merged by ordinal (model.hpp), with the
//      ground, the far ground and the LoAs' cells read back, and handed on row by row: not
//      held.
// A feature belongs to the strip holding the bottom of its extent (feature_extent, ENU y;
// below the first strip: the first, above the last: the last); its import holds it whole, as
// every object reaching into a strip. A building whose parts reach farther across strips than
// their halo (its owner would hold fewer parts than another strip, or two strips would own it)
// is an error naming it, the strips and the halo. The table is the one the import at once gives,
// byte for byte (tests: PlanStrips.*), where the OSM ids are those the ordinals follow (above 0: an
// input with others is refused, naming the first). The import's counts are the strips': an
// object is counted in each strip whose extract holds it.
#pragma once

#include <string>

#include <berann/core/result.hpp>
#include "bake/bake_pipeline.hpp"

namespace berann::bake {

// What the plan imports at a time: at most kMaxStrips strips (taller where the input's span
// needs more: each strip's rows are read back through a file of their own, all open at once).
inline constexpr std::size_t kMaxStrips = 256;

// How the input is cut: into strips height_m tall (100 m to 10,000 km), or (height_m 0) each
// holding about `objects` of what the import keeps (the first pass counts, by the bottom of
// each building's, street's and area's bounds, in rows of kCountRowM: a row is never cut), as
// few as that takes.
struct StripCut {
  double height_m = 0.0;
  std::size_t objects = 0;
};
// The objects a strip holds where it is cut by their count: kStripObjectsPerMiB a MiB of the
// plan's memory budget (the plan holds two strips at a time; the 1M city's plan held two of
// 103k objects in some 460 MB), and the default budget's where it has none.
inline constexpr double kStripObjectsPerMiB = 100.0;
std::size_t strip_objects_for_budget(double memory_budget_mb);

// The plan's table strip by strip (above), its extracts in work_dir (removed after), handed
// to `table` row by row (stream_feature_table) and its block cells cell by cell: the scene
// holds the rest of the table (its LoAs and far ground terms), no row and no cell. Needs an
// OSM input. `in` as build_table's (no cell owned, nothing meshed).
class PlanTable;
Result<BuiltScene> build_table_by_strips(const BakeInputs& in, const StripCut& cut,
                                         const std::string& work_dir, PlanTable& table);

}  // namespace berann::bake
