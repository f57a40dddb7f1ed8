// CityJSON reader: nlohmann-json document -> SourceBuildings -> assemble_building().
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <glm/common.hpp>
#include <nlohmann/json.hpp>

#include "bake/citymodel/building_assembly.hpp"
#include "bake/citymodel/city_model_common.hpp"
#include "core/file_io.hpp"

namespace berann::bake {
namespace {

using nlohmann::json;

// A JSON value as a message shows it: at most about 40 characters.
std::string shown(const json& j) {
  const std::string text = j.dump();
  return text.size() > 40 ? text.substr(0, 37) + "..." : text;
}

// Typed reads of the parsed document's members. A member of the wrong type is an Error naming
// the file and its JSON path (`x.city.json: CityObjects["b"].type is 5, expected a string`),
// never nlohmann's type_error; callers decide whether that loses the file or one object.
class JsonFields {
 public:
  explicit JsonFields(const std::string& path) : path_(path) {}

  const std::string& path() const { return path_; }

  // object[key] when it is a string; "" when `object` has no such member.
  Result<std::string> string_member(const json& object, const char* key,
                                    const std::string& at) const {
    if (!object.is_object() || !object.contains(key)) return std::string();
    const json& j = object[key];
    if (!j.is_string()) return wrong(at, key, shown(j), "a string");
    return j.get<std::string>();
  }

  // object[key] as an array of exactly `count` finite numbers.
  Result<std::vector<double>> number_member(const json& object, const char* key, std::size_t count,
                                            const std::string& at) const {
    const std::string expected = "an array of " + std::to_string(count) + " numbers";
    if (!object.is_object() || !object.contains(key)) return wrong(at, key, "missing", expected);
    const json& j = object[key];
    if (!j.is_array() || j.size() != count) return wrong(at, key, shown(j), expected);
    std::vector<double> numbers;
    for (const json& e : j) {
      if (!e.is_number() || !std::isfinite(e.get<double>()))
        return wrong(at, key, shown(j), expected);
      numbers.push_back(e.get<double>());
    }
    return numbers;
  }

 private:
  Error wrong(const std::string& at, const char* key, const std::string& found,
              const std::string& expected) const {
    return Error{path_ + ": " + (at.empty() ? std::string() : at + ".") + key + " is " + found +
                 ", expected " + expected};
  }

