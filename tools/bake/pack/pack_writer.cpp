#include "bake/pack/pack_writer.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <ostream>
#include <type_traits>

#include <draco/compression/encode.h>
#include <draco/mesh/mesh.h>
#include <glm/common.hpp>
#include <nlohmann/json.hpp>

#include <berann/core/file_io.hpp>
#include <berann/scene/scene_pack_format.hpp>
#include "bake/parallel.hpp"

namespace berann::bake {

namespace {

using nlohmann::json;

json to_json(const glm::dvec3& v) {
  return json::array({v.x, v.y, v.z});
}

// Centimetre rounding keeps scene.json small; positions in tiles carry full precision.
double round_cm(double v) {
  return std::round(v * 100.0) / 100.0;
}
json to_json_cm(const glm::dvec3& v) {
  return json::array({round_cm(v.x), round_cm(v.y), round_cm(v.z)});
}

json bounds_json(const Aabb& b) {
  return {{"min", to_json_cm(b.min)}, {"max", to_json_cm(b.max)}};
}

// The columnar feature table (see the loader, scene_pack.cpp, and docs/scene_pack.md).
json feature_table(const BakedScene& scene) {
  const std::vector<SceneFeature>& features = scene.features;
  const SceneText& text = *scene.text;
  std::map<std::string, std::size_t, std::less<>> class_index, kind_index;
  json classes = json::array(), kinds = json::array();
  json cls = json::array(), kind = json::array(), name = json::array(), source = json::array();
  json height = json::array(), area = json::array(), landmark = json::array();
  json centroid = json::array();
  auto intern = [](std::map<std::string, std::size_t, std::less<>>& index, json& table,
                   std::string_view v) {
    auto [it, inserted] = index.try_emplace(std::string(v), index.size());
    if (inserted) table.push_back(v);
    return it->second;
  };
  for (std::size_t i = 1; i < features.size(); ++i) {
    const SceneFeature& f = features[i];
    cls.push_back(intern(class_index, classes, std::string(feature_class_name(f.feature_class))));
    kind.push_back(intern(kind_index, kinds, text.kind(f.kind_index)));
    name.push_back(text.view(f.name_text));
    source.push_back(scene.source_id(f));
    height.push_back(round_cm(f.height_m));
    area.push_back(round_cm(f.area_m2));
    landmark.push_back(f.landmark ? 1 : 0);
    for (int a = 0; a < 3; ++a) centroid.push_back(round_cm(f.centroid_enu[a]));
  }
  return {{"count", features.size() - 1},
          {"classes", classes},
          {"kinds", kinds},
          {"class", cls},
          {"kind", kind},
          {"name", name},
          {"source", source},
          {"height_m", height},
          {"area_m2", area},
          {"landmark", landmark},
          {"centroid_enu", centroid}};
}

// The binary index (scene_pack_format.hpp, docs/scene_pack.md; read by
// runtime/scene/pack_index.cpp): appends little-endian values, handed to the file a MiB at a
// time (a country's index is gigabytes: it is not held whole).
class IndexWriter {
 public:
  explicit IndexWriter(std::ostream& file) : file_(file) {}
  template <typename T>
  void value(T v) {
    static_assert(std::is_arithmetic_v<T>);
    const auto* p = reinterpret_cast<const char*>(&v);
    bytes_.append(p, sizeof v);
  }
  void string(std::string_view s) {
    value(static_cast<std::uint32_t>(s.size()));
    bytes_.append(s);
    if (bytes_.size() >= kFlushBytes) flush();
  }
  // What is left handed to the file; the bytes written so far.
  std::size_t flush() {
    file_.write(bytes_.data(), static_cast<std::streamsize>(bytes_.size()));
    written_ += bytes_.size();
    bytes_.clear();
    return written_;
  }
  // scene.json's centimetre rounding, as an integer; out of its range is the bake's error.
  Status centimetres(double v, const char* what) {
    const double cm = std::round(v * 100.0);
    if (!(std::fabs(cm) <= 2147483647.0))
      return Error{std::string(what) + " " + std::to_string(v) +
                   " m is beyond the index's +-21,474 km"};
    value(static_cast<std::int32_t>(cm));
    return ok_status();
  }
  Status count(std::size_t n, std::size_t limit, const char* what) {
    if (n > limit)
      return Error{std::string("the index holds at most ") + std::to_string(limit) + " " + what +
                   ", the scene has " + std::to_string(n)};
    value(static_cast<std::uint32_t>(n));
    return ok_status();
  }

