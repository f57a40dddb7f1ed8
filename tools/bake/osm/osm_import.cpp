#include "bake/osm/osm_import.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <filesystem>
#include <limits>
#include <unordered_map>

#include <osmium/area/assembler.hpp>
#include <osmium/area/multipolygon_manager.hpp>
#include <osmium/handler.hpp>
#include <osmium/handler/node_locations_for_ways.hpp>
#include <osmium/io/any_input.hpp>
#include <osmium/relations/relations_manager.hpp>
#include <osmium/tags/tags_filter.hpp>
#include <osmium/visitor.hpp>

#include "bake/geometry/bounds_grid.hpp"
#include "bake/geometry/polygon_math.hpp"
#include "bake/osm/osm_tags.hpp"
#include "bake/osm/osmium_common.hpp"

namespace berann::bake {

namespace {

using osm::TagLookup;

TagLookup lookup(const osmium::TagList& tags) {
  return [&tags](const char* key) { return tags.get_value_by_key(key); };
}

std::string object_name(const osmium::OSMObject& o) {
  return std::string(osmium::item_type_to_name(o.type())) + "/" + std::to_string(o.id());
}

std::string area_source(const osmium::Area& area) {
  return std::string("osm:") + (area.from_way() ? "way/" : "relation/") +
         std::to_string(area.orig_id());
}

int parse_layer(const char* value) {
  if (value == nullptr) return 0;
  return static_cast<int>(std::strtol(value, nullptr, 10));
}

std::string value_or_empty(const char* v) {
  return v != nullptr ? v : "";
}

// Where each relation the manager assembles completes: its last member way (the one the
// second pass reads last) and that way's place among the relation's members (the manager
// completes the relations waiting on one way in that order, then in their own).
struct Completion {
  osmium::object_id_type way = 0;
  std::uint64_t member = 0;
};
using LastWays = std::unordered_map<osmium::object_id_type, Completion>;

// An OSM id in an ordinal's 56 bits, in the ids' order.
std::uint64_t ordinal_id(osmium::object_id_type id) {
  return static_cast<std::uint64_t>(id) + (std::uint64_t{1} << 55);
}

class Handler : public osmium::handler::Handler {
 public:
  Handler(const LocalFrame& frame, ImportReport& report, std::string file,
          std::vector<Region> regions, const LastWays& last_way,
          std::optional<Region> count_rows_within)
      : frame_(frame),
        report_(report),
        file_(std::move(file)),
        regions_(std::move(regions)),
        last_way_(last_way),
        count_rows_within_(std::move(count_rows_within)) {}

  OsmImport result;
  std::vector<Building> parts;  // building:part areas, attached to their building at the end

  // Whether the objects come in the order the ordinals follow (OsmImport::unsorted).
  void in_order(const char* type, osmium::object_id_type id, osmium::object_id_type& last) {
    if (result.unsorted.empty() && (id <= 0 || id <= last))
      result.unsorted = std::string(type) + "/" + std::to_string(id) +
                        (id <= 0 ? " (an id below 1)"
                                 : " after " + std::string(type) + "/" + std::to_string(last));
    last = std::max(last, id);
  }
  void relation(const osmium::Relation& relation) {
    in_order("relation", relation.id(), last_relation_);
  }

  void node(const osmium::Node& node) {
    in_order("node", node.id(), last_node_);
    const TagLookup tags = lookup(node.tags());
    if (node.tags().empty()) return;
    const std::string kind = osm::landmark_kind(tags);
    if (kind.empty() || osm::is_building(tags)) return;
    Landmark lm;
    lm.position = to_enu(node.location());
    if (outside(Bounds2{lm.position, lm.position})) return;
    lm.source_id = "osm:node/" + std::to_string(node.id());
    lm.ordinal = {ordinal_id(node.id()), 0};
    lm.name = value_or_empty(node.tags()["name"]);
    lm.kind = kind;
    if (auto h = osm::parse_length_m(value_or_empty(node.tags()["height"]))) lm.height_m = *h;
    result.model.landmarks.push_back(std::move(lm));
    report_.count("landmark_point");
  }

