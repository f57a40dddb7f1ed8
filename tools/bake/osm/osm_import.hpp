// OpenStreetMap import (.osm.pbf, .osm, .osm.bz2) through libosmium: buildings (and
// building:part replacing their building's outline), multipolygons with holes, streets and
// railways by class with widths and names, bridges/tunnels by layer, water areas and
// waterways, coastline ways, green spaces by kind with leaf type, point landmarks. Tag rules:
// osm_tags.hpp. Every dropped object is counted in the report with a warning naming the file
// and the object ("monaco.osm.pbf: way/123: ..."); a truncated or unreadable file is an error.
// Does not clip, triangulate or decide LoA (scene_builder.hpp does).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include <berann/core/result.hpp>
#include <berann/geo/local_frame.hpp>
#include "bake/geometry/polygon_math.hpp"
#include "bake/import_report.hpp"
#include "bake/model.hpp"

namespace berann::bake {

// The multipolygon relations the import assembles, each with the bounds (ENU) of its member
// ways that have located nodes: what keeps a relation and all its members together in an
// extract of a region (osm_extracts.hpp). Recorded where OsmImportOptions::record_relations.
struct OsmRelationReach {
  std::unordered_map<std::int64_t, std::uint32_t> index_of;             // relation id -> index
  std::vector<Bounds2> bounds;                                          // by index
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> of_way;  // way id -> indices
};

struct OsmImport {
  CityModel model;
  std::vector<std::vector<glm::dvec2>> coastlines;  // natural=coastline ways, land on the left
  // What every building (its outline and each part), street and area (its rings) the import
  // tested spans, kept or left outside the regions: the frame the sea is assembled in, the
  // same whatever the regions (an import kept to no region at all gives it, and the
  // coastlines, without the model).
  Bounds2 considered_bounds;
  OsmRelationReach relations;  // OsmImportOptions::record_relations
  // With OsmImportOptions::count_rows_within: how many of the considered objects reaching
  // into it begin (their bounds' bottom) in each row kCountRowM tall (ENU y: the row's index,
  // floor(y / kCountRowM)), what the plan cuts its strips by.
  std::map<std::int64_t, std::uint64_t> rows;
  // The first object out of the order the ordinals follow (model.hpp: each kind's ids
  // ascending, each above 0; "way/-3 (an id below 1)"), "" where every one is in it.
  std::string unsorted;
};

// Where the ways' node locations are kept while the file is read: in memory (libosmium's
// FlexMem, sparse or dense by the ids' spread), or in a sparse index file in `node_index_dir`
// (libosmium's SparseFileArray, 16 bytes a node, mapped: its pages are the page cache's, not
// the bake's heap). The file is unlinked as soon as it is open, so nothing is left behind.
// Automatic: the file for an input of kFileNodeIndexFromBytes or more.
enum class NodeIndex { automatic, memory, file };
inline constexpr std::uintmax_t kFileNodeIndexFromBytes = std::uintmax_t{256} << 20;
struct OsmImportOptions {
  NodeIndex node_index = NodeIndex::automatic;
  std::string node_index_dir;  // "": the system's temporary directory
  // Only what reaches into each of these (ENU: a route corridor's reach, a tile job's cells
  // and their halo), so that the import holds them and not the whole input; the coastlines
  // are kept whole (the sea is assembled from all of them). Counted as "outside_region".
  // None: everything.
  std::vector<Region> regions;
  // The file carries its node locations on its ways (an extract, osm_extracts.hpp): no node
  // index is built, and a way's node without one stays unlocated.
  bool locations_on_ways = false;
  bool record_relations = false;            // OsmImport::relations
  std::optional<Region> count_rows_within;  // OsmImport::rows
};
inline constexpr double kCountRowM = 100.0;
// "auto", "memory", "file"; anything else is an error naming it.
Result<NodeIndex> parse_node_index(const std::string& name);

Result<OsmImport> import_osm(const std::string& path, const LocalFrame& frame, ImportReport& report,
                             const OsmImportOptions& options = {});

// The centre of the file's header bounding box, or of its nodes where the header has none:
// the default scene origin when no route is given.
Result<GeoPoint> osm_extent_center(const std::string& path);

}  // namespace berann::bake
