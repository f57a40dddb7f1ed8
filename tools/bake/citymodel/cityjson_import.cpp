// CityJSON reader: JSON document (JsonReader) -> SourceBuildings -> assemble_building().
#include <array>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <glm/common.hpp>

#include <berann/core/file_io.hpp>
#include <berann/core/json_reader.hpp>
#include "bake/citymodel/building_assembly.hpp"
#include "bake/citymodel/city_model_common.hpp"

namespace berann::bake {
namespace {

using nlohmann::json;

// CityJSON Lines (CityJSONSeq, .city.jsonl): a "CityJSON" object on the first line, then one
// "CityJSONFeature" object a line; not one JSON document, so the parser stops at line 2.
bool is_cityjson_seq(std::string_view text) {
  const std::size_t eol = text.find('\n');
  if (eol == std::string_view::npos) return false;
  JsonReader first("first line");
  const json header = first.parse(text.substr(0, eol));
  if (first.failed() || !header.is_object()) return false;
  const auto type = header.find("type");
  return type != header.end() && *type == "CityJSON" &&
         text.find("\"CityJSONFeature\"", eol) != std::string_view::npos;
}

Error cityjson_seq_error(const std::string& path) {
  return Error{path +
               ": CityJSON Lines (CityJSONSeq: a \"CityJSON\" header line, then one "
               "\"CityJSONFeature\" a line) is not supported; collect it into one CityJSON file "
               "first (cjseq collect)"};
}

// The document of the CityJSON file `r.source()`, checked for what both readers of it need:
// an object with "type": "CityJSON", a supported "version", "CityObjects" and "vertices".
Result<json> parse_cityjson(JsonReader& r) {
  Result<std::string> text = read_text_file(r.source());
  if (!text) return text.error();
  json doc = r.parse(*text);
  if (r.failed()) return is_cityjson_seq(*text) ? cityjson_seq_error(r.source()) : r.error();
  const JsonValue root = r.root(doc);
  const std::string type = root.is_object() ? root["type"].optional_string() : std::string();
  if (r.failed()) return r.error();
  if (type != "CityJSON")
    return Error{r.source() +
                 ": not CityJSON (expected a JSON object with \"type\": \"CityJSON\")"};
  const JsonValue version = root["version"];
  const std::string v = version.string();
  const double number = std::atof(v.c_str());
  if (!r.failed() && (v.empty() || number < 0.6 || number >= 3.0)) {
    version.fail("CityJSON " + JsonReader::quoted(v) +
                 " is not supported (expected \"0.6\" .. \"2.0\")");
  }
  (void)root["CityObjects"].object();
  (void)root["vertices"].array();
  if (r.failed()) return r.error();
  return doc;
}

// "CRS" (early drafts), metadata.crs.epsg (0.x), metadata.referenceSystem (0.9 .. 2.0); ""
// when the file names none; a member that is neither a name nor an EPSG code fails the reader.
std::string declared_crs(const JsonValue& root) {
  const auto from = [](const JsonValue& j) -> std::string {
    if (j.is_string()) return j.string();
    const JsonValue code = j.is_object() ? j["epsg"] : j;
    if (code.is_number()) return "EPSG:" + std::to_string(code.integer<std::int64_t>());
    j.expected("a CRS name or EPSG code");
    return {};
  };
  const JsonValue meta = root["metadata"];
  if (meta.is_object()) {
    if (meta["referenceSystem"].present()) return from(meta["referenceSystem"]);
    if (meta["crs"].present()) return from(meta["crs"]);
  }
  if (root["CRS"].present()) return from(root["CRS"]);
  return {};
}

struct VertexTransform {
  glm::dvec3 scale{1.0};
  glm::dvec3 translate{0.0};
};

// "transform": {"scale": [3 numbers], "translate": [3 numbers]}, both required when present.
VertexTransform vertex_transform(const JsonValue& root) {
  VertexTransform t;
  const JsonValue j = root["transform"];
  if (!j.present()) return t;
  t.scale = j["scale"].vec3();
  t.translate = j["translate"].vec3();
  return t;
}

// Vertices in the file's CRS; a malformed one becomes NaN (faces using it are dropped).
std::vector<glm::dvec3> source_vertices(const JsonValue& root, JsonReader& r,
                                        std::size_t& malformed) {
  const VertexTransform t = vertex_transform(root);
  const JsonValue list = root["vertices"];
  std::vector<glm::dvec3> out(list.size(), glm::dvec3(std::numeric_limits<double>::quiet_NaN()));
  malformed = 0;
  for (std::size_t i = 0; i < out.size(); ++i) {
    const JsonValue v = list[i];
    r.begin_item();
    glm::dvec3 p(0.0);
    if (v.array(3, JsonValue::kAnySize) >= 3) p = {v[0].number(), v[1].number(), v[2].number()};
    if (r.end_item()) {
      ++malformed;
      continue;
    }
    out[i] = p * t.scale + t.translate;
  }
  return out;
}

double lod_value(const JsonValue& geometry) {
  const JsonValue lod = geometry["lod"];
  if (lod.is_number()) return lod.number();
  if (lod.is_string()) return std::atof(lod.string().c_str());
  return 0.0;
}

// Walks one geometry's boundaries into SourceFaces; a malformed geometry is counted and warned
// about, and the object's other geometries are still read.
class GeometryReader {
 public:
  GeometryReader(JsonReader& r, const std::vector<glm::dvec3>& enu, ImportReport& report)
      : r_(r), enu_(enu), report_(report) {}