 private:
  static constexpr std::size_t kFlushBytes = std::size_t{1} << 20;
  std::ostream& file_;
  std::string bytes_;
  std::size_t written_ = 0;
};

#define BERANN_TRY(expr)                \
  do {                                  \
    if (Status s_ = (expr); !s_.ok()) { \
      return s_.error();                \
    }                                   \
  } while (false)

}  // namespace

// One section's records, as they come, in DIR/index.bin.<name>.
struct PackIndexStream::Part {
  explicit Part(std::string p)
      : path(std::move(p)), file(path, std::ios::binary | std::ios::trunc), out(file) {}
  std::string path;
  std::ofstream file;
  IndexWriter out;
};

PackIndexStream::PackIndexStream(std::string dir) : dir_(std::move(dir)) {
  if (Status s = make_directories(dir_); !s.ok()) {
    error_ = s.error().message;
    return;
  }
  const std::string index = dir_ + "/" + scene_pack::kIndexFile;
  features_part_ = std::make_unique<Part>(index + ".features");
  tiles_part_ = std::make_unique<Part>(index + ".tiles");
  labels_part_ = std::make_unique<Part>(index + ".labels");
  for (const Part* part : parts())
    if (!part->file && error_.empty()) error_ = part->path + ": cannot be written";
}

PackIndexStream::~PackIndexStream() {
  std::error_code ec;
  for (Part* part : parts())
    if (part) {
      part->file.close();
      std::filesystem::remove(part->path, ec);
    }
}

// A row's error: the stream's from then on, naming its folder.
Status PackIndexStream::failed(const Error& e) {
  error_ = dir_ + ": " + e.message;
  return Error{error_};
}

Status PackIndexStream::feature(const SceneFeature& f, std::string_view kind, std::string_view name,
                                std::string_view source) {
  if (!error_.empty()) return Error{error_};
  const auto intern = [](std::map<std::string, std::uint16_t, std::less<>>& index,
                         std::vector<std::string>& table, std::string_view v) {
    auto [it, inserted] =
        index.try_emplace(std::string(v), static_cast<std::uint16_t>(index.size()));
    if (inserted) table.emplace_back(v);
    return it->second;
  };
  if (kind_index_.size() == 65536 && !kind_index_.contains(kind))
    return failed(Error{"the index holds at most 65,536 feature kinds"});
  IndexWriter& out = features_part_->out;
  const Status written = [&]() -> Status {
    out.value(intern(class_index_, classes_, feature_class_name(f.feature_class)));
    out.value(intern(kind_index_, kinds_, kind));
    out.value(static_cast<std::uint32_t>(f.landmark ? 1 : 0));
    for (int a = 0; a < 3; ++a) BERANN_TRY(out.centimetres(f.centroid_enu[a], "a centroid"));
    out.value(static_cast<std::int64_t>(std::llround(static_cast<double>(f.area_m2) * 100.0)));
    BERANN_TRY(out.centimetres(f.height_m, "a height"));
    out.string(name);
    out.string(source);
    return ok_status();
  }();
  if (!written.ok()) return failed(written.error());
  ++features_;
  return ok_status();
}

Status PackIndexStream::tile(const SceneTile& t, const std::vector<SceneLoa>& loas) {
  if (!error_.empty()) return Error{error_};
  std::uint32_t layer =
      t.layer == kFarBaseLayer ? scene_pack::kIndexFarBaseLayer : scene_pack::kIndexBaseLayer;
  for (std::size_t k = 0; k < loas.size(); ++k)
    if (loas[k].name == t.layer) layer = static_cast<std::uint32_t>(k + 1);
  if (layer == scene_pack::kIndexBaseLayer && t.layer != kBaseLayer)
    return failed(
        Error{"tile " + t.file + ": layer " + t.layer + " is not the base, the far base or a LoA"});
  IndexWriter& out = tiles_part_->out;
  const Status written = [&]() -> Status {
    out.value(layer);
    out.string(t.file);
    for (int a = 0; a < 3; ++a) out.value(t.mesh.origin_enu[a]);
    for (int a = 0; a < 3; ++a) BERANN_TRY(out.centimetres(t.bounds_enu.min[a], "a tile bound"));
    for (int a = 0; a < 3; ++a) BERANN_TRY(out.centimetres(t.bounds_enu.max[a], "a tile bound"));
    out.value(static_cast<std::uint8_t>(t.position_bits));
    out.value(t.position_error_m);
    out.value(static_cast<std::uint64_t>(t.bytes));
    out.value(static_cast<std::uint64_t>(t.vertices));
    out.value(static_cast<std::uint64_t>(t.triangles));
    return ok_status();
  }();
  if (!written.ok()) return failed(written.error());
  tile_bounds_.min = glm::min(tile_bounds_.min, t.bounds_enu.min);
  tile_bounds_.max = glm::max(tile_bounds_.max, t.bounds_enu.max);
  ++tiles_;
  return ok_status();
}

Aabb PackIndexStream::tile_bounds() const {
  return tiles_ == 0 ? Aabb{glm::dvec3(0.0), glm::dvec3(0.0)} : tile_bounds_;
}

Status PackIndexStream::label(const SceneLabel& l) {
  if (!error_.empty()) return Error{error_};
  IndexWriter& out = labels_part_->out;
  const Status written = [&]() -> Status {
    out.string(l.text);
    out.value(l.feature_id);
    BERANN_TRY(out.count(l.polyline_enu.size(), 0xFFFFFFFFu, "label points"));
    for (const glm::dvec2& p : l.polyline_enu) {
      BERANN_TRY(out.centimetres(p.x, "a label point"));
      BERANN_TRY(out.centimetres(p.y, "a label point"));
    }
    return ok_status();
  }();
  if (!written.ok()) return failed(written.error());
  ++labels_;
  return ok_status();
}

Result<std::size_t> PackIndexStream::finish() {
  static_assert(std::endian::native == std::endian::little);
  if (!error_.empty()) return Error{error_};
  error_ = "an index stream is spent by finish";
  std::array<std::size_t, 3> part_bytes{};
  for (std::size_t k = 0; k < part_bytes.size(); ++k) {
    Part& part = *parts()[k];
    part_bytes[k] = part.out.flush();
    part.file.close();
    if (!part.file) return Error{part.path + ": write error"};
  }
  const std::string path = dir_ + "/" + scene_pack::kIndexFile;
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  if (!file) return Error{path + ": cannot be written"};
  // The part `k`'s records into the index, where they are: all of them, or an error naming it.
  const auto append = [&](std::size_t k) -> Status {
    if (part_bytes[k] == 0) return ok_status();
    const Part& part = *parts()[k];
    std::ifstream in(part.path, std::ios::binary);
    const std::streamoff before = file.tellp();
    if (in) file << in.rdbuf();
    if (!in || !file || file.tellp() - before != std::streamoff(part_bytes[k]))
      return Error{part.path + ": not read back whole into " + path};
    return ok_status();
  };
  // The index's own counts past what it holds: the pack folder's error.
  const auto in_dir = [&](Status s) -> Status {
    return s.ok() ? s : Error{dir_ + ": " + s.error().message};
  };
  const auto written = [&]() -> Result<std::size_t> {
    IndexWriter out(file);
    for (char c : scene_pack::kIndexMagic) out.value(c);
    out.value(scene_pack::kIndexVersion);
    for (const auto* table : {&classes_, &kinds_}) {
      out.value(static_cast<std::uint32_t>(table->size()));
      for (const std::string& v : *table) out.string(v);
    }
    BERANN_TRY(in_dir(out.count(features_, 0xFFFFFFFEu, "features")));
    (void)out.flush();
    BERANN_TRY(append(0));
    out.value(scene_pack::kIndexFeaturesEnd);
    BERANN_TRY(in_dir(out.count(tiles_, 0xFFFFFFFFu, "tiles")));
    (void)out.flush();
    BERANN_TRY(append(1));
    out.value(scene_pack::kIndexTilesEnd);
    BERANN_TRY(in_dir(out.count(labels_, 0xFFFFFFFFu, "labels")));
    (void)out.flush();
    BERANN_TRY(append(2));
    out.value(scene_pack::kIndexLabelsEnd);
    return out.flush() + part_bytes[0] + part_bytes[1] + part_bytes[2];
  }();
  file.close();
  std::error_code ec;
  for (const Part* part : parts()) std::filesystem::remove(part->path, ec);
  if (!written.ok() || !file) {
    std::filesystem::remove(path, ec);  // no index but a whole one
    return written.ok() ? Error{path + ": write error"} : written.error();
  }
  return *written;
}

namespace {

#undef BERANN_TRY

int add_attribute(draco::Mesh& mesh, draco::GeometryAttribute::Type type, int components,
                  draco::DataType data_type, std::size_t bytes_per_component) {
  draco::GeometryAttribute attribute;
  attribute.Init(type, nullptr, static_cast<std::uint8_t>(components), data_type, false,
                 static_cast<std::int64_t>(bytes_per_component * components), 0);
  return mesh.AddAttribute(attribute, true, mesh.num_points());
}

}  // namespace

int position_bits_for(double extent_m, double tolerance_m) {
  for (int bits = 8; bits < 30; ++bits) {
    if (extent_m / (std::ldexp(1.0, bits) - 1.0) <= tolerance_m) return bits;
  }
  return 30;
}

double position_error_m(double extent_m, int bits) {
  return 0.5 * extent_m / (std::ldexp(1.0, bits) - 1.0);
}

Result<std::vector<std::uint8_t>> encode_scene_tile(const Mesh& mesh,
                                                    const std::vector<float>& class_params,
                                                    int position_bits, int encoder_speed) {
  BERANN_CHECK(class_params.empty() || class_params.size() == mesh.vertices.size(),
               "one class parameter per vertex");
  draco::Mesh dm;
  dm.set_num_points(static_cast<std::uint32_t>(mesh.vertices.size()));
  const int pos = add_attribute(dm, draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32, 4);
  const int nrm = add_attribute(dm, draco::GeometryAttribute::NORMAL, 3, draco::DT_FLOAT32, 4);
  const int fid = add_attribute(dm, draco::GeometryAttribute::GENERIC, 1, draco::DT_UINT32, 4);
  const int cls = add_attribute(dm, draco::GeometryAttribute::GENERIC, 1, draco::DT_UINT8, 1);
  const int param = class_params.empty() ? -1
                                         : add_attribute(dm, draco::GeometryAttribute::GENERIC, 1,
                                                         draco::DT_FLOAT32, 4);
  BERANN_CHECK(param == -1 || param == scene_pack::kClassParamAttribute,
               "Draco attribute order must match scene_pack_format.hpp");
  BERANN_CHECK(pos == scene_pack::kPositionAttribute && nrm == scene_pack::kNormalAttribute &&
                   fid == scene_pack::kFeatureIdAttribute &&
                   cls == scene_pack::kFeatureClassAttribute,
               "Draco attribute order must match scene_pack_format.hpp");
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const MeshVertex& v = mesh.vertices[i];
    const draco::AttributeValueIndex index(static_cast<std::uint32_t>(i));
    dm.attribute(pos)->SetAttributeValue(index, &v.position[0]);
    dm.attribute(nrm)->SetAttributeValue(index, &v.normal[0]);
    dm.attribute(fid)->SetAttributeValue(index, &v.feature_id);
    dm.attribute(cls)->SetAttributeValue(index, &v.feature_class);
    if (param != -1) dm.attribute(param)->SetAttributeValue(index, &class_params[i]);
  }
  for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    dm.AddFace({draco::PointIndex(mesh.indices[t]), draco::PointIndex(mesh.indices[t + 1]),
                draco::PointIndex(mesh.indices[t + 2])});
  }
  draco::Encoder encoder;
  encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, position_bits);
  encoder.SetAttributeQuantization(draco::GeometryAttribute::NORMAL,
                                   scene_pack::kNormalQuantizationBits);
  // Draco quantizes only float attributes: this touches the class parameter, not the ids.
  encoder.SetAttributeQuantization(draco::GeometryAttribute::GENERIC,
                                   scene_pack::kClassParamQuantizationBits);
  encoder.SetSpeedOptions(encoder_speed, encoder_speed);
  draco::EncoderBuffer buffer;
  const draco::Status status = encoder.EncodeMeshToBuffer(dm, &buffer);
  if (!status.ok()) return Error{std::string("Draco encoding failed: ") + status.error_msg()};
  // The loader refuses a tile that claims more than its size allows; never write one.
  const std::uint64_t faces = mesh.indices.size() / 3, points = mesh.vertices.size();
  if (faces > scene_pack::max_tile_faces(buffer.size()) ||
      points > scene_pack::max_tile_points(buffer.size())) {
    return Error{"a tile of " + std::to_string(faces) + " faces and " + std::to_string(points) +
                 " points in " + std::to_string(buffer.size()) +
                 " bytes is more than a scene pack tile may hold (scene_pack_format.hpp); use "
                 "smaller tiles"};
  }
  return std::vector<std::uint8_t>(buffer.data(), buffer.data() + buffer.size());
}

