#include "scene/scene_pack.hpp"

#include <cmath>
#include <filesystem>
#include <optional>
#include <type_traits>

#include <draco/compression/decode.h>
#include <nlohmann/json.hpp>

#include "core/file_io.hpp"
#include "scene/scene_pack_format.hpp"

namespace berann {

namespace {

using nlohmann::json;

// Reads fields of scene.json, remembering the first problem as "scene.json: path: message".
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  bool failed() const { return error_.has_value(); }
  Error error() const { return Error{*error_}; }
  void fail(const std::string& where, const std::string& what) {
    if (!error_) error_ = file_ + ": " + where + ": " + what;
  }

  const json* field(const json& object, const std::string& where, const char* key,
                    json::value_t type) {
    if (!object.is_object()) {
      fail(where, "expected an object");
      return nullptr;
    }
    const auto it = object.find(key);
    const std::string path = where.empty() ? key : where + "." + key;
    if (it == object.end()) {
      fail(path, "missing");
      return nullptr;
    }
    const bool number_ok = type == json::value_t::number_float && it->is_number();
    const bool uint_ok = type == json::value_t::number_integer && it->is_number_integer();
    if (it->type() != type && !number_ok && !uint_ok) {
      fail(path, std::string("expected ") + type_name(type) + ", found " + it->type_name());
      return nullptr;
    }
    return &*it;
  }
  double number(const json& o, const std::string& where, const char* key, double fallback = 0.0) {
    const json* v = field(o, where, key, json::value_t::number_float);
    if (v == nullptr) return fallback;
    const double d = v->get<double>();
    if (!std::isfinite(d)) fail(where + "." + key, "not finite");
    return d;
  }
  std::string text(const json& o, const std::string& where, const char* key) {
    const json* v = field(o, where, key, json::value_t::string);
    return v != nullptr ? v->get<std::string>() : std::string();
  }
  std::string optional_text(const json& o, const char* key) {
    const auto it = o.find(key);
    return it != o.end() && it->is_string() ? it->get<std::string>() : std::string();
  }
  glm::dvec3 vec3(const json& o, const std::string& where, const char* key) {
    const json* v = field(o, where, key, json::value_t::array);
    if (v == nullptr) return glm::dvec3(0.0);
    if (v->size() != 3 || !(*v)[0].is_number() || !(*v)[1].is_number() || !(*v)[2].is_number()) {
      fail(where + "." + key, "expected [x, y, z] numbers");
      return glm::dvec3(0.0);
    }
    return {(*v)[0].get<double>(), (*v)[1].get<double>(), (*v)[2].get<double>()};
  }
  Aabb bounds(const json& o, const std::string& where, const char* key) {
    const json* v = field(o, where, key, json::value_t::object);
    if (v == nullptr) return {};
    const std::string path = where.empty() ? key : where + "." + key;
    Aabb b{vec3(*v, path, "min"), vec3(*v, path, "max")};
    if (!failed() && b.empty()) fail(path, "min is above max");
    return b;
  }