  void way(const osmium::Way& way) {
    in_order("way", way.id(), last_way_id_);
    const TagLookup tags = lookup(way.tags());
    const bool highway = osm::is_highway(tags);
    const bool railway = osm::is_railway(tags);
    double waterway_width = 0.0;
    const bool waterway = osm::is_waterway_line(tags, &waterway_width);
    const bool coastline = osm::is_coastline(tags);
    if (!highway && !railway && !waterway && !coastline) return;
    std::vector<glm::dvec2> line;
    line.reserve(way.nodes().size());
    for (const auto& nr : way.nodes()) {
      if (!nr.location().valid()) continue;
      line.push_back(to_enu(nr.location()));
    }
    const std::string kind = highway    ? "highway"
                             : railway  ? "railway"
                             : waterway ? "waterway"
                                        : "coastline";
    if (line.size() < 2) {
      report_.count("rejected:" + kind + ":missing_nodes");
      report_.warn(file_ + ": " + object_name(way) + ": " + kind +
                   " has fewer than 2 nodes with locations, dropped");
      return;
    }
    if (coastline) {
      result.coastlines.push_back(std::move(line));
      report_.count("coastline");
      return;
    }
    const Bounds2 bounds = ring_bounds(line);
    if (waterway) {
      if (outside(bounds)) return;
      Waterway w;
      w.source_id = "osm:way/" + std::to_string(way.id());
      w.ordinal = {ordinal_id(way.id()), 0};
      w.name = value_or_empty(way.tags()["name"]);
      w.centerline = std::move(line);
      w.width_m = waterway_width;
      result.model.waterways.push_back(std::move(w));
      report_.count("waterway");
      return;
    }
    auto cls = osm::street_class(tags);
    if (!cls) {
      report_.count("skipped:highway:" + value_or_empty(way.tags()["highway"]));
      return;
    }
    consider(bounds);
    if (outside(bounds)) return;
    Street s;
    s.source_id = "osm:way/" + std::to_string(way.id());
    s.ordinal = {ordinal_id(way.id()), 0};
    s.name = value_or_empty(way.tags()["name"]);
    s.street_class = *cls;
    s.centerline = std::move(line);
    s.width_m = osm::street_width_m(*cls, tags);
    s.layer = parse_layer(way.tags()["layer"]);
    s.bridge = way.tags()["bridge"] != nullptr && std::string_view(way.tags()["bridge"]) != "no";
    s.tunnel = way.tags()["tunnel"] != nullptr && std::string_view(way.tags()["tunnel"]) != "no";
    if (s.bridge && s.layer <= 0) s.layer = 1;
    if (s.tunnel && s.layer >= 0) s.layer = -1;
    result.model.streets.push_back(std::move(s));
    report_.count(*cls == StreetClass::rail ? "railway" : "street");
  }

  void area(const osmium::Area& area) {
    const TagLookup tags = lookup(area.tags());
    const bool building = osm::is_building(tags);
    const bool part = !building && osm::is_building_part(tags);
    std::string water_kind;
    std::string green_kind;
    const bool water = !building && !part && osm::is_water_area(tags, &water_kind);
    const bool green = !building && !part && !water && osm::is_green_area(tags, &green_kind);
    if (!building && !part && !water && !green) return;
    const std::string kind = building ? "building"
                             : part   ? "building_part"
                             : water  ? "water"
                                      : "green";
    std::vector<Polygon> polygons = to_polygons(area);
    if (!polygons.empty()) {
      Bounds2 bounds;
      for (const Polygon& p : polygons)
        for (const glm::dvec2& q : p.outer) bounds.add(q);
      consider(bounds);
      if (outside(bounds)) return;
    }
    if (polygons.empty()) {
      report_.count("rejected:" + kind + ":invalid_geometry");
      report_.warn(file_ + ": " + area_source(area).substr(4) + ": " + kind +
                   " polygon could not be assembled (open or self-crossing ring), dropped");
      return;
    }
    if (building || part) {
      add_building(area, tags, std::move(polygons), part);
      report_.count(kind);
      return;
    }
    const Ordinal ordinal = ordinal_of(area);
    for (std::size_t i = 0; i < polygons.size(); ++i) {
      Polygon& p = polygons[i];
      Area a;
      a.source_id = area_source(area);
      a.ordinal = ordinal;
      a.ordinal.polygon = static_cast<std::uint32_t>(i);
      a.name = value_or_empty(area.tags()["name"]);
      a.feature_class = water ? FeatureClass::water : FeatureClass::green;
      a.kind = water ? water_kind : green_kind;
      a.leaf_type = value_or_empty(area.tags()["leaf_type"]);
      a.polygon = std::move(p);
      result.model.areas.push_back(std::move(a));
    }
    report_.count(kind);
  }