  // The "type" of `geometry` ("" when it has none); nullopt, counted and warned about, when
  // the geometry is not an object or its type not a string.
  std::optional<std::string> type_of(const JsonValue& geometry) {
    r_.begin_item();
    std::string type = geometry.object() ? geometry["type"].optional_string() : std::string();
    if (const std::optional<Error> bad = r_.end_item()) {
      report_.count("rejected:geometry:malformed");
      report_.warn(bad->message + "; geometry skipped");
      return std::nullopt;
    }
    return type;
  }

  // Appends the faces of `geometry`, whose type_of() is `type`.
  void read(const JsonValue& geometry, const std::string& type, std::vector<SourceFace>& out) {
    int depth = 0;  // array levels above a surface
    if (type == "MultiSurface" || type == "CompositeSurface")
      depth = 1;
    else if (type == "Solid")
      depth = 2;
    else if (type == "MultiSolid" || type == "CompositeSolid")
      depth = 3;
    else {
      report_.count(skipped_key("geometry:" + (type.empty() ? std::string("untyped") : type)));
      return;
    }
    const std::optional<JsonValue> values = read_semantics(geometry);
    walk(geometry["boundaries"], values, depth, out);
  }

 private:
  // The size of the array `node` of at least `min` elements; nullopt, counted and warned
  // about as a malformed geometry, when it is none.
  std::optional<std::size_t> array_size(const JsonValue& node, std::size_t min = 0) {
    r_.begin_item();
    const std::size_t n = node.array(min, JsonValue::kAnySize);
    if (const std::optional<Error> bad = r_.end_item()) {
      report_.count("rejected:geometry:malformed");
      report_.warn(bad->message);
      return std::nullopt;
    }
    return n;
  }

  // Fills semantic_types_ from "semantics.surfaces" (a malformed surface type is warned
  // about and treated as unknown) and returns "semantics.values", if any.
  std::optional<JsonValue> read_semantics(const JsonValue& geometry) {
    semantic_types_.clear();
    const JsonValue s = geometry["semantics"];
    if (!s.is_object()) return std::nullopt;
    const JsonValue surfaces = s["surfaces"];
    const std::size_t count = surfaces.is_array() ? surfaces.size() : 0;
    for (std::size_t i = 0; i < count; ++i) {
      const JsonValue surface = surfaces[i];
      r_.begin_item();
      std::string type = surface.is_object() ? surface["type"].optional_string() : std::string();
      if (const std::optional<Error> bad = r_.end_item()) {
        report_.count("rejected:semantics:malformed");
        report_.warn(bad->message + "; its faces get no semantics");
      }
      semantic_types_.push_back(std::move(type));
    }
    const JsonValue values = s["values"];
    if (!values.present()) return std::nullopt;
    return values;
  }

