// The plan's feature table built strip by strip (bake_jobs.hpp), so that the plan holds a
// strip of the input at a time and the table, not the whole input's model:
//   1. a first pass over the OSM input, kept to no region: the frame the sea is assembled in
//      (OsmImport::considered_bounds), every coastline (the sea, assembled once) and the
//      multipolygon relations the extracts keep whole; each city model file's extent;
//   2. one more pass (per kExtractsPerPass strips) cuts the input into strips of strip_m
//      (ENU y, the whole width), each grown by a halo (the larger of halo_m and 500 m, plus
//      half a block square, kBlockSquareM), into extracts in WORK/;
//   3. each strip imported from its extract with the sea and the city models reaching it,
//      clipped to the corridor: the whole input's terms from the features each strip owns
//      (model_bounds, the flat ground, the block cells' extent);
//   4. each strip imported again: its rows of the block squares handed to BlockCellBands
//      (each band of squares from the strip holding its middle), and the rows of the
//      features it owns built;
//   5. the table assembled from the strips' rows, merged by ordinal (model.hpp), with the
//      ground, the far ground and the LoAs' cells.
// A feature belongs to the strip holding the bottom of its bounds (ENU y; below the first
// strip: the first, above the last: the last); its import holds it whole, as every object
// reaching into a strip. The table is the one the import at once gives, byte for byte
// (tests: PlanStrips.*). The import's counts are the strips': an object is counted in each
// strip whose extract holds it.
#pragma once

#include <string>

#include <berann/core/result.hpp>
#include "bake/bake_pipeline.hpp"

namespace berann::bake {

// What the plan imports at a time: strips of this height (m; BakePlan, plan_bake).
inline constexpr double kPlanStripM = 4000.0;

// The plan's table strip by strip (above), its extracts in work_dir (removed after). Needs
// an OSM input. `in` as build_table's (no cell owned, nothing meshed).
Result<BuiltScene> build_table_by_strips(const BakeInputs& in, double strip_m,
                                         const std::string& work_dir);

}  // namespace berann::bake
