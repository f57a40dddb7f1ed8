// Extracts of an OSM file by region (ENU): per region, the objects an import restricted to it
// keeps, in the input's order, as an .osm.pbf with the node locations on the ways, so that a
// tile job (bake_jobs.hpp) reads its region's few megabytes instead of the whole input and
// builds no node index. What an extract holds:
// - the tagged nodes inside the region (the point landmarks);
// - the tagged ways whose located nodes' bounds reach it, every coastline (the sea is
//   assembled from all of them; where `coastlines` is false, the sea comes from elsewhere,
//   the plan's, and none is kept but as a multipolygon's member) and every member
//   way of a relation it holds;
// - the multipolygon relations the import assembles whose member ways' bounds reach it
//   (OsmRelationReach, recorded by the import that planned the regions), whole.
// An object must reach every region of options.regions too (the route corridor's reach), as
// the import tests it; the coastlines are kept whatever they reach.
// Importing an extract with the region's filter gives the model the whole input gives with
// it, object for object and in the same order (tested through the tile jobs' byte-identical
// packs). The header keeps the input's bounding boxes.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <berann/core/result.hpp>
#include <berann/geo/local_frame.hpp>
#include "bake/geometry/polygon_math.hpp"
#include "bake/osm/osm_import.hpp"

namespace berann::bake {

struct OsmExtract {
  Region region;
  std::string path;  // written (replaced)
  // Written: what it holds, and in which pass over the input.
  std::size_t nodes = 0, ways = 0, relations = 0;
  std::size_t pass = 0;
};

// The writers open at once in one pass over the input (a thread and a file each): more
// extracts take more passes, the first filling the node index, the later ones reading it.
inline constexpr std::size_t kExtractsPerPass = 64;
// A plan of more jobs writes no extracts (its jobs read the whole input): kMaxExtracts /
// kExtractsPerPass passes at most.
inline constexpr std::size_t kMaxExtracts = 1024;

// Writes each extract from `path` (the file `relations` was recorded from, in `frame`); an
// unreadable input or an unwritable extract is an error naming it.
Status write_osm_extracts(const std::string& path, const LocalFrame& frame,
                          const OsmRelationReach& relations, std::vector<OsmExtract>& extracts,
                          const OsmImportOptions& options, bool coastlines = true);

}  // namespace berann::bake