  const std::string& path_;
};

std::string object_at(const std::string& id) {
  return "CityObjects[\"" + id + "\"]";
}

Result<json> parse_cityjson(const std::string& path) {
  Result<std::string> text = read_text_file(path);
  if (!text) return text.error();
  json doc;
  try {
    doc = json::parse(*text);
  } catch (const json::exception& e) {
    // e.what() names the line and column: "parse error at line 3, column 5: ...", or the
    // number that does not fit a double (out_of_range.406).
    return Error{path + ": invalid JSON: " + e.what()};
  }
  const JsonFields fields(path);
  Result<std::string> type = fields.string_member(doc, "type", "");
  if (!type) return type.error();
  if (!doc.is_object() || *type != "CityJSON")
    return Error{path + ": not CityJSON (expected a JSON object with \"type\": \"CityJSON\")"};
  const json& version = doc["version"];
  const std::string v = version.is_string() ? version.get<std::string>() : "";
  const double number = std::atof(v.c_str());
  if (v.empty() || number < 0.6 || number >= 3.0)
    return Error{path + ": CityJSON version '" + (version.is_null() ? "" : version.dump()) +
                 "' not supported (expected \"0.6\" .. \"2.0\")"};
  if (!doc["CityObjects"].is_object() || !doc["vertices"].is_array())
    return Error{path + ": CityJSON without \"CityObjects\" object or \"vertices\" array"};
  return doc;
}

// "CRS" (early drafts), metadata.crs.epsg (0.x), metadata.referenceSystem (0.9 .. 2.0); ""
// when the file names none, an error when the member it has is neither a name nor a code.
Result<std::string> declared_crs(const json& doc, const JsonFields& fields) {
  auto from = [&](const json& j, const std::string& at) -> Result<std::string> {
    if (j.is_string()) return j.get<std::string>();
    if (j.is_number_integer()) return "EPSG:" + std::to_string(j.get<long long>());
    if (j.is_object() && j.contains("epsg") && j["epsg"].is_number_integer())
      return "EPSG:" + std::to_string(j["epsg"].get<long long>());
    return Error{fields.path() + ": " + at + " is " + shown(j) +
                 ", expected a CRS name or EPSG code"};
  };
  if (doc.contains("metadata") && doc["metadata"].is_object()) {
    const json& m = doc["metadata"];
    if (m.contains("referenceSystem"))
      return from(m["referenceSystem"], "metadata.referenceSystem");
    if (m.contains("crs")) return from(m["crs"], "metadata.crs");
  }
  if (doc.contains("CRS")) return from(doc["CRS"], "CRS");
  return std::string();
}

struct VertexTransform {
  glm::dvec3 scale{1.0};
  glm::dvec3 translate{0.0};
};

// "transform": {"scale": [3 numbers], "translate": [3 numbers]}, both required when present.
Result<VertexTransform> vertex_transform(const json& doc, const JsonFields& fields) {
  VertexTransform t;
  if (!doc.contains("transform")) return t;
  const json& j = doc["transform"];
  Result<std::vector<double>> scale = fields.number_member(j, "scale", 3, "transform");
  if (!scale) return scale.error();
  Result<std::vector<double>> translate = fields.number_member(j, "translate", 3, "transform");
  if (!translate) return translate.error();
  t.scale = glm::dvec3((*scale)[0], (*scale)[1], (*scale)[2]);
  t.translate = glm::dvec3((*translate)[0], (*translate)[1], (*translate)[2]);
  return t;
}

// Vertices in the file's CRS; a malformed one becomes NaN (faces using it are dropped).
Result<std::vector<glm::dvec3>> source_vertices(const json& doc, const JsonFields& fields,
                                                std::size_t& malformed) {
  Result<VertexTransform> transform = vertex_transform(doc, fields);
  if (!transform) return transform.error();
  const VertexTransform& t = *transform;
  const json& list = doc["vertices"];
  std::vector<glm::dvec3> out(list.size(), glm::dvec3(std::numeric_limits<double>::quiet_NaN()));
  malformed = 0;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const json& v = list[i];
    if (!v.is_array() || v.size() < 3 || !v[0].is_number() || !v[1].is_number() ||
        !v[2].is_number()) {
      ++malformed;
      continue;
    }
    for (int k = 0; k < 3; ++k) out[i][k] = v[k].get<double>() * t.scale[k] + t.translate[k];
  }
  return out;
}

double lod_value(const json& geometry) {
  const json& lod = geometry.contains("lod") ? geometry["lod"] : json();
  if (lod.is_number()) return lod.get<double>();
  if (lod.is_string()) return std::atof(lod.get<std::string>().c_str());
  return 0.0;
}

// Walks one geometry's boundaries into SourceFaces; a malformed geometry is counted and warned
// about, and the object's other geometries are still read.
class GeometryReader {
 public:
  GeometryReader(const JsonFields& fields, const std::vector<glm::dvec3>& enu, ImportReport& report)
      : fields_(fields), enu_(enu), report_(report) {}

  // The "type" of `geometry` (at JSON path `where`); nullopt, counted and warned about, when
  // the geometry is not an object or its type not a string.
  std::optional<std::string> type_of(const json& geometry, const std::string& where) {
    where_ = where;
    if (!geometry.is_object()) {
      malformed("is " + shown(geometry) + ", expected an object");
      return std::nullopt;
    }
    Result<std::string> type = fields_.string_member(geometry, "type", where);
    if (!type) {
      malformed_error(type.error());
      return std::nullopt;
    }
    return *type;
  }

  // Appends the faces of `geometry`, whose type_of() is `type`.
  void read(const json& geometry, const std::string& type, const std::string& where,
            std::vector<SourceFace>& out) {
    where_ = where;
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
    const json* values = read_semantics(geometry);
    if (!geometry.contains("boundaries")) {
      malformed("no \"boundaries\"");
      return;
    }
    walk(geometry["boundaries"], values, depth, where + ".boundaries", out);
  }

 private:
  void malformed(const std::string& what) {
    report_.count("rejected:geometry:malformed");
    report_.warn(fields_.path() + ": " + where_ + ": " + what);
  }
  void malformed_error(const Error& e) {
    report_.count("rejected:geometry:malformed");
    report_.warn(e.message + "; geometry skipped");
  }

  // Fills semantic_types_ from "semantics.surfaces" (a malformed surface type is warned
  // about and treated as unknown) and returns "semantics.values", if any.
  const json* read_semantics(const json& geometry) {
    semantic_types_.clear();
    if (!geometry.contains("semantics") || !geometry["semantics"].is_object()) return nullptr;
    const json& s = geometry["semantics"];
    if (s.contains("surfaces") && s["surfaces"].is_array()) {
      const json& surfaces = s["surfaces"];
      for (std::size_t i = 0; i < surfaces.size(); ++i) {
        Result<std::string> type = fields_.string_member(
            surfaces[i], "type", where_ + ".semantics.surfaces[" + std::to_string(i) + "]");
        if (!type) {
          report_.count("rejected:semantics:malformed");
          report_.warn(type.error().message + "; its faces get no semantics");
        }
        semantic_types_.push_back(type ? *type : std::string());
      }
    }
    return s.contains("values") ? &s["values"] : nullptr;
  }