 private:
  static const char* type_name(json::value_t t) {
    switch (t) {
      case json::value_t::object:
        return "an object";
      case json::value_t::array:
        return "an array";
      case json::value_t::string:
        return "a string";
      case json::value_t::boolean:
        return "a boolean";
      case json::value_t::number_integer:
        return "an integer";
      default:
        return "a number";
    }
  }
  std::string file_;
  std::optional<std::string> error_;
};

// The feature table is columnar: features.count rows, one array per field (ids are implicit,
// 1..count), classes and kinds as indices into the "classes" and "kinds" dictionaries.
const json* column(Reader& r, const json& table, const char* key, std::size_t count,
                   std::size_t per_row = 1) {
  const json* c = r.field(table, "features", key, json::value_t::array);
  if (c != nullptr && c->size() != count * per_row) {
    r.fail(std::string("features.") + key, std::to_string(c->size()) + " values, expected " +
                                               std::to_string(count * per_row) +
                                               " (features.count)");
    return nullptr;
  }
  return c;
}

template <typename T>
T entry(Reader& r, const json& c, std::size_t i, const char* key) {
  const json& v = c[i];
  const bool ok = std::is_same_v<T, std::string> ? v.is_string() : v.is_number();
  if (!ok) {
    r.fail(std::string("features.") + key + "[" + std::to_string(i) + "]", "wrong type");
    return T{};
  }
  return v.get<T>();
}

void read_features(Reader& r, const json& root, Scene& scene) {
  const json* table = r.field(root, "", "features", json::value_t::object);
  if (table == nullptr) return;
  const double count_value = r.number(*table, "features", "count");
  if (r.failed()) return;
  if (count_value < 0.0 || count_value > 1e8) return r.fail("features.count", "out of range");
  const auto count = static_cast<std::size_t>(count_value);
  const json* classes = r.field(*table, "features", "classes", json::value_t::array);
  const json* kinds = r.field(*table, "features", "kinds", json::value_t::array);
  const json* cls = column(r, *table, "class", count);
  const json* kind = column(r, *table, "kind", count);
  const json* name = column(r, *table, "name", count);
  const json* source = column(r, *table, "source", count);
  const json* height = column(r, *table, "height_m", count);
  const json* area = column(r, *table, "area_m2", count);
  const json* landmark = column(r, *table, "landmark", count);
  const json* centroid = column(r, *table, "centroid_enu", count, 3);
  if (r.failed()) return;
  std::vector<FeatureClass> class_of;
  for (std::size_t k = 0; k < classes->size(); ++k) {
    const json& c = (*classes)[k];
    const auto parsed =
        c.is_string() ? feature_class_from_name(c.get<std::string>()) : std::nullopt;
    if (!parsed) {
      return r.fail("features.classes[" + std::to_string(k) + "]",
                    "unknown feature class " + c.dump());
    }
    class_of.push_back(*parsed);
  }
  scene.features.resize(count + 1);  // [0]: none
  for (std::size_t i = 0; i < count && !r.failed(); ++i) {
    SceneFeature& f = scene.features[i + 1];
    f.id = static_cast<std::uint32_t>(i + 1);
    const auto c = entry<std::size_t>(r, *cls, i, "class");
    const auto k = entry<std::size_t>(r, *kind, i, "kind");
    if (c >= class_of.size())
      return r.fail("features.class[" + std::to_string(i) + "]",
                    "no such entry in features.classes");
    if (k >= kinds->size() || !(*kinds)[k].is_string())
      return r.fail("features.kind[" + std::to_string(i) + "]", "no such entry in features.kinds");
    f.feature_class = class_of[c];
    f.kind = (*kinds)[k].get<std::string>();
    f.name = entry<std::string>(r, *name, i, "name");
    f.source_id = entry<std::string>(r, *source, i, "source");
    f.height_m = entry<double>(r, *height, i, "height_m");
    f.area_m2 = entry<double>(r, *area, i, "area_m2");
    f.landmark = entry<int>(r, *landmark, i, "landmark") != 0;
    for (int a = 0; a < 3; ++a)
      f.centroid_enu[a] = entry<double>(r, *centroid, 3 * i + a, "centroid_enu");
  }
}

void read_labels(Reader& r, const json& root, Scene& scene) {
  const auto it = root.find("labels");
  if (it == root.end()) return;
  if (!it->is_array()) return r.fail("labels", "expected an array");
  for (std::size_t i = 0; i < it->size() && !r.failed(); ++i) {
    const json& l = (*it)[i];
    const std::string where = "labels[" + std::to_string(i) + "]";
    SceneLabel out;
    out.text = r.text(l, where, "text");
    out.feature_id = static_cast<std::uint32_t>(r.number(l, where, "feature"));
    if (!r.failed() && out.feature_id >= scene.features.size()) {
      r.fail(where + ".feature", "no such feature id " + std::to_string(out.feature_id));
    }
    const json* line = r.field(l, where, "polyline_enu", json::value_t::array);
    if (line == nullptr) break;
    for (const json& p : *line) {
      if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number()) {
        r.fail(where + ".polyline_enu", "expected [x, y] points");
        break;
      }
      out.polyline_enu.emplace_back(p[0].get<double>(), p[1].get<double>());
    }
    scene.labels.push_back(std::move(out));
  }
}