Result<PackTiles> write_scene_tiles(const BakedScene& scene, const std::string& dir,
                                    const PackOptions& options) {
  if (Status s = make_directories(dir + "/" + scene_pack::kTileFolder); !s.ok()) return s.error();
  struct Encoded {
    int bits = 0;
    double extent = 0.0;
    Result<std::vector<std::uint8_t>> bytes = Error{"not encoded"};
  };
  std::vector<Encoded> encoded(scene.tiles.size());
  parallel_for(scene.tiles.size(), options.threads, [&](std::size_t i) {
    const BakedTile& tile = scene.tiles[i];
    const Aabb b = tile.mesh.bounds_enu();
    const glm::dvec3 size = b.max - b.min;
    // Draco quantizes over the largest extent of the tile's positions.
    Encoded& e = encoded[i];
    e.extent = std::max({size.x, size.y, size.z, 1e-3});
    e.bits = position_bits_for(e.extent, options.tolerance_m);
    e.bytes = encode_scene_tile(tile.mesh, tile.class_params, e.bits, options.encoder_speed);
  });
  PackTiles out;
  PackSummary& summary = out.summary;
  for (std::size_t i = 0; i < scene.tiles.size(); ++i) {
    const BakedTile& tile = scene.tiles[i];
    const Encoded& enc = encoded[i];
    if (!enc.bytes.ok()) {
      return Error{dir + ": tile " + tile.layer + " " + std::to_string(tile.ix) + "," +
                   std::to_string(tile.iy) + ": " + enc.bytes.error().message};
    }
    const std::vector<std::uint8_t>& bytes = *enc.bytes;
    const std::string file = std::string(scene_pack::kTileFolder) + "/" + tile.layer + "_" +
                             std::to_string(tile.ix) + "_" + std::to_string(tile.iy) + ".drc";
    if (Status s = write_binary_file(dir + "/" + file, bytes.data(), bytes.size()); !s.ok()) {
      return s.error();
    }
    out.cells.emplace_back(tile.ix, tile.iy);
    SceneTile& e = out.entries.emplace_back();
    e.file = file;
    e.layer = tile.layer;
    e.mesh.origin_enu = tile.mesh.origin_enu;
    e.bounds_enu = tile.mesh.bounds_enu();
    e.position_bits = enc.bits;
    e.position_error_m = position_error_m(enc.extent, enc.bits);
    e.bytes = bytes.size();
    e.vertices = tile.mesh.vertices.size();
    e.triangles = tile.mesh.indices.size() / 3;
    ++summary.tiles;
    summary.vertices += tile.mesh.vertices.size();
    summary.triangles += tile.mesh.indices.size() / 3;
    summary.tile_bytes += bytes.size();
    summary.raw_bytes += tile.mesh.vertices.size() * sizeof(MeshVertex) +
                         tile.mesh.indices.size() * sizeof(std::uint32_t);
  }
  return out;
}