 private:
  // Whether `bounds` misses a region: then counted.
  bool outside(const Bounds2& bounds) {
    for (const Region& r : regions_) {
      if (r.overlaps(bounds)) continue;
      report_.count("outside_region");
      return true;
    }
    return false;
  }
  void consider(const Bounds2& bounds) {
    result.considered_bounds.add(bounds.min);
    result.considered_bounds.add(bounds.max);
    if (count_rows_within_ && count_rows_within_->overlaps(bounds))
      ++result.rows[static_cast<std::int64_t>(std::floor(bounds.min.y / kCountRowM))];
  }

  glm::dvec2 to_enu(const osmium::Location& loc) const {
    return osmium_common::to_enu(frame_, loc);
  }

  Ring to_ring(const osmium::NodeRefList& nodes) const {
    Ring ring;
    ring.reserve(nodes.size());
    for (const auto& nr : nodes) ring.push_back(to_enu(nr.location()));
    return ring;
  }

  std::vector<Polygon> to_polygons(const osmium::Area& area) const {
    std::vector<Polygon> out;
    for (const auto& outer : area.outer_rings()) {
      Polygon p;
      p.outer = to_ring(outer);
      for (const auto& inner : area.inner_rings(outer)) p.holes.push_back(to_ring(inner));
      if (normalize_polygon(p)) out.push_back(std::move(p));
    }
    return out;
  }

  void add_building(const osmium::Area& area, const TagLookup& tags, std::vector<Polygon> polygons,
                    bool part) {
    const osm::HeightRule h = osm::building_height(tags);
    if (!h.problem.empty()) {
      report_.count("warning:building:height_tag");
      report_.warn(file_ + ": " + area_source(area).substr(4) + ": " + h.problem +
                   ", height from the next rule");
    }
    Building b;
    b.source_id = area_source(area);
    b.ordinal = ordinal_of(area);  // a standalone part's: phase 1 (attach_parts)
    b.name = value_or_empty(area.tags()["name"]);
    b.height_source = h.source;
    b.landmark = osm::is_landmark(tags, h.height_m);
    for (const auto& tag : area.tags()) {
      const std::string_view key(tag.key());
      if (key == "building" || key == "building:part" || key == "amenity" || key == "wikidata" ||
          key == "tourism" || key == "historic" || key == "man_made" ||
          key.rfind("roof:", 0) == 0) {
        b.tags.emplace(tag.key(), tag.value());
      }
    }
    const std::string kind = osm::landmark_kind(tags);
    if (!kind.empty()) b.tags["landmark"] = kind;
    for (Polygon& p : polygons) {
      BuildingPart bp;
      bp.footprint = std::move(p);
      bp.height_m = h.height_m;
      bp.min_height_m = h.min_height_m;
      bp.roof_shape = value_or_empty(area.tags()["roof:shape"]);
      b.parts.push_back(std::move(bp));
    }
    if (part) {
      parts.push_back(std::move(b));
    } else {
      result.model.buildings.push_back(std::move(b));
    }
  }

  // Where an area stands in the order (model.hpp): at its relation's last member way (the
  // second pass completes it there, after the ways before; the relations completed at one way
  // by that way's place among their members, then in their own order), or at its way, after
  // the relations that way completed.
  Ordinal ordinal_of(const osmium::Area& area) const {
    if (area.from_way())
      return {ordinal_id(area.orig_id()), std::numeric_limits<std::uint64_t>::max()};
    const auto it = last_way_.find(area.orig_id());
    const Completion at = it == last_way_.end() ? Completion{area.orig_id(), 0} : it->second;
    return {ordinal_id(at.way),
            (at.member << 44) | (static_cast<std::uint64_t>(area.orig_id()) & ((1ull << 44) - 1))};
  }