void read_atlas(Reader& r, const json& root, Scene& scene) {
  const auto it = root.find("glyph_atlas");
  if (it == root.end()) return;
  const json& a = *it;
  const std::string where = "glyph_atlas";
  scene.atlas.image_file = r.text(a, where, "image");
  scene.atlas.width = static_cast<int>(r.number(a, where, "width"));
  scene.atlas.height = static_cast<int>(r.number(a, where, "height"));
  scene.atlas.pixel_size = static_cast<int>(r.number(a, where, "pixel_size"));
  scene.atlas.spread_px = static_cast<float>(r.number(a, where, "spread_px"));
  const json* glyphs = r.field(a, where, "glyphs", json::value_t::array);
  if (glyphs == nullptr) return;
  for (const json& g : *glyphs) {
    if (!g.is_array() || g.size() != 8) {
      r.fail(where + ".glyphs", "expected [codepoint, x, y, w, h, bearing_x, bearing_y, advance]");
      return;
    }
    GlyphInfo info;
    info.codepoint = g[0].get<std::uint32_t>();
    info.x = g[1].get<int>();
    info.y = g[2].get<int>();
    info.width = g[3].get<int>();
    info.height = g[4].get<int>();
    info.bearing_x = g[5].get<float>();
    info.bearing_y = g[6].get<float>();
    info.advance = g[7].get<float>();
    scene.atlas.glyphs.push_back(info);
  }
}

void read_tiles(Reader& r, const json& root, Scene& scene) {
  const json* tiles = r.field(root, "", "tiles", json::value_t::array);
  if (tiles == nullptr) return;
  for (std::size_t i = 0; i < tiles->size() && !r.failed(); ++i) {
    const json& t = (*tiles)[i];
    const std::string where = "tiles[" + std::to_string(i) + "]";
    SceneTile out;
    out.file = r.text(t, where, "file");
    out.layer = r.text(t, where, "layer");
    out.bounds_enu = r.bounds(t, where, "bounds_enu");
    out.mesh.origin_enu = r.vec3(t, where, "origin_enu");
    out.position_bits = static_cast<int>(r.number(t, where, "position_bits"));
    out.position_error_m = r.number(t, where, "position_error_m");
    if (!r.failed() && out.file.find("..") != std::string::npos) {
      r.fail(where + ".file", "must stay inside the pack folder");
    }
    bool known_layer = out.layer == kBaseLayer;
    for (const SceneLoa& loa : scene.loas) known_layer = known_layer || loa.name == out.layer;
    if (!r.failed() && !known_layer) {
      r.fail(where + ".layer", "\"" + out.layer + "\" is neither \"base\" nor a LoA in loas");
    }
    scene.tiles.push_back(std::move(out));
  }
}

void load_tiles(const std::string& dir, const json& root, Scene& scene, LoadReport& report) {
  const json& tiles = root["tiles"];
  for (std::size_t i = 0; i < scene.tiles.size(); ++i) {
    SceneTile& tile = scene.tiles[i];
    const std::string path = dir + "/" + tile.file;
    auto bytes = read_binary_file(path);
    Result<Mesh> mesh = bytes.ok() ? Result<Mesh>(Error{}) : Result<Mesh>(bytes.error());
    if (bytes.ok()) {
      const std::size_t expected = tiles[i].value("bytes", std::size_t{0});
      if (expected != 0 && bytes->size() != expected) {
        mesh = Error{path + ": truncated or altered tile: " + std::to_string(bytes->size()) +
                     " bytes, scene.json says " + std::to_string(expected)};
      } else {
        mesh = decode_scene_tile(bytes->data(), bytes->size(), path, scene.features.size(),
                                 &tile.class_params);
      }
    }
    if (!mesh.ok()) {
      ++report.tiles_failed;
      report.errors.push_back(mesh.error().message);
      continue;
    }
    const glm::dvec3 origin = tile.mesh.origin_enu;
    tile.mesh = std::move(mesh).value();
    tile.mesh.origin_enu = origin;
    tile.loaded = true;
    ++report.tiles_loaded;
  }
}

}  // namespace