  void walk(const JsonValue& node, const std::optional<JsonValue>& values, int depth,
            std::vector<SourceFace>& out) {
    const std::optional<std::size_t> count = array_size(node);
    if (!count) return;
    for (std::size_t i = 0; i < *count; ++i) {
      std::optional<JsonValue> sub;
      if (values && values->is_array() && i < values->size()) sub = (*values)[i];
      if (depth > 1) {
        walk(node[i], sub, depth - 1, out);
        continue;
      }
      // The surface's index into semantic_types_; anything else leaves it unknown.
      const double index = sub && sub->is_number() ? sub->number() : -1.0;
      SurfaceKind kind = SurfaceKind::unknown;
      if (index >= 0.0 && index < static_cast<double>(semantic_types_.size()) &&
          std::trunc(index) == index)
        kind = surface_kind_from_name(semantic_types_[static_cast<std::size_t>(index)]);
      surface(node[i], kind, out);
    }
  }

  bool ring(const JsonValue& indices, Ring3& out) {
    const std::optional<std::size_t> count = array_size(indices);
    if (!count) return false;
    out.clear();
    for (std::size_t k = 0; k < *count; ++k) {
      const JsonValue index = indices[k];
      r_.begin_item();
      const auto i = index.integer<std::int64_t>();
      if (!r_.failed() && (i < 0 || static_cast<std::uint64_t>(i) >= enu_.size())) {
        index.fail("vertex index " + std::to_string(i) + " out of range (the file has " +
                   std::to_string(enu_.size()) + " vertices)");
      }
      if (const std::optional<Error> bad = r_.end_item()) {
        report_.count("rejected:face:bad_vertex_index");
        report_.warn(bad->message + ", face dropped");
        return false;
      }
      const glm::dvec3& p = enu_[static_cast<std::size_t>(i)];
      if (!std::isfinite(p.x)) {
        report_.count("rejected:face:bad_vertex");
        report_.warn(index.message("vertex " + std::to_string(i) +
                                   " is malformed or does not transform to WGS84, face dropped"));
        return false;
      }
      out.push_back(p);
    }
    out = clean_ring(out);
    return true;
  }

  void surface(const JsonValue& rings, SurfaceKind kind, std::vector<SourceFace>& out) {
    const std::optional<std::size_t> count = array_size(rings, 1);
    if (!count) return;
    SourceFace face;
    face.kind = kind;
    if (!ring(rings[0], face.face.outer)) return;
    for (std::size_t r = 1; r < *count; ++r) {
      Ring3 hole;
      if (!ring(rings[r], hole)) return;
      if (hole.size() >= 3) face.face.holes.push_back(std::move(hole));
    }
    out.push_back(std::move(face));
  }

