#include "bake/osm/osm_extracts.hpp"

#include <algorithm>
#include <exception>
#include <filesystem>
#include <memory>
#include <stdexcept>

#include <osmium/handler.hpp>
#include <osmium/handler/node_locations_for_ways.hpp>
#include <osmium/io/any_input.hpp>
#include <osmium/io/pbf_output.hpp>
#include <osmium/io/writer.hpp>
#include <osmium/visitor.hpp>

#include "bake/osm/osm_tags.hpp"
#include "bake/osm/osmium_common.hpp"

namespace berann::bake {
namespace {

using osmium_common::FileIndex;
using osmium_common::MemoryIndex;

constexpr std::size_t kFlushBytes = std::size_t{4} << 20;

// An extract that could not be written (not the input's fault).
struct ExtractWriteError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// f(), its exception naming the extract.
template <typename F>
auto guard(const OsmExtract& e, F&& f) {
  try {
    return f();
  } catch (const std::exception& ex) {
    throw ExtractWriteError(e.path + ": cannot be written (" + ex.what() + ")");
  }
}

// Each object of the input into the extracts it reaches, a buffer each, written as it fills.
class ExtractRouter : public osmium::handler::Handler {
 public:
  ExtractRouter(const LocalFrame& frame, const OsmRelationReach& relations,
                const std::vector<Region>& filters, bool coastlines,
                std::vector<OsmExtract*> extracts, const osmium::io::Header& header)
      : frame_(frame),
        relations_(relations),
        filters_(filters),
        coastlines_(coastlines),
        extracts_(std::move(extracts)) {
    for (OsmExtract* e : extracts_) {
      osmium::io::File file{e->path, "pbf"};
      file.set("locations_on_ways", true);
      file.set("add_metadata", "false");
      writers_.push_back(guard(*e, [&] {
        return std::make_unique<osmium::io::Writer>(file, header, osmium::io::overwrite::allow);
      }));
      buffers_.emplace_back(kFlushBytes + (1 << 20), osmium::memory::Buffer::auto_grow::yes);
    }
  }

  void node(const osmium::Node& node) {
    if (node.tags().empty() || !node.location().valid()) return;
    const glm::dvec2 p = osmium_common::to_enu(frame_, node.location());
    const Bounds2 b{p, p};
    if (!passes(b)) return;
    for (std::size_t k = 0; k < extracts_.size(); ++k)
      if (extracts_[k]->region.overlaps(b)) add(k, node, extracts_[k]->nodes);
  }

  void way(const osmium::Way& way) {
    const auto member = relations_.of_way.find(way.id());
    const bool is_member = member != relations_.of_way.end();
    if (way.tags().empty() && !is_member) return;  // nothing the import reads
    const osm::TagLookup tags = [&way](const char* key) {
      return way.tags().get_value_by_key(key);
    };
    // Every coastline in every extract where the sea is assembled from them; else none but
    // the multipolygons' members.
    const bool is_coastline = osm::is_coastline(tags);
    if (is_coastline && !coastlines_ && !is_member) return;
    const bool coastline = is_coastline && coastlines_;
    const Bounds2 b = osmium_common::way_bounds(frame_, way);
    const bool own = passes(b);
    // The relations it is a member of that pass the filters: their extracts need it too.
    std::vector<std::uint32_t> of;
    if (is_member)
      for (const std::uint32_t r : member->second)
        if (passes(relations_.bounds[r])) of.push_back(r);
    if (!coastline && !own && of.empty()) return;
    for (std::size_t k = 0; k < extracts_.size(); ++k) {
      const Region& region = extracts_[k]->region;
      bool keep = coastline || (own && region.overlaps(b));
      for (std::size_t i = 0; i < of.size() && !keep; ++i)
        keep = region.overlaps(relations_.bounds[of[i]]);
      if (keep) add(k, way, extracts_[k]->ways);
    }
  }

  void relation(const osmium::Relation& relation) {
    const auto it = relations_.index_of.find(relation.id());
    if (it == relations_.index_of.end()) return;
    const Bounds2& b = relations_.bounds[it->second];
    if (!passes(b)) return;
    for (std::size_t k = 0; k < extracts_.size(); ++k)
      if (extracts_[k]->region.overlaps(b)) add(k, relation, extracts_[k]->relations);
  }

  void close() {
    for (std::size_t k = 0; k < extracts_.size(); ++k) {
      write_out(k);
      guard(*extracts_[k], [&] {
        writers_[k]->close();
        return 0;
      });
    }
  }

 private:
  // Whether `b` reaches every filter (the import's own test: the extract holds no more).
  bool passes(const Bounds2& b) const {
    if (b.empty()) return false;
    for (const Region& f : filters_)
      if (!f.overlaps(b)) return false;
    return true;
  }