  void walk(const json& node, const json* values, int depth, const std::string& at,
            std::vector<SourceFace>& out) {
    if (!node.is_array()) {
      malformed(at + " is not an array");
      return;
    }
    for (std::size_t i = 0; i < node.size(); ++i) {
      const json* sub =
          values != nullptr && values->is_array() && i < values->size() ? &(*values)[i] : nullptr;
      const std::string sub_at = at + "[" + std::to_string(i) + "]";
      if (depth > 1) {
        walk(node[i], sub, depth - 1, sub_at, out);
      } else {
        SurfaceKind kind = SurfaceKind::unknown;
        if (sub != nullptr && sub->is_number_unsigned() &&
            sub->get<std::size_t>() < semantic_types_.size())
          kind = surface_kind_from_name(semantic_types_[sub->get<std::size_t>()]);
        surface(node[i], kind, sub_at, out);
      }
    }
  }

  bool ring(const json& indices, const std::string& at, Ring3& out) {
    if (!indices.is_array()) {
      malformed(at + " is not an array of vertex indices");
      return false;
    }
    out.clear();
    for (std::size_t k = 0; k < indices.size(); ++k) {
      const json& index = indices[k];
      if (!index.is_number_unsigned() || index.get<std::size_t>() >= enu_.size()) {
        report_.count("rejected:face:bad_vertex_index");
        report_.warn(fields_.path() + ": " + at + "[" + std::to_string(k) + "]: vertex index " +
                     shown(index) + " out of range (the file has " + std::to_string(enu_.size()) +
                     " vertices), face dropped");
        return false;
      }
      const glm::dvec3& p = enu_[index.get<std::size_t>()];
      if (!std::isfinite(p.x)) {
        report_.count("rejected:face:bad_vertex");
        report_.warn(fields_.path() + ": " + at + "[" + std::to_string(k) + "]: vertex " +
                     index.dump() + " is malformed or does not transform to WGS84, face dropped");
        return false;
      }
      out.push_back(p);
    }
    out = clean_ring(out);
    return true;
  }

  void surface(const json& rings, SurfaceKind kind, const std::string& at,
               std::vector<SourceFace>& out) {
    if (!rings.is_array() || rings.empty()) {
      malformed(at + " is not a non-empty array of rings");
      return;
    }
    SourceFace face;
    face.kind = kind;
    if (!ring(rings[0], at + "[0]", face.face.outer)) return;
    for (std::size_t r = 1; r < rings.size(); ++r) {
      Ring3 hole;
      if (!ring(rings[r], at + "[" + std::to_string(r) + "]", hole)) return;
      if (hole.size() >= 3) face.face.holes.push_back(std::move(hole));
    }
    out.push_back(std::move(face));
  }