  JsonReader& r_;
  const std::vector<glm::dvec3>& enu_;
  ImportReport& report_;
  std::vector<std::string> semantic_types_;
};

// The faces of an object's highest-LoD geometry (templates only counted).
SourcePart read_part(const std::string& id, const JsonValue& object, GeometryReader& reader) {
  SourcePart part;
  part.id = id;
  const JsonValue geometries = object["geometry"];
  if (!geometries.is_array()) return part;
  struct Typed {
    JsonValue geometry;
    std::string type;
  };
  std::vector<Typed> typed;
  double best = -1.0;
  for (std::size_t i = 0; i < geometries.size(); ++i) {
    const JsonValue geometry = geometries[i];
    std::optional<std::string> type = reader.type_of(geometry);
    if (!type) continue;
    if (*type != "GeometryInstance") best = std::max(best, lod_value(geometry));
    typed.push_back({geometry, std::move(*type)});
  }
  for (const Typed& g : typed)
    if (g.type == "GeometryInstance" || lod_value(g.geometry) == best)
      reader.read(g.geometry, g.type, part.faces);
  return part;
}

std::map<std::string, std::string> scalar_attributes(const JsonValue& object, std::string& name) {
  std::map<std::string, std::string> tags;
  const JsonValue attributes = object["attributes"];
  if (!attributes.is_object()) return tags;
  for (const JsonMember& m : attributes.members()) {
    if (m.value.is_string())
      tags[std::string(m.key)] = m.value.string();
    else if (m.value.is_number() || m.value.is_boolean())
      tags[std::string(m.key)] = m.value.raw()->dump();  // a scalar: dump() does not recurse
  }
  if (auto it = tags.find("name"); it != tags.end()) name = it->second;
  return tags;
}

std::vector<std::string> id_list(const JsonValue& object, const char* key) {
  std::vector<std::string> ids;
  const JsonValue j = object[key];
  if (j.is_string()) ids.push_back(j.string());
  for (std::size_t i = 0; i < (j.is_array() ? j.size() : 0); ++i)
    if (j[i].is_string()) ids.push_back(j[i].string());
  return ids;
}

// Each CityObject's "type" by id ("" when it has none). An object that is not a JSON object
// or whose type is not a string is counted "rejected:object:malformed", warned about once and
// left out; the others are still read.
std::map<std::string, std::string> object_types(const JsonValue& objects, JsonReader& r,
                                                ImportReport& report) {
  std::map<std::string, std::string> types;
  for (const JsonMember& m : objects.members()) {
    r.begin_item();
    std::string type = m.value.object() ? m.value["type"].optional_string() : std::string();
    if (const std::optional<Error> bad = r.end_item()) {
      report.count("rejected:object:malformed");
      report.warn(bad->message + "; object skipped");
      continue;
    }
    types[std::string(m.key)] = std::move(type);
  }
  return types;
}

// The box of the well-formed vertices (min above max when there is none).
SourceBounds vertex_bounds(const std::vector<glm::dvec3>& vertices) {
  SourceBounds b{glm::dvec3(1e300), glm::dvec3(-1e300), {}};
  for (const glm::dvec3& v : vertices) {
    if (!std::isfinite(v.x)) continue;
    b.min = glm::min(b.min, v);
    b.max = glm::max(b.max, v);
  }
  return b;
}

}  // namespace

Result<SourceBounds> cityjson_bounds(const std::string& path, const CityModelOptions& options) {
  JsonReader r(path);
  Result<json> doc = parse_cityjson(r);
  if (!doc) return doc.error();
  const JsonValue root = r.root(*doc);
  const std::string declared = declared_crs(root);
  if (r.failed()) return r.error();
  Result<std::string> crs = resolve_crs(declared, path, options);
  if (!crs) return crs.error();
  SourceBounds b;
  b.crs = *crs;
  const JsonValue meta = root["metadata"];
  if (meta.is_object() && meta["geographicalExtent"].present()) {
    const std::array<double, 6> e = meta["geographicalExtent"].numbers<6>();
    if (r.failed()) return r.error();
    b.min = glm::dvec3(e[0], e[1], e[2]);
    b.max = glm::dvec3(e[3], e[4], e[5]);
    return b;
  }
  std::size_t malformed = 0;
  const std::vector<glm::dvec3> vertices = source_vertices(root, r, malformed);
  if (r.failed()) return r.error();
  const SourceBounds box = vertex_bounds(vertices);
  if (box.min.x > box.max.x) return Error{path + ": no vertices, so no extent"};
  b.min = box.min;
  b.max = box.max;
  return b;
}

Result<std::vector<Building>> import_cityjson(const std::string& path, const LocalFrame& frame,
                                              ImportReport& report,
                                              const CityModelOptions& options) {
  JsonReader r(path);
  Result<json> parsed = parse_cityjson(r);
  if (!parsed) return parsed.error();
  const JsonValue root = r.root(*parsed);
  const std::string declared = declared_crs(root);
  if (r.failed()) return r.error();
  std::size_t malformed = 0;
  std::vector<glm::dvec3> enu = source_vertices(root, r, malformed);
  if (r.failed()) return r.error();
  Result<Reprojector> reprojector =
      make_reprojector(declared, path, options, frame, vertex_bounds(enu), report);
  if (!reprojector) return reprojector.error();

  if (malformed > 0) {
    report.count("rejected:vertex:malformed", malformed);
    report.warn(path + ": " + std::to_string(malformed) +
                " vertices are not [x, y, z] numbers; faces using them are dropped");
  }
  for (glm::dvec3& v : enu)
    if (std::isfinite(v.x)) v = reprojector->to_enu(v.x, v.y, v.z);

  const JsonValue objects = root["CityObjects"];
  const std::map<std::string, std::string> types = object_types(objects, r, report);
  auto type_of = [&](const std::string& id) {
    const auto it = types.find(id);
    return it == types.end() ? std::string() : it->second;
  };
  GeometryReader reader(r, enu, report);
  FaceTriangulator triangulator;
  std::vector<Building> buildings;
  std::set<std::string> claimed_parts;

  // Children listed by the parent, then parts naming it as parent (0.8 "parent"), and their
  // children in turn; each part belongs to the first building that claims it.
  auto add_parts = [&](std::vector<std::string> queue, SourceBuilding& b) {
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const std::string child = queue[q];
      if (type_of(child) != "BuildingPart") continue;
      if (!claimed_parts.insert(child).second) continue;
      b.parts.push_back(read_part(child, objects[child], reader));
      report.count("building_part");
      for (const std::string& grandchild : id_list(objects[child], "children"))
        queue.push_back(grandchild);
    }
  };