Result<PackSummary> write_scene_pack(const BakedScene& scene, const GeoPoint& origin,
                                     const GlyphAtlas& atlas, const std::string& dir,
                                     const PackOptions& options) {
  auto tiles = write_scene_tiles(scene, dir, options);
  if (!tiles.ok()) return tiles.error();
  return write_pack_index(scene, *tiles, origin, atlas, dir, options);
}

namespace {

// scene.json, with version 2's index.bin from `rows` (spent), or version 1's tables from
// `scene` in it.
Result<PackSummary> write_pack(PackIndexStream* rows, const BakedScene* scene,
                               const std::vector<SceneLoa>& scene_loas,
                               const BakedScene::FarBase& far_base, const PackTiles& tiles,
                               const GeoPoint& origin, const GlyphAtlas& atlas,
                               const std::string& dir, const PackOptions& options) {
  if (Status s = make_directories(dir); !s.ok()) return s.error();
  PackSummary summary = tiles.summary;
  const std::vector<SceneTile>& entries = tiles.entries;
  Aabb all{glm::dvec3(1e300), glm::dvec3(-1e300)};
  if (rows != nullptr) {  // after those it was given
    for (const SceneTile& e : entries)
      if (Status s = rows->tile(e, scene_loas); !s.ok()) return s.error();
    all = rows->tile_bounds();
  } else {
    for (const SceneTile& e : entries) {
      all.min = glm::min(all.min, e.bounds_enu.min);
      all.max = glm::max(all.max, e.bounds_enu.max);
    }
    if (entries.empty()) all = {glm::dvec3(0.0), glm::dvec3(0.0)};
  }

  json loas = json::array();
  for (const SceneLoa& l : scene_loas)
    loas.push_back({{"name", l.name}, {"description", l.description}});
  json root{{"format", scene_pack::kFormatName},
            {"version", rows != nullptr ? scene_pack::kVersion : scene_pack::kJsonIndexVersion},
            {"origin",
             {{"lat_deg", origin.lat_deg}, {"lon_deg", origin.lon_deg}, {"alt_m", origin.alt_m}}},
            {"bounds_enu", bounds_json(all)},
            {"tolerance_m", options.tolerance_m},
            {"loas", loas}};
  if (rows != nullptr) {
    auto index = rows->finish();
    if (!index.ok()) return index.error();
    summary.index_bytes = *index;
    root["index"] = {{"file", scene_pack::kIndexFile}, {"bytes", *index}};
  } else {
    json labels = json::array();
    for (const SceneLabel& l : scene->labels) {
      json line = json::array();
      for (const auto& p : l.polyline_enu) line.push_back({round_cm(p.x), round_cm(p.y)});
      labels.push_back({{"text", l.text}, {"feature", l.feature_id}, {"polyline_enu", line}});
    }
    json tile_list = json::array();
    for (const SceneTile& e : entries)
      tile_list.push_back({{"file", e.file},
                           {"layer", e.layer},
                           {"origin_enu", to_json(e.mesh.origin_enu)},
                           {"bounds_enu", bounds_json(e.bounds_enu)},
                           {"bytes", e.bytes},
                           {"vertices", e.vertices},
                           {"triangles", e.triangles},
                           {"position_bits", e.position_bits},
                           {"position_error_m", e.position_error_m}});
    root["tiles"] = std::move(tile_list);
    root["features"] = feature_table(*scene);
    root["labels"] = std::move(labels);
  }
  if (far_base.drawn_from_m > 0.0)
    root["far_base"] = {{"layer", kFarBaseLayer},
                        {"drawn_from_m", far_base.drawn_from_m},
                        {"terrain_spacing_m", far_base.terrain_spacing_m},
                        {"skirt_m", far_base.skirt_m}};
  if (!atlas.image_file.empty()) {
    json glyphs = json::array();
    for (const GlyphInfo& g : atlas.glyphs) {
      glyphs.push_back(
          {g.codepoint, g.x, g.y, g.width, g.height, g.bearing_x, g.bearing_y, g.advance});
    }
    root["glyph_atlas"] = {{"image", atlas.image_file},    {"width", atlas.width},
                           {"height", atlas.height},       {"pixel_size", atlas.pixel_size},
                           {"spread_px", atlas.spread_px}, {"glyphs", glyphs}};
    std::error_code ec;
    summary.atlas_bytes = std::filesystem::file_size(dir + "/" + atlas.image_file, ec);
  }
  const std::string text = root.dump();
  summary.json_bytes = text.size();
  if (Status s = write_text_file(dir + "/" + scene_pack::kSceneFile, text); !s.ok()) {
    return s.error();
  }
  return summary;
}

}  // namespace