  const JsonFields& fields_;
  const std::vector<glm::dvec3>& enu_;
  ImportReport& report_;
  std::string where_;
  std::vector<std::string> semantic_types_;
};

// The faces of an object's highest-LoD geometry (templates only counted).
SourcePart read_part(const std::string& id, const json& object, GeometryReader& reader) {
  SourcePart part;
  part.id = id;
  if (!object.contains("geometry") || !object["geometry"].is_array()) return part;
  const json& geometries = object["geometry"];
  struct Typed {
    std::size_t index;
    std::string type;
    std::string where;
  };
  std::vector<Typed> typed;
  double best = -1.0;
  for (std::size_t i = 0; i < geometries.size(); ++i) {
    std::string where = object_at(id) + ".geometry[" + std::to_string(i) + "]";
    std::optional<std::string> type = reader.type_of(geometries[i], where);
    if (!type) continue;
    if (*type != "GeometryInstance") best = std::max(best, lod_value(geometries[i]));
    typed.push_back({i, std::move(*type), std::move(where)});
  }
  for (const Typed& g : typed)
    if (g.type == "GeometryInstance" || lod_value(geometries[g.index]) == best)
      reader.read(geometries[g.index], g.type, g.where, part.faces);
  return part;
}

std::map<std::string, std::string> scalar_attributes(const json& object, std::string& name) {
  std::map<std::string, std::string> tags;
  if (!object.contains("attributes") || !object["attributes"].is_object()) return tags;
  for (const auto& [key, value] : object["attributes"].items()) {
    if (value.is_string())
      tags[key] = value.get<std::string>();
    else if (value.is_number() || value.is_boolean())
      tags[key] = value.dump();
  }
  if (auto it = tags.find("name"); it != tags.end()) name = it->second;
  return tags;
}

std::vector<std::string> id_list(const json& object, const char* key) {
  std::vector<std::string> ids;
  if (!object.contains(key)) return ids;
  const json& j = object[key];
  if (j.is_string()) ids.push_back(j.get<std::string>());
  if (j.is_array())
    for (const json& e : j)
      if (e.is_string()) ids.push_back(e.get<std::string>());
  return ids;
}

// Each CityObject's "type" by id. An object that is not a JSON object or whose type is not a
// string is counted "rejected:object:malformed", warned about once and left out; the others
// are still read.
std::map<std::string, std::string> object_types(const json& objects, const JsonFields& fields,
                                                ImportReport& report) {
  std::map<std::string, std::string> types;
  for (const auto& [id, object] : objects.items()) {
    Result<std::string> type =
        object.is_object()
            ? fields.string_member(object, "type", object_at(id))
            : Result<std::string>(Error{fields.path() + ": " + object_at(id) + " is " +
                                        shown(object) + ", expected an object"});
    if (!type) {
      report.count("rejected:object:malformed");
      report.warn(type.error().message + "; object skipped");
      continue;
    }
    types[id] = *type;
  }
  return types;
}

}  // namespace

Result<SourceBounds> cityjson_bounds(const std::string& path, const CityModelOptions& options) {
  Result<json> doc = parse_cityjson(path);
  if (!doc) return doc.error();
  const JsonFields fields(path);
  Result<std::string> declared = declared_crs(*doc, fields);
  if (!declared) return declared.error();
  Result<std::string> crs = resolve_crs(*declared, path, options);
  if (!crs) return crs.error();
  SourceBounds b;
  b.crs = *crs;
  const json& meta = doc->contains("metadata") ? (*doc)["metadata"] : json();
  if (meta.is_object() && meta.contains("geographicalExtent")) {
    Result<std::vector<double>> e = fields.number_member(meta, "geographicalExtent", 6, "metadata");
    if (!e) return e.error();
    b.min = glm::dvec3((*e)[0], (*e)[1], (*e)[2]);
    b.max = glm::dvec3((*e)[3], (*e)[4], (*e)[5]);
    return b;
  }
  std::size_t malformed = 0;
  Result<std::vector<glm::dvec3>> vertices = source_vertices(*doc, fields, malformed);
  if (!vertices) return vertices.error();
  b.min = glm::dvec3(1e300);
  b.max = glm::dvec3(-1e300);
  for (const glm::dvec3& v : *vertices) {
    if (!std::isfinite(v.x)) continue;
    b.min = glm::min(b.min, v);
    b.max = glm::max(b.max, v);
  }
  if (b.min.x > b.max.x) return Error{path + ": no vertices, so no extent"};
  return b;
}

Result<std::vector<Building>> import_cityjson(const std::string& path, const LocalFrame& frame,
                                              ImportReport& report,
                                              const CityModelOptions& options) {
  Result<json> parsed = parse_cityjson(path);
  if (!parsed) return parsed.error();
  const json& doc = *parsed;
  const JsonFields fields(path);
  Result<std::string> declared = declared_crs(doc, fields);
  if (!declared) return declared.error();
  Result<Reprojector> reprojector = make_reprojector(*declared, path, options, frame);
  if (!reprojector) return reprojector.error();

  std::size_t malformed = 0;
  Result<std::vector<glm::dvec3>> vertices = source_vertices(doc, fields, malformed);
  if (!vertices) return vertices.error();
  std::vector<glm::dvec3>& enu = *vertices;
  if (malformed > 0) {
    report.count("rejected:vertex:malformed", malformed);
    report.warn(path + ": " + std::to_string(malformed) +
                " vertices are not [x, y, z] numbers; faces using them are dropped");
  }
  for (glm::dvec3& v : enu)
    if (std::isfinite(v.x)) v = reprojector->to_enu(v.x, v.y, v.z);

  const json& objects = doc["CityObjects"];
  const std::map<std::string, std::string> types = object_types(objects, fields, report);
  auto type_of = [&](const std::string& id) {
    const auto it = types.find(id);
    return it == types.end() ? std::string() : it->second;
  };
  GeometryReader reader(fields, enu, report);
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
    const json& object = objects[id];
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
    const json& object = objects[id];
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