  // Parts that name their parent but are not listed in its "children".
  std::map<std::string, std::vector<std::string>> parts_by_parent;
  for (const auto& [id, type] : types) {
    if (type != "BuildingPart") continue;
    for (const std::string& p : id_list(objects[id], "parents")) parts_by_parent[p].push_back(id);
    for (const std::string& p : id_list(objects[id], "parent")) parts_by_parent[p].push_back(id);
  }

  for (const auto& [id, type] : types) {
    if (type != "Building") {
      if (type != "BuildingPart") report.count(skipped_key(type.empty() ? "untyped" : type));
      continue;
    }
    const JsonValue object = objects[id];
    SourceBuilding source;
    source.source_id = "cityjson:" + id;
    source.tags = scalar_attributes(object, source.name);
    SourcePart own = read_part(id, object, reader);
    if (!own.faces.empty()) source.parts.push_back(std::move(own));
    add_parts(id_list(object, "children"), source);
    if (auto it = parts_by_parent.find(id); it != parts_by_parent.end())
      add_parts(it->second, source);
    if (std::optional<Building> b = assemble_building(source, path, triangulator, report))
      buildings.push_back(std::move(*b));
  }

  // Orphans: BuildingParts no Building claimed become buildings of their own.
  for (const auto& [id, type] : types) {
    if (type != "BuildingPart" || claimed_parts.count(id) > 0) continue;
    report.count("building_part:orphan");
    report.warn(path + ": BuildingPart \"" + id + "\" has no parent Building; kept as a building");
    const JsonValue object = objects[id];
    SourceBuilding source;
    source.source_id = "cityjson:" + id;
    source.tags = scalar_attributes(object, source.name);
    source.parts.push_back(read_part(id, object, reader));
    if (std::optional<Building> b = assemble_building(source, path, triangulator, report))
      buildings.push_back(std::move(*b));
  }
  return buildings;
}

}  // namespace berann::bake
