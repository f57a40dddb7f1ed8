// CityJSON reader: nlohmann-json document -> SourceBuildings -> assemble_building().
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include <glm/common.hpp>
#include <nlohmann/json.hpp>

#include "bake/citymodel/building_assembly.hpp"
#include "bake/citymodel/city_model_common.hpp"
#include "core/file_io.hpp"

namespace berann::bake {
namespace {

using nlohmann::json;

Result<json> parse_cityjson(const std::string& path) {
  Result<std::string> text = read_text_file(path);
  if (!text) return text.error();
  json doc;
  try {
    doc = json::parse(*text);
  } catch (const json::parse_error& e) {
    // e.what() names the line and column: "parse error at line 3, column 5: ...".
    return Error{path + ": invalid JSON: " + e.what()};
  }
  if (!doc.is_object() || doc.value("type", "") != "CityJSON")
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

// "CRS" (early drafts), metadata.crs.epsg (0.x), metadata.referenceSystem (0.9 .. 2.0).
std::string declared_crs(const json& doc) {
  auto from = [](const json& j) -> std::string {
    if (j.is_string()) return j.get<std::string>();
    if (j.is_number_integer()) return "EPSG:" + std::to_string(j.get<long long>());
    if (j.is_object() && j.contains("epsg")) {
      const json& e = j["epsg"];
      return e.is_number_integer() ? "EPSG:" + std::to_string(e.get<long long>()) : "";
    }
    return "";
  };
  if (doc.contains("metadata") && doc["metadata"].is_object()) {
    const json& m = doc["metadata"];
    if (m.contains("referenceSystem")) return from(m["referenceSystem"]);
    if (m.contains("crs")) return from(m["crs"]);
  }
  if (doc.contains("CRS")) return from(doc["CRS"]);
  return "";
}

struct VertexTransform {
  glm::dvec3 scale{1.0};
  glm::dvec3 translate{0.0};
};

VertexTransform vertex_transform(const json& doc) {
  VertexTransform t;
  if (!doc.contains("transform")) return t;
  const json& j = doc["transform"];
  for (int i = 0; i < 3; ++i) {
    if (j.contains("scale") && j["scale"].size() == 3 && j["scale"][i].is_number())
      t.scale[i] = j["scale"][i].get<double>();
    if (j.contains("translate") && j["translate"].size() == 3 && j["translate"][i].is_number())
      t.translate[i] = j["translate"][i].get<double>();
  }
  return t;
}

// Vertices in the file's CRS; a malformed one becomes NaN (faces using it are dropped).
std::vector<glm::dvec3> source_vertices(const json& doc, std::size_t& malformed) {
  const VertexTransform t = vertex_transform(doc);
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

// Walks one geometry's boundaries into SourceFaces.
class GeometryReader {
 public:
  GeometryReader(const std::string& path, const std::vector<glm::dvec3>& enu, ImportReport& report)
      : path_(path), enu_(enu), report_(report) {}

  // Appends the faces of `geometry` (a member of CityObjects[id].geometry[index]).
  void read(const json& geometry, const std::string& where, std::vector<SourceFace>& out) {
    where_ = where;
    const std::string type = geometry.value("type", "");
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
    semantic_types_.clear();
    const json* values = nullptr;
    if (geometry.contains("semantics") && geometry["semantics"].is_object()) {
      const json& s = geometry["semantics"];
      if (s.contains("surfaces") && s["surfaces"].is_array())
        for (const json& surface : s["surfaces"])
          semantic_types_.push_back(surface.is_object() ? surface.value("type", "") : "");
      if (s.contains("values")) values = &s["values"];
    }
    if (!geometry.contains("boundaries")) {
      malformed("no \"boundaries\"");
      return;
    }
    walk(geometry["boundaries"], values, depth, where + ".boundaries", out);
  }

 private:
  void malformed(const std::string& what) {
    report_.count("rejected:geometry:malformed");
    report_.warn(path_ + ": " + where_ + ": " + what);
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
        report_.warn(path_ + ": " + at + "[" + std::to_string(k) + "]: vertex index " +
                     index.dump() + " out of range (the file has " + std::to_string(enu_.size()) +
                     " vertices), face dropped");
        return false;
      }
      const glm::dvec3& p = enu_[index.get<std::size_t>()];
      if (!std::isfinite(p.x)) {
        report_.count("rejected:face:bad_vertex");
        report_.warn(path_ + ": " + at + "[" + std::to_string(k) + "]: vertex " + index.dump() +
                     " is malformed or does not transform to WGS84, face dropped");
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

  const std::string& path_;
  const std::vector<glm::dvec3>& enu_;
  ImportReport& report_;
  std::string where_;
  std::vector<std::string> semantic_types_;
};

// The faces of an object's highest-LoD geometry.
SourcePart read_part(const std::string& id, const json& object, GeometryReader& reader) {
  SourcePart part;
  part.id = id;
  if (!object.contains("geometry") || !object["geometry"].is_array()) return part;
  const json& geometries = object["geometry"];
  double best = -1.0;
  for (const json& g : geometries)
    if (g.is_object() && g.value("type", "") != "GeometryInstance")
      best = std::max(best, lod_value(g));
  for (std::size_t i = 0; i < geometries.size(); ++i) {
    const json& g = geometries[i];
    if (!g.is_object()) continue;
    if (g.value("type", "") == "GeometryInstance") continue;  // counted by the reader below
    if (lod_value(g) != best) continue;
    reader.read(g, "CityObjects[\"" + id + "\"].geometry[" + std::to_string(i) + "]", part.faces);
  }
  for (const json& g : geometries)
    if (g.is_object() && g.value("type", "") == "GeometryInstance")
      reader.read(g, "CityObjects[\"" + id + "\"]", part.faces);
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

bool is_building_part(const json& o) {
  return o.is_object() && o.value("type", "") == "BuildingPart";
}

}  // namespace

Result<SourceBounds> cityjson_bounds(const std::string& path, const CityModelOptions& options) {
  Result<json> doc = parse_cityjson(path);
  if (!doc) return doc.error();
  Result<std::string> crs = resolve_crs(declared_crs(*doc), path, options);
  if (!crs) return crs.error();
  SourceBounds b;
  b.crs = *crs;
  const json& meta = doc->contains("metadata") ? (*doc)["metadata"] : json();
  if (meta.is_object() && meta.contains("geographicalExtent") &&
      meta["geographicalExtent"].size() == 6) {
    const json& e = meta["geographicalExtent"];
    b.min = glm::dvec3(e[0].get<double>(), e[1].get<double>(), e[2].get<double>());
    b.max = glm::dvec3(e[3].get<double>(), e[4].get<double>(), e[5].get<double>());
    return b;
  }
  std::size_t malformed = 0;
  b.min = glm::dvec3(1e300);
  b.max = glm::dvec3(-1e300);
  for (const glm::dvec3& v : source_vertices(*doc, malformed)) {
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
  Result<Reprojector> reprojector = make_reprojector(declared_crs(doc), path, options, frame);
  if (!reprojector) return reprojector.error();

  std::size_t malformed = 0;
  std::vector<glm::dvec3> enu = source_vertices(doc, malformed);
  if (malformed > 0) {
    report.count("rejected:vertex:malformed", malformed);
    report.warn(path + ": " + std::to_string(malformed) +
                " vertices are not [x, y, z] numbers; faces using them are dropped");
  }
  for (glm::dvec3& v : enu)
    if (std::isfinite(v.x)) v = reprojector->to_enu(v.x, v.y, v.z);

  const json& objects = doc["CityObjects"];
  GeometryReader reader(path, enu, report);
  FaceTriangulator triangulator;
  std::vector<Building> buildings;
  std::set<std::string> claimed_parts;

  // Children listed by the parent, then parts naming it as parent (0.8 "parent"), and their
  // children in turn; each part belongs to the first building that claims it.
  auto add_parts = [&](std::vector<std::string> queue, SourceBuilding& b) {
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const std::string child = queue[q];
      if (!objects.contains(child) || !is_building_part(objects[child])) continue;
      if (!claimed_parts.insert(child).second) continue;
      b.parts.push_back(read_part(child, objects[child], reader));
      report.count("building_part");
      for (const std::string& grandchild : id_list(objects[child], "children"))
        queue.push_back(grandchild);
    }
  };

  // Parts that name their parent but are not listed in its "children".
  std::map<std::string, std::vector<std::string>> parts_by_parent;
  for (const auto& [id, object] : objects.items()) {
    if (!is_building_part(object)) continue;
    for (const std::string& p : id_list(object, "parents")) parts_by_parent[p].push_back(id);
    for (const std::string& p : id_list(object, "parent")) parts_by_parent[p].push_back(id);
  }

  for (const auto& [id, object] : objects.items()) {
    const std::string type = object.is_object() ? object.value("type", "") : "";
    if (type != "Building") {
      if (type != "BuildingPart") report.count(skipped_key(type.empty() ? "untyped" : type));
      continue;
    }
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
  for (const auto& [id, object] : objects.items()) {
    if (!is_building_part(object) || claimed_parts.count(id) > 0) continue;
    report.count("building_part:orphan");
    report.warn(path + ": BuildingPart \"" + id + "\" has no parent Building; kept as a building");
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