Result<Mesh> decode_scene_tile(const std::uint8_t* data, std::size_t size, const std::string& name,
                               std::size_t feature_count, std::vector<float>* class_params) {
  draco::DecoderBuffer buffer;
  buffer.Init(reinterpret_cast<const char*>(data), size);
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
  if (!decoded.ok()) {
    return Error{name + ": not a valid Draco mesh (" + decoded.status().error_msg_string() + ")"};
  }
  const std::unique_ptr<draco::Mesh> dm = std::move(decoded).value();
  const draco::PointAttribute* pos = dm->GetAttributeByUniqueId(scene_pack::kPositionAttribute);
  const draco::PointAttribute* nrm = dm->GetAttributeByUniqueId(scene_pack::kNormalAttribute);
  const draco::PointAttribute* fid = dm->GetAttributeByUniqueId(scene_pack::kFeatureIdAttribute);
  const draco::PointAttribute* cls = dm->GetAttributeByUniqueId(scene_pack::kFeatureClassAttribute);
  if (pos == nullptr || nrm == nullptr || fid == nullptr || cls == nullptr ||
      pos->num_components() != 3 || nrm->num_components() != 3) {
    return Error{name +
                 ": Draco mesh lacks the scene pack attributes (position, normal, "
                 "feature id, feature class; docs/scene_pack.md)"};
  }
  const draco::PointAttribute* param = dm->GetAttributeByUniqueId(scene_pack::kClassParamAttribute);
  if (class_params != nullptr) {
    class_params->clear();
    if (param != nullptr && param->num_components() == 1) class_params->resize(dm->num_points());
  }
  Mesh mesh;
  mesh.vertices.resize(dm->num_points());
  for (draco::PointIndex p(0); p < dm->num_points(); ++p) {
    MeshVertex& v = mesh.vertices[p.value()];
    float xyz[3];
    pos->ConvertValue<float, 3>(pos->mapped_index(p), xyz);
    v.position = {xyz[0], xyz[1], xyz[2]};
    nrm->ConvertValue<float, 3>(nrm->mapped_index(p), xyz);
    v.normal = {xyz[0], xyz[1], xyz[2]};
    std::uint32_t id = 0;
    fid->ConvertValue<std::uint32_t, 1>(fid->mapped_index(p), &id);
    std::uint8_t c = 0;
    cls->ConvertValue<std::uint8_t, 1>(cls->mapped_index(p), &c);
    if (feature_count > 0 && id >= feature_count) {
      return Error{name + ": vertex " + std::to_string(p.value()) + " has feature id " +
                   std::to_string(id) + ", the feature table has " +
                   std::to_string(feature_count - 1)};
    }
    if (c >= kFeatureClassCount) {
      return Error{name + ": vertex " + std::to_string(p.value()) + " has unknown class " +
                   std::to_string(c)};
    }
    v.feature_id = id;
    v.feature_class = c;
    if (class_params != nullptr && !class_params->empty()) {
      param->ConvertValue<float, 1>(param->mapped_index(p), &(*class_params)[p.value()]);
    }
  }
  mesh.indices.reserve(static_cast<std::size_t>(dm->num_faces()) * 3);
  for (draco::FaceIndex f(0); f < dm->num_faces(); ++f) {
    const auto& face = dm->face(f);
    for (int k = 0; k < 3; ++k) mesh.indices.push_back(face[k].value());
  }
  return mesh;
}

Result<Scene> load_scene_pack(const std::string& dir, LoadReport& report) {
  const std::string path = dir + "/" + scene_pack::kSceneFile;
  auto text = read_text_file(path);
  if (!text.ok()) return text.error();
  const json root = json::parse(*text, nullptr, false);
  if (root.is_discarded()) return Error{path + ": not valid JSON"};
  Reader r(path);
  Scene scene;
  if (r.text(root, "", "format") != scene_pack::kFormatName && !r.failed()) {
    r.fail("format", std::string("expected \"") + scene_pack::kFormatName + "\"");
  }
  scene.format_version = static_cast<int>(r.number(root, "", "version"));
  if (!r.failed() && scene.format_version != scene_pack::kVersion) {
    r.fail("version", "this runtime reads version " + std::to_string(scene_pack::kVersion) +
                          ", the pack is version " + std::to_string(scene.format_version) +
                          " (re-bake it)");
  }
  if (const json* o = r.field(root, "", "origin", json::value_t::object)) {
    scene.origin = {r.number(*o, "origin", "lat_deg"), r.number(*o, "origin", "lon_deg"),
                    r.number(*o, "origin", "alt_m")};
    if (!r.failed()) {
      if (Status s = validate(scene.origin); !s.ok()) r.fail("origin", s.error().message);
    }
  }
  scene.bounds_enu = r.bounds(root, "", "bounds_enu");
  scene.tolerance_m = r.number(root, "", "tolerance_m");
  if (const json* loas = r.field(root, "", "loas", json::value_t::array)) {
    for (const json& l : *loas) {
      scene.loas.push_back({r.text(l, "loas[]", "name"), r.optional_text(l, "description")});
    }
  }
  read_features(r, root, scene);
  read_labels(r, root, scene);
  read_atlas(r, root, scene);
  read_tiles(r, root, scene);
  if (r.failed()) return r.error();
  load_tiles(dir, root, scene, report);
  return scene;
}

}  // namespace berann
