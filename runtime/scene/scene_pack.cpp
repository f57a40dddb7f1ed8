#include <berann/scene/scene_pack.hpp>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iterator>
#include <optional>

#include <draco/compression/decode.h>

#include <berann/core/file_io.hpp>
#include <berann/core/json_reader.hpp>
#include <berann/scene/scene_pack_format.hpp>
#include "scene/pack_index.hpp"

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
// A decoded vertex must lie within this distance of its tile's origin on every axis (a tile is
// 500 m; a corrupt one could decode to 1e30 or NaN and overflow whatever grids it later).
constexpr float kMaxTileReach_m = 1e6f;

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
void read_features(const JsonValue& table, SceneLoadOptions options, Scene& scene) {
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
  std::vector<std::uint16_t> kind_of;  // the scene's index of each
  for (std::size_t k = 0; k < kinds.size(); ++k) {
    const std::optional<std::uint16_t> index = scene.text->add_kind(kinds[k].string());
    if (!index) {
      kinds[k].fail("more kinds than the scene holds (" + std::to_string(SceneText::kMaxKinds) +
                    ", \"\" included)");
    }
    kind_of.push_back(index.value_or(0));
  }
  scene.features.resize(count + 1);  // [0]: none
  if (options.source_ids) scene.source_ids.resize(count + 1);
  for (std::size_t i = 0; i < count && !table.failed(); ++i) {
    SceneFeature& f = scene.features[i + 1];
    f.id = static_cast<std::uint32_t>(i + 1);
    const std::size_t c = read_index(cls[i], class_of.size(), "features.classes");
    const std::size_t k = read_index(kind[i], kinds.size(), "features.kinds");
    if (table.failed()) return;
    f.feature_class = class_of[c];
    f.kind_index = kind_of[k];
    f.name_text = scene.text->add(name[i].string());
    const std::string source_id = source[i].string();
    if (options.source_ids) scene.source_ids[i + 1] = scene.text->add(source_id);
    f.height_m = static_cast<float>(height[i].number());
    f.area_m2 = static_cast<float>(area[i].number());
    f.landmark = landmark[i].integer<int>(0, 1) != 0;
    for (int a = 0; a < 3; ++a)
      f.centroid_enu[a] = static_cast<float>(centroid[3 * i + a].number());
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

// The tiles' entries.
void read_tiles(const JsonValue& tiles, Scene& scene) {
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
    out.bytes = t["bytes"].optional_integer<std::size_t>(0);
    out.vertices = t["vertices"].optional_integer<std::size_t>(0);
    out.triangles = t["triangles"].optional_integer<std::size_t>(0);
    if (!t.failed() && !scene_pack::stays_inside_pack(out.file)) {
      t["file"].fail("must stay inside the pack folder");
    }
    bool known_layer = is_base_layer(out.layer);
    for (const SceneLoa& loa : scene.loas) known_layer = known_layer || loa.name == out.layer;
    if (!t.failed() && !known_layer) {
      t["layer"].fail(JsonReader::quoted(out.layer) +
                      " is neither \"base\", \"base_far\" nor a LoA in loas");
    }
    scene.tiles.push_back(std::move(out));
  }
}

void load_tiles(const std::string& dir, Scene& scene, LoadReport& report) {
  for (SceneTile& tile : scene.tiles) {
    auto read = read_scene_tile(dir, tile, scene.features.size());
    if (!read.ok()) {
      ++report.tiles_failed;
      report.errors.push_back(read.error().message);
      continue;
    }
    tile.mesh = std::move(read->mesh);
    tile.class_params = std::move(read->class_params);
    tile.loaded = true;
    ++report.tiles_loaded;
  }
}

using Clock = std::chrono::steady_clock;
double ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// Reads the first bytes of a Draco file: bytes, little-endian integers, LEB128 varints.
class DracoBytes {
 public:
  DracoBytes(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  std::optional<std::uint64_t> byte() {
    if (at_ >= size_) return std::nullopt;
    return data_[at_++];
  }
  std::optional<std::uint64_t> uint32() {
    std::uint64_t v = 0;
    for (int i = 0; i < 4; ++i) {
      const auto b = byte();
      if (!b) return std::nullopt;
      v |= *b << (8 * i);
    }
    return v;
  }
  // Draco's varint of a 32-bit count: 7 bits a byte, low first, at most 5 bytes.
  std::optional<std::uint64_t> varint() {
    std::uint64_t v = 0;
    for (int i = 0; i < 5; ++i) {
      const auto b = byte();
      if (!b) return std::nullopt;
      v |= (*b & 0x7Fu) << (7 * i);
      if ((*b & 0x80u) == 0) return v;
    }
    return std::nullopt;
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t at_ = 0;
};

// Checks what a tile's Draco header claims before the decoder sees it: a triangle mesh in a
// bitstream Draco 1.x writes (2.0 .. 2.2, sequential or edgebreaker connectivity), without
// metadata, with no more faces and points than a tile of `size` bytes may hold
// (scene_pack_format.hpp). The counts are read as Draco's decoder reads them.
Status check_tile_claim(const std::uint8_t* data, std::size_t size, const std::string& name) {
  const auto invalid = [&](const std::string& why) {
    return Error{name + ": not a valid Draco mesh (" + why + ")"};
  };
  DracoBytes in(data, size);
  static constexpr char kMagic[] = "DRACO";
  for (int i = 0; i < 5; ++i) {
    if (in.byte() != static_cast<std::uint64_t>(kMagic[i])) return invalid("no DRACO header");
  }
  const auto major = in.byte(), minor = in.byte(), type = in.byte(), method = in.byte();
  const auto flags_lo = in.byte(), flags_hi = in.byte();
  if (!flags_hi) return invalid("the header is cut short");
  const std::uint64_t version = *major << 8 | *minor;
  if (version < 0x0200 || version > 0x0202) {
    return invalid("bitstream " + std::to_string(*major) + "." + std::to_string(*minor) +
                   ", this runtime reads 2.0 .. 2.2; re-bake the pack");
  }
  if (*type != 1) return invalid("a point cloud, not a triangle mesh");
  if ((*flags_hi & 0x80u) != 0) return invalid("it carries metadata, which tiles never have");
  (void)flags_lo;
  std::optional<std::uint64_t> faces, points;
  if (*method == 0) {  // sequential: faces, points
    faces = version < 0x0202 ? in.uint32() : in.varint();
    points = version < 0x0202 ? in.uint32() : in.varint();
  } else if (*method == 1) {  // edgebreaker: traversal, [new vertices], vertices, faces
    const auto traversal = in.byte();
    if (traversal && version < 0x0202) (void)in.varint();
    points = traversal ? in.varint() : std::nullopt;
    faces = points ? in.varint() : std::nullopt;
  } else {
    return invalid("unknown connectivity method " + std::to_string(*method));
  }
  if (!faces || !points) return invalid("the connectivity header is cut short");
  const std::uint64_t max_faces = scene_pack::max_tile_faces(size);
  const std::uint64_t max_points = scene_pack::max_tile_points(size);
  if (*faces > max_faces || *points > max_points) {
    return Error{name + ": the tile claims " + std::to_string(*faces) + " faces and " +
                 std::to_string(*points) + " points in " + std::to_string(size) +
                 " bytes; a tile this size may hold at most " + std::to_string(max_faces) +
                 " faces and " + std::to_string(max_points) + " points (not decoded)"};
  }
  return ok_status();
}

// The attribute `unique_id` with the type and component count the format gives it; an error
// naming it otherwise (a tile that declares its ids as floats is not read as ids).
Result<const draco::PointAttribute*> tile_attribute(const draco::Mesh& mesh, int unique_id,
                                                    draco::DataType type, int components,
                                                    const char* what, const std::string& name) {
  static constexpr const char* kTypeNames[] = {"invalid", "int8",    "uint8",   "int16",
                                               "uint16",  "int32",   "uint32",  "int64",
                                               "uint64",  "float32", "float64", "bool"};
  const auto type_name = [](draco::DataType t) {
    const auto i = static_cast<std::size_t>(t);
    return std::string(i < std::size(kTypeNames) ? kTypeNames[i] : "unknown");
  };
  const draco::PointAttribute* a = mesh.GetAttributeByUniqueId(unique_id);
  if (a == nullptr) {
    return Error{name + ": Draco mesh lacks the " + what + " attribute (unique id " +
                 std::to_string(unique_id) + "; docs/scene_pack.md)"};
  }
  if (a->data_type() != type || a->num_components() != components) {
    return Error{name + ": Draco attribute " + std::to_string(unique_id) + " (" + what + ") is " +
                 type_name(a->data_type()) + " x" + std::to_string(a->num_components()) +
                 ", the scene pack format has " + type_name(type) + " x" +
                 std::to_string(components) + " (docs/scene_pack.md)"};
  }
  return a;
}

}  // namespace

Result<Mesh> decode_scene_tile(const std::uint8_t* data, std::size_t size, const std::string& name,
                               std::size_t feature_count, std::vector<float>* class_params) {
  if (Status claim = check_tile_claim(data, size, name); !claim.ok()) return claim.error();
  draco::DecoderBuffer buffer;
  buffer.Init(reinterpret_cast<const char*>(data), size);
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
  if (!decoded.ok()) {
    return Error{name + ": not a valid Draco mesh (" + decoded.status().error_msg_string() + ")"};
  }
  const std::unique_ptr<draco::Mesh> dm = std::move(decoded).value();
  using draco::DT_FLOAT32, draco::DT_UINT32, draco::DT_UINT8;
  const auto pos_attr =
      tile_attribute(*dm, scene_pack::kPositionAttribute, DT_FLOAT32, 3, "position", name);
  const auto nrm_attr =
      tile_attribute(*dm, scene_pack::kNormalAttribute, DT_FLOAT32, 3, "normal", name);
  const auto fid_attr =
      tile_attribute(*dm, scene_pack::kFeatureIdAttribute, DT_UINT32, 1, "feature id", name);
  const auto cls_attr =
      tile_attribute(*dm, scene_pack::kFeatureClassAttribute, DT_UINT8, 1, "feature class", name);
  for (const auto* a : {&pos_attr, &nrm_attr, &fid_attr, &cls_attr}) {
    if (!a->ok()) return a->error();
  }
  const draco::PointAttribute* pos = *pos_attr;
  const draco::PointAttribute* nrm = *nrm_attr;
  const draco::PointAttribute* fid = *fid_attr;
  const draco::PointAttribute* cls = *cls_attr;
  const draco::PointAttribute* param = nullptr;  // optional
  if (dm->GetAttributeByUniqueId(scene_pack::kClassParamAttribute) != nullptr) {
    const auto param_attr = tile_attribute(*dm, scene_pack::kClassParamAttribute, DT_FLOAT32, 1,
                                           "class parameter", name);
    if (!param_attr.ok()) return param_attr.error();
    param = *param_attr;
  }
  if (class_params != nullptr) {
    class_params->clear();
    if (param != nullptr) class_params->resize(dm->num_points());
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
    for (const glm::vec3& q : {v.position, v.normal}) {
      if (!(std::fabs(q.x) <= kMaxTileReach_m && std::fabs(q.y) <= kMaxTileReach_m &&
            std::fabs(q.z) <= kMaxTileReach_m)) {
        return Error{name + ": vertex " + std::to_string(p.value()) +
                     " lies beyond 1000 km of the tile origin or is not a number"};
      }
    }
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

Result<TileRead> read_scene_tile(const std::string& dir, const SceneTile& tile,
                                 std::size_t feature_count) {
  const std::string path = dir + "/" + tile.file;
  const auto t0 = Clock::now();
  auto bytes = read_binary_file(path);
  if (!bytes.ok()) return bytes.error();
  const auto t1 = Clock::now();
  if (tile.bytes != 0 && bytes->size() != tile.bytes) {
    return Error{path + ": truncated or altered tile: " + std::to_string(bytes->size()) +
                 " bytes, scene.json says " + std::to_string(tile.bytes)};
  }
  TileRead out;
  auto mesh =
      decode_scene_tile(bytes->data(), bytes->size(), path, feature_count, &out.class_params);
  if (!mesh.ok()) return mesh.error();
  out.mesh = std::move(mesh).value();
  out.mesh.origin_enu = tile.mesh.origin_enu;
  out.file_bytes = bytes->size();
  out.read_ms = ms_between(t0, t1);
  out.decode_ms = ms_between(t1, Clock::now());
  return out;
}

Result<Scene> load_scene_pack(const std::string& dir, LoadReport& report,
                              SceneLoadOptions options) {
  if (options.rows != nullptr)  // the tiles' feature ids are checked against the table
    return Error{dir + ": a table handed over row by row is load_scene_index's, not a load's"};
  auto scene = load_scene_index(dir, options);
  if (!scene.ok()) return scene.error();
  load_tiles(dir, *scene, report);
  return scene;
}

Result<Scene> load_scene_index(const std::string& dir, SceneLoadOptions options) {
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
  const bool binary_index = scene.format_version == scene_pack::kVersion;
  if (!r.failed() && !binary_index && scene.format_version != scene_pack::kJsonIndexVersion) {
    root["version"].fail("this runtime reads versions " +
                         std::to_string(scene_pack::kJsonIndexVersion) + " and " +
                         std::to_string(scene_pack::kVersion) + ", the pack is version " +
                         std::to_string(scene.format_version) + " (re-bake it)");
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
  // Optional (packs before the far ground have none); the layer, spacing and skirt are
  // informative.
  if (const JsonValue far = root["far_base"]; far.present())
    scene.far_base_from_m = far["drawn_from_m"].number(0.0, 1e6);
  read_atlas(root["glyph_atlas"], scene);
  if (!binary_index) {  // version 1: the tables in scene.json
    read_features(root["features"], options, scene);
    read_labels(root["labels"], scene);
    read_tiles(root["tiles"], scene);
    if (r.failed()) return r.error();
    if (const SceneIndexRows* rows = options.rows) {  // read whole, handed over as version 2's
      for (std::size_t i = 1; i < scene.features.size(); ++i) {
        const SceneFeature& f = scene.features[i];
        if (Status s = rows->feature(f, scene.kind(f), scene.name(f), scene.source_id(f)); !s.ok())
          return s.error();
      }
      for (const SceneLabel& l : scene.labels)
        if (Status s = rows->label(l); !s.ok()) return s.error();
      scene.features.resize(1), scene.labels.clear(), scene.source_ids.clear();
    }
    return scene;
  }
  const JsonValue index = root["index"];
  const std::string file = index["file"].string();
  const auto bytes = index["bytes"].integer<std::uint64_t>();
  if (!r.failed() && !scene_pack::stays_inside_pack(file))
    index["file"].fail("must stay inside the pack folder");
  if (r.failed()) return r.error();
  if (Status s = read_pack_index(dir + "/" + file, bytes, options, scene); !s.ok())
    return s.error();
  return scene;
}

}  // namespace berann