  const LocalFrame& frame_;
  ImportReport& report_;
  std::string file_;
  std::vector<Region> regions_;
  osmium::object_id_type last_node_ = 0, last_way_id_ = 0, last_relation_ = 0;
  const LastWays& last_way_;
  std::optional<Region> count_rows_within_;
};

// building:part replaces its building's outline: each part goes to the first building (in
// order) whose footprint contains the part's centroid; parts without one become buildings of
// their own (appended, and no part's building). The buildings are found through a grid of
// their bounds, so the time grows with the parts and the buildings, not with their product.
void attach_parts(std::vector<Building>& buildings, std::vector<Building>& parts,
                  ImportReport& report) {
  if (parts.empty()) return;
  const std::size_t n = buildings.size();
  std::vector<Bounds2> bounds;
  bounds.reserve(n);
  for (const Building& b : buildings) bounds.push_back(footprint_bounds(b));
  const BoundsGrid grid(bounds, 100.0);
  std::vector<std::vector<BuildingPart>> replaced(n);
  for (Building& part : parts) {
    const glm::dvec2 c = polygon_centroid(part.parts.front().footprint);
    std::size_t owner = n;
    grid.visit(c, [&](std::size_t i) {
      if (c.x < bounds[i].min.x || c.x > bounds[i].max.x || c.y < bounds[i].min.y ||
          c.y > bounds[i].max.y)
        return false;
      const auto& own = buildings[i].parts;
      if (std::none_of(own.begin(), own.end(),
                       [&](const BuildingPart& bp) { return point_in_polygon(bp.footprint, c); }))
        return false;
      owner = i;
      return true;
    });
    if (owner == n) {
      report.count("building_part:standalone");
      part.ordinal.major |= ordinal_phase(1);  // after the buildings, in the parts' order
      buildings.push_back(std::move(part));
      continue;
    }
    for (auto& bp : part.parts) replaced[owner].push_back(std::move(bp));
    if (part.landmark) buildings[owner].landmark = true;
    report.count("building_part:attached");
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (replaced[i].empty()) continue;
    buildings[i].parts = std::move(replaced[i]);
    buildings[i].outline_y = {bounds[i].min.y, bounds[i].max.y};
    buildings[i].tags["outline_replaced_by_parts"] = "yes";
  }
}

using osmium_common::FileIndex;
using osmium_common::MemoryIndex;

// The first pass's record of the relations the manager takes: the last of their member ways
// (where the second pass completes them: their ordinal) and, where asked, all of them.
struct RelationRecorder : osmium::handler::Handler {
  RelationRecorder(OsmRelationReach* r, const osmium::TagsFilter& f) : reach(r), filter(f) {}
  OsmRelationReach* reach;  // null: not asked
  const osmium::TagsFilter& filter;
  LastWays last_way;
  void relation(const osmium::Relation& relation) {
    if (!osmium_common::assembled_relation(relation, filter)) return;
    // The largest way id; where it is a member twice, its last place (the one that completes).
    Completion last{std::numeric_limits<osmium::object_id_type>::min(), 0};
    std::uint64_t n = 0;
    for (const osmium::RelationMember& m : relation.members()) {
      if (m.type() == osmium::item_type::way && m.ref() >= last.way) last = {m.ref(), n};
      ++n;
    }
    last_way.emplace(relation.id(), last);
    if (reach == nullptr) return;
    const auto index = static_cast<std::uint32_t>(reach->bounds.size());
    reach->index_of.emplace(relation.id(), index);
    reach->bounds.emplace_back();
    for (const osmium::RelationMember& m : relation.members())
      if (m.type() == osmium::item_type::way) reach->of_way[m.ref()].push_back(index);
  }
  void prepare_for_lookup() {}
};

// The second pass's: each member way's located nodes into its relations' bounds.
struct RelationBounds : osmium::handler::Handler {
  RelationBounds(OsmRelationReach& r, const LocalFrame& f) : reach(r), frame(f) {}
  OsmRelationReach& reach;
  const LocalFrame& frame;
  void way(const osmium::Way& way) {
    if (reach.of_way.empty()) return;
    const auto it = reach.of_way.find(way.id());
    if (it == reach.of_way.end()) return;
    const Bounds2 b = osmium_common::way_bounds(frame, way);
    if (b.empty()) return;
    for (const std::uint32_t r : it->second) {
      reach.bounds[r].add(b.min);
      reach.bounds[r].add(b.max);
    }
  }
};

// The second pass: nodes into `index` (unless the ways carry their locations), ways and
// assembled areas into the handler.
template <typename Index>
void read_features(const osmium::io::File& input, Index* index, Handler& handler,
                   RelationBounds& bounds,
                   osmium::area::MultipolygonManager<osmium::area::Assembler>& manager) {
  osmium::io::Reader reader{input};
  auto areas = manager.handler(
      [&handler](osmium::memory::Buffer&& buffer) { osmium::apply(buffer, handler); });
  if (index == nullptr) {
    osmium::apply(reader, bounds, handler, areas);
  } else {
    osmium::handler::NodeLocationsForWays<Index> locations{*index};
    locations.ignore_errors();
    osmium::apply(reader, locations, bounds, handler, areas);
  }
  reader.close();
}

}  // namespace

Result<NodeIndex> parse_node_index(const std::string& name) {
  if (name == "auto") return NodeIndex::automatic;
  if (name == "memory") return NodeIndex::memory;
  if (name == "file") return NodeIndex::file;
  return Error{"node index \"" + name + "\": expected auto, memory or file"};
}

Result<OsmImport> import_osm(const std::string& path, const LocalFrame& frame, ImportReport& report,
                             const OsmImportOptions& options) {
  if (!std::filesystem::exists(path)) return Error{path + ": no such file"};
  const std::string file = std::filesystem::path(path).filename().string();
  const bool on_file =
      !options.locations_on_ways && osmium_common::node_index_on_file(path, options);
  osmium_common::FdCloser closer;
  if (on_file) {
    auto opened = osmium_common::node_index_file(options.node_index_dir);
    if (!opened.ok()) return opened.error();
    closer.fd = *opened;
  }
  try {
    osmium::io::File input{path};
    osmium::area::Assembler::config_type config;
    config.create_empty_areas = true;  // broken polygons arrive empty and are counted
    const osmium::TagsFilter filter = osmium_common::area_filter();
    osmium::area::MultipolygonManager<osmium::area::Assembler> manager{config, filter};
    OsmRelationReach reach;
    RelationRecorder recorder{options.record_relations ? &reach : nullptr, filter};
    osmium::relations::read_relations(input, manager, recorder);

    Handler handler(frame, report, file, options.regions, recorder.last_way,
                    options.count_rows_within);
    RelationBounds bounds{reach, frame};
    if (options.locations_on_ways) {
      read_features<MemoryIndex>(input, nullptr, handler, bounds, manager);
    } else if (on_file) {
      FileIndex index{closer.fd};
      read_features(input, &index, handler, bounds, manager);
      report.count("osm_node_index:file");
    } else {
      MemoryIndex index;
      read_features(input, &index, handler, bounds, manager);
    }
    handler.result.relations = std::move(reach);
    // Multipolygons whose member ways are not all in the extract never assemble.
    manager.for_each_incomplete_relation([&](const osmium::relations::RelationHandle& handle) {
      const TagLookup tags = lookup(handle->tags());
      const char* kind = osm::is_building(tags)        ? "building"
                         : osm::is_building_part(tags) ? "building_part"
                         : osm::is_water_area(tags)    ? "water"
                         : osm::is_green_area(tags)    ? "green"
                                                       : nullptr;
      if (kind == nullptr) return;
      report.count(std::string("rejected:") + kind + ":incomplete_relation");
      report.warn(file + ": relation/" + std::to_string(handle->id()) + ": " + kind +
                  " multipolygon has members outside the extract, dropped");
    });
    attach_parts(handler.result.model.buildings, handler.parts, report);
    return std::move(handler.result);
  } catch (const std::exception& e) {
    return Error{path + ": not a readable OSM file (" + e.what() + ")"};
  }
}

Result<GeoPoint> osm_extent_center(const std::string& path) {
  if (!std::filesystem::exists(path)) return Error{path + ": no such file"};
  try {
    osmium::io::File input{path};
    osmium::io::Reader header_reader{input, osmium::osm_entity_bits::nothing};
    osmium::Box box = header_reader.header().joined_boxes();
    header_reader.close();
    if (!box.valid()) {
      osmium::io::Reader reader{input, osmium::osm_entity_bits::node};
      while (osmium::memory::Buffer buffer = reader.read()) {
        for (const auto& node : buffer.select<osmium::Node>()) {
          if (node.location().valid()) box.extend(node.location());
        }
      }
      reader.close();
    }
    if (!box.valid()) return Error{path + ": no nodes with locations, cannot place the scene"};
    return GeoPoint{0.5 * (box.bottom_left().lat() + box.top_right().lat()),
                    0.5 * (box.bottom_left().lon() + box.top_right().lon()), 0.0};
  } catch (const std::exception& e) {
    return Error{path + ": not a readable OSM file (" + e.what() + ")"};
  }
}

}  // namespace berann::bake