  void add(std::size_t k, const osmium::OSMObject& object, std::size_t& count) {
    buffers_[k].add_item(object);
    buffers_[k].commit();
    ++count;
    if (buffers_[k].committed() >= kFlushBytes) write_out(k);
  }

  void write_out(std::size_t k) {
    if (buffers_[k].committed() == 0) return;
    osmium::memory::Buffer full{kFlushBytes + (1 << 20), osmium::memory::Buffer::auto_grow::yes};
    std::swap(full, buffers_[k]);
    guard(*extracts_[k], [&] {
      (*writers_[k])(std::move(full));
      return 0;
    });
  }

  const LocalFrame& frame_;
  const OsmRelationReach& relations_;
  const std::vector<Region>& filters_;
  bool coastlines_ = true;
  std::vector<OsmExtract*> extracts_;
  std::vector<std::unique_ptr<osmium::io::Writer>> writers_;
  std::vector<osmium::memory::Buffer> buffers_;
};

// The ways' node locations from an index filled by an earlier pass (what
// NodeLocationsForWays looks up, negative ids unlocated as its default store leaves them).
template <typename Index>
struct LookUpLocations : osmium::handler::Handler {
  explicit LookUpLocations(const Index& i) : index(i) {}
  const Index& index;
  void way(osmium::Way& way) const {
    for (osmium::NodeRef& nr : way.nodes())
      nr.set_location(
          nr.ref() >= 0 ? index.get_noexcept(static_cast<osmium::unsigned_object_id_type>(nr.ref()))
                        : osmium::Location{});
  }
};

// One pass, every object routed: the first fills the node index as it locates the ways, the
// later ones look the locations up.
template <typename Index>
void route_pass(const osmium::io::File& input, Index& index, bool first, const LocalFrame& frame,
                const OsmRelationReach& relations, const std::vector<Region>& filters,
                bool coastlines, std::vector<OsmExtract*> group) {
  osmium::io::Reader reader{input};
  const osmium::io::Header input_header = reader.header();  // a copy: boxes() is a reference
  osmium::io::Header header;
  for (const osmium::Box& box : input_header.boxes()) header.add_box(box);
  header.set("generator", "berann-bake plan (an extract of a tile job's region)");
  ExtractRouter router{frame, relations, filters, coastlines, std::move(group), header};
  if (first) {
    osmium::handler::NodeLocationsForWays<Index> locations{index};
    locations.ignore_errors();
    osmium::apply(reader, locations, router);
    index.sort();  // for the later passes' lookups, whatever the input's order
  } else {
    LookUpLocations<Index> locations{index};
    osmium::apply(reader, locations, router);
  }
  reader.close();
  router.close();
}

template <typename Index>
void route_passes(const osmium::io::File& input, Index& index, const LocalFrame& frame,
                  const OsmRelationReach& relations, const std::vector<Region>& filters,
                  bool coastlines, std::vector<OsmExtract>& extracts) {
  for (std::size_t first = 0; first < extracts.size(); first += kExtractsPerPass) {
    std::vector<OsmExtract*> group;
    for (std::size_t k = first; k < std::min(extracts.size(), first + kExtractsPerPass); ++k) {
      extracts[k].nodes = extracts[k].ways = extracts[k].relations = 0;
      extracts[k].pass = first / kExtractsPerPass;
      group.push_back(&extracts[k]);
    }
    route_pass(input, index, first == 0, frame, relations, filters, coastlines, std::move(group));
  }
}

}  // namespace

Status write_osm_extracts(const std::string& path, const LocalFrame& frame,
                          const OsmRelationReach& relations, std::vector<OsmExtract>& extracts,
                          const OsmImportOptions& options, bool coastlines) {
  if (!std::filesystem::exists(path)) return Error{path + ": no such file"};
  const bool on_file = osmium_common::node_index_on_file(path, options);
  try {
    const osmium::io::File input{path};
    if (on_file) {
      auto fd = osmium_common::node_index_file(options.node_index_dir);
      if (!fd.ok()) return fd.error();
      const osmium_common::FdCloser closer{*fd};
      FileIndex index{closer.fd};
      route_passes(input, index, frame, relations, options.regions, coastlines, extracts);
    } else {
      MemoryIndex index;
      route_passes(input, index, frame, relations, options.regions, coastlines, extracts);
    }
  } catch (const ExtractWriteError& e) {
    return Error{e.what()};
  } catch (const std::exception& e) {
    return Error{path + ": not a readable OSM file, or its node index not writable (" +
                 std::string(e.what()) + ")"};
  }
  return ok_status();
}

}  // namespace berann::bake
