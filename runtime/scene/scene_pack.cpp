#include <berann/scene/scene_pack.hpp>

#include <cmath>
#include <filesystem>
#include <iterator>
#include <optional>

#include <draco/compression/decode.h>

#include <berann/core/file_io.hpp>
#include <berann/core/json_reader.hpp>
#include <berann/scene/scene_pack_format.hpp>

namespace berann {

namespace {

constexpr JsonName<FeatureClass> kFeatureClasses[] = {
#define BERANN_X(name, id, text, day, night) {text, FeatureClass::name},
    BERANN_FEATURE_CLASSES(BERANN_X)
#undef BERANN_X
};
static_assert(std::size(kFeatureClasses) == kFeatureClassCount);

constexpr int kMaxAtlasPx = 65536;
constexpr std::uint32_t kMaxCodepoint = 0x10FFFF;
constexpr std::size_t kMaxFeatures = 100000000;

// A float field: a finite number within +-`limit` (a double beyond float's range would not
// convert).
float float_number(const JsonValue& v, double limit = 1e6) {
  return static_cast<float>(v.number(-limit, limit));
}

Aabb read_bounds(const JsonValue& v) {
  if (!v.object()) return {};
  Aabb b{v["min"].vec3(), v["max"].vec3()};
  if (!v.failed() && b.empty()) v.fail("min is above max");
  return b;
}

// An index into a dictionary of `size` entries (`what` names it in the message).
std::size_t read_index(const JsonValue& v, std::size_t size, const char* what) {
  const auto i = v.integer<std::size_t>();
  if (!v.failed() && i >= size) v.fail(std::string("no such entry in ") + what);
  return i;
}

// The feature table is columnar: features.count rows, one array per field (ids are implicit,
// 1..count), classes and kinds as indices into the "classes" and "kinds" dictionaries.
void read_features(const JsonValue& table, Scene& scene) {
  if (!table.object()) return;
  const auto count = table["count"].integer<std::size_t>(0, kMaxFeatures);
  const JsonValue classes = table["classes"];
  const JsonValue kinds = table["kinds"];
  (void)classes.array();
  (void)kinds.array();
  const JsonValue cls = table["class"];
  const JsonValue kind = table["kind"];
  const JsonValue name = table["name"];
  const JsonValue source = table["source"];
  const JsonValue height = table["height_m"];
  const JsonValue area = table["area_m2"];
  const JsonValue landmark = table["landmark"];
  const JsonValue centroid = table["centroid_enu"];
  for (const JsonValue* column : {&cls, &kind, &name, &source, &height, &area, &landmark})
    (void)column->array(count);
  (void)centroid.array(3 * count);
  if (table.failed()) return;
  std::vector<FeatureClass> class_of;
  for (std::size_t k = 0; k < classes.size(); ++k)
    class_of.push_back(classes[k].enumeration(kFeatureClasses).value_or(FeatureClass::none));
  scene.features.resize(count + 1);  // [0]: none
  for (std::size_t i = 0; i < count && !table.failed(); ++i) {
    SceneFeature& f = scene.features[i + 1];
    f.id = static_cast<std::uint32_t>(i + 1);
    const std::size_t c = read_index(cls[i], class_of.size(), "features.classes");
    const std::size_t k = read_index(kind[i], kinds.size(), "features.kinds");
    if (table.failed()) return;
    f.feature_class = class_of[c];
    f.kind = kinds[k].string();
    f.name = name[i].string();
    f.source_id = source[i].string();
    f.height_m = height[i].number();
    f.area_m2 = area[i].number();
    f.landmark = landmark[i].integer<int>(0, 1) != 0;
    f.centroid_enu = {centroid[3 * i].number(), centroid[3 * i + 1].number(),
                      centroid[3 * i + 2].number()};
  }
}

void read_labels(const JsonValue& labels, Scene& scene) {
  if (!labels.present()) return;
  const std::size_t count = labels.array();
  for (std::size_t i = 0; i < count && !labels.failed(); ++i) {
    const JsonValue l = labels[i];
    SceneLabel out;
    out.text = l["text"].string();
    out.feature_id = l["feature"].integer<std::uint32_t>();
    if (!l.failed() && out.feature_id >= scene.features.size()) {
      l["feature"].fail("no such feature id " + std::to_string(out.feature_id));
    }
    const JsonValue line = l["polyline_enu"];
    const std::size_t points = line.array();
    for (std::size_t k = 0; k < points; ++k) out.polyline_enu.push_back(line[k].vec2());
    scene.labels.push_back(std::move(out));
  }
}

void read_atlas(const JsonValue& a, Scene& scene) {
  if (!a.present()) return;
  GlyphAtlas& atlas = scene.atlas;
  atlas.image_file = a["image"].string();
  atlas.width = a["width"].integer<int>(0, kMaxAtlasPx);
  atlas.height = a["height"].integer<int>(0, kMaxAtlasPx);
  atlas.pixel_size = a["pixel_size"].integer<int>(0, kMaxAtlasPx);
  atlas.spread_px = float_number(a["spread_px"]);
  const JsonValue glyphs = a["glyphs"];
  const std::size_t count = glyphs.array();
  for (std::size_t i = 0; i < count && !a.failed(); ++i) {
    // [codepoint, x, y, w, h, bearing_x, bearing_y, advance]
    const JsonValue g = glyphs[i];
    if (g.array(8) != 8) return;
    GlyphInfo info;
    info.codepoint = g[0].integer<std::uint32_t>(0, kMaxCodepoint);
    info.x = g[1].integer<int>(0, kMaxAtlasPx);
    info.y = g[2].integer<int>(0, kMaxAtlasPx);
    info.width = g[3].integer<int>(0, kMaxAtlasPx);
    info.height = g[4].integer<int>(0, kMaxAtlasPx);
    info.bearing_x = float_number(g[5]);
    info.bearing_y = float_number(g[6]);
    info.advance = float_number(g[7]);
    atlas.glyphs.push_back(info);
  }
}

// The tiles' entries; `bytes[i]` is tile i's size as scene.json gives it (0: not given).
void read_tiles(const JsonValue& tiles, Scene& scene, std::vector<std::size_t>& bytes) {
  const std::size_t count = tiles.array();
  for (std::size_t i = 0; i < count && !tiles.failed(); ++i) {
    const JsonValue t = tiles[i];
    SceneTile out;
    out.file = t["file"].string();
    out.layer = t["layer"].string();
    out.bounds_enu = read_bounds(t["bounds_enu"]);
    out.mesh.origin_enu = t["origin_enu"].vec3();
    out.position_bits = t["position_bits"].integer<int>(1, 30);
    out.position_error_m = t["position_error_m"].number();
    bytes.push_back(t["bytes"].optional_integer<std::size_t>(0));
    if (!t.failed() && out.file.find("..") != std::string::npos) {
      t["file"].fail("must stay inside the pack folder");
    }
    bool known_layer = out.layer == kBaseLayer;
    for (const SceneLoa& loa : scene.loas) known_layer = known_layer || loa.name == out.layer;
    if (!t.failed() && !known_layer) {
      t["layer"].fail(JsonReader::quoted(out.layer) + " is neither \"base\" nor a LoA in loas");
    }
    scene.tiles.push_back(std::move(out));
  }
}

void load_tiles(const std::string& dir, const std::vector<std::size_t>& tile_bytes, Scene& scene,
                LoadReport& report) {
  for (std::size_t i = 0; i < scene.tiles.size(); ++i) {
    SceneTile& tile = scene.tiles[i];
    const std::string path = dir + "/" + tile.file;
    auto bytes = read_binary_file(path);
    Result<Mesh> mesh = bytes.ok() ? Result<Mesh>(Error{}) : Result<Mesh>(bytes.error());
    if (bytes.ok()) {
      const std::size_t expected = tile_bytes[i];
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
  JsonReader r(path);
  const nlohmann::json doc = r.parse(*text);
  if (r.failed()) return r.error();
  const JsonValue root = r.root(doc);
  Scene scene;
  const JsonValue format = root["format"];
  if (format.string() != scene_pack::kFormatName && !r.failed()) {
    format.fail(std::string("expected \"") + scene_pack::kFormatName + "\", found " +
                JsonReader::quoted(format.string()));
  }
  scene.format_version = root["version"].integer<int>();
  if (!r.failed() && scene.format_version != scene_pack::kVersion) {
    root["version"].fail("this runtime reads version " + std::to_string(scene_pack::kVersion) +
                         ", the pack is version " + std::to_string(scene.format_version) +
                         " (re-bake it)");
  }
  if (const JsonValue origin = root["origin"]; origin.object()) {
    scene.origin = {origin["lat_deg"].number(), origin["lon_deg"].number(),
                    origin["alt_m"].number()};
    if (!r.failed()) {
      if (Status s = validate(scene.origin); !s.ok()) origin.fail(s.error().message);
    }
  }
  scene.bounds_enu = read_bounds(root["bounds_enu"]);
  scene.tolerance_m = root["tolerance_m"].number();
  const JsonValue loas = root["loas"];
  const std::size_t loa_count = loas.array();
  for (std::size_t i = 0; i < loa_count; ++i) {
    const JsonValue description = loas[i]["description"];  // optional, ignored unless a string
    scene.loas.push_back(
        {loas[i]["name"].string(), description.is_string() ? description.string() : std::string()});
  }
  read_features(root["features"], scene);
  read_labels(root["labels"], scene);
  read_atlas(root["glyph_atlas"], scene);
  std::vector<std::size_t> tile_bytes;
  read_tiles(root["tiles"], scene, tile_bytes);
  if (r.failed()) return r.error();
  load_tiles(dir, tile_bytes, scene, report);
  return scene;
}

}  // namespace berann