Result<PackSummary> write_pack_index(const BakedScene& scene, const PackTiles& tiles,
                                     const GeoPoint& origin, const GlyphAtlas& atlas,
                                     const std::string& dir, const PackOptions& options) {
  if (!options.binary_index)
    return write_pack(nullptr, &scene, scene.loas, scene.far_base, tiles, origin, atlas, dir,
                      options);
  PackIndexStream rows(dir);
  for (std::size_t i = 1; i < scene.features.size(); ++i) {
    const SceneFeature& f = scene.features[i];
    if (Status s = rows.feature(f, scene.text->kind(f.kind_index), scene.text->view(f.name_text),
                                scene.source_id(f));
        !s.ok())
      return s.error();
  }
  for (const SceneLabel& l : scene.labels)
    if (Status s = rows.label(l); !s.ok()) return s.error();
  return write_pack(&rows, nullptr, scene.loas, scene.far_base, tiles, origin, atlas, dir, options);
}

Result<PackSummary> write_pack_index(PackIndexStream& rows, const std::vector<SceneLoa>& loas,
                                     const BakedScene::FarBase& far_base, const PackTiles& tiles,
                                     const GeoPoint& origin, const GlyphAtlas& atlas,
                                     const std::string& dir, const PackOptions& options) {
  BERANN_CHECK(options.binary_index, "a streamed index is version 2's");
  return write_pack(&rows, nullptr, loas, far_base, tiles, origin, atlas, dir, options);
}

}  // namespace berann::bake
