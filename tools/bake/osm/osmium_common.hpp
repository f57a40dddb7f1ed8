// What the OSM import (osm_import.cpp) and the extracts (osm_extracts.cpp) read the same way:
// the node location index (in memory or in an unlinked file), the tags that make a
// multipolygon relation an area, and a way's bounds in the local frame. Internal to osm/.
#pragma once

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

#include <unistd.h>

#include <osmium/index/map/flex_mem.hpp>
#include <osmium/index/map/sparse_file_array.hpp>
#include <osmium/osm/relation.hpp>
#include <osmium/osm/way.hpp>
#include <osmium/tags/taglist.hpp>
#include <osmium/tags/tags_filter.hpp>

#include <berann/core/result.hpp>
#include <berann/geo/local_frame.hpp>
#include "bake/geometry/polygon_math.hpp"
#include "bake/osm/osm_import.hpp"

namespace berann::bake::osmium_common {

using MemoryIndex = osmium::index::map::FlexMem<osmium::unsigned_object_id_type, osmium::Location>;
using FileIndex =
    osmium::index::map::SparseFileArray<osmium::unsigned_object_id_type, osmium::Location>;

// Whether the node locations of `path` go to an index file (options.node_index).
inline bool node_index_on_file(const std::string& path, const OsmImportOptions& options) {
  std::error_code size_error;
  const std::uintmax_t bytes = std::filesystem::file_size(path, size_error);
  return options.node_index == NodeIndex::file || (options.node_index == NodeIndex::automatic &&
                                                   !size_error && bytes >= kFileNodeIndexFromBytes);
}

// An unlinked file for the node index in `dir`: the fd, or an error naming the directory.
inline Result<int> node_index_file(const std::string& dir_in) {
  std::error_code ec;
  const std::string dir =
      dir_in.empty() ? std::filesystem::temp_directory_path(ec).string() : dir_in;
  if (ec) return Error{"node index: no temporary directory (" + ec.message() + ")"};
  std::string name = dir + "/berann-nodes-XXXXXX";
  const int fd = ::mkstemp(name.data());
  if (fd < 0)
    return Error{"node index: cannot create a file in " + dir + ": " + std::strerror(errno)};
  ::unlink(name.c_str());
  return fd;
}

// Closes the index file when the read is done.
struct FdCloser {
  int fd = -1;
  FdCloser() = default;
  explicit FdCloser(int f) : fd(f) {}
  FdCloser(const FdCloser&) = delete;
  FdCloser& operator=(const FdCloser&) = delete;
  ~FdCloser() {
    if (fd >= 0) ::close(fd);
  }
};

// The relations' tags the import assembles areas of (buildings, their parts, water, green).
inline osmium::TagsFilter area_filter() {
  osmium::TagsFilter filter{false};
  for (const char* key :
       {"building", "building:part", "natural", "waterway", "landuse", "leisure", "water"}) {
    filter.add_rule(true, osmium::TagMatcher{key});
  }
  return filter;
}

// Whether libosmium's MultipolygonManager takes `relation` (its new_relation, 2.19): a
// multipolygon or boundary with a tag of `filter` and a way among its members.
inline bool assembled_relation(const osmium::Relation& relation, const osmium::TagsFilter& filter) {
  const char* type = relation.tags().get_value_by_key("type");
  if (type == nullptr) return false;
  if (std::strcmp(type, "multipolygon") != 0 && std::strcmp(type, "boundary") != 0) return false;
  if (!osmium::tags::match_any_of(relation.tags(), filter)) return false;
  for (const osmium::RelationMember& m : relation.members())
    if (m.type() == osmium::item_type::way) return true;
  return false;
}

inline glm::dvec2 to_enu(const LocalFrame& frame, const osmium::Location& loc) {
  const glm::dvec3 p = frame.to_enu({loc.lat(), loc.lon(), 0.0});
  return {p.x, p.y};
}

// The bounds of a way's located nodes (ENU); empty where none is located.
inline Bounds2 way_bounds(const LocalFrame& frame, const osmium::Way& way) {
  Bounds2 b;
  for (const osmium::NodeRef& nr : way.nodes())
    if (nr.location().valid()) b.add(to_enu(frame, nr.location()));
  return b;
}

}  // namespace berann::bake::osmium_common
