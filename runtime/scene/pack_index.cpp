#include "scene/pack_index.hpp"

#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <optional>
#include <vector>

#include <berann/core/json_reader.hpp>
#include <berann/scene/scene_pack_format.hpp>

namespace berann {

namespace {

static_assert(std::endian::native == std::endian::little,
              "the binary index is read as little-endian memory");

constexpr std::size_t kBufferBytes = 64 * 1024;
// The smallest record of each section, for the count checks (a count that the bytes left
// could not hold is refused before anything is reserved for it).
constexpr std::uint64_t kMinFeatureBytes = 2 + 2 + 4 + 12 + 8 + 4 + 4 + 4;
constexpr std::uint64_t kMinTileBytes = 4 + 4 + 24 + 24 + 1 + 8 + 24;
constexpr std::uint64_t kMinLabelBytes = 4 + 4 + 4;
constexpr std::uint64_t kMinStringBytes = 4;
// Centimetres back to metres as scene.json's numbers read (n / 100, not n * 0.01).
constexpr double kCmPerM = 100.0;
// Tile origins and position errors as scene.json's numbers: finite, within the ENU reach.
constexpr double kMaxReach_m = 1e9;

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

// Reads the index front to back through a buffer; keeps the first error with its byte offset
// and the field it was reading (set by at()).
class IndexReader {
 public:
  static constexpr std::uint64_t kNoEntry = ~std::uint64_t{0};
  IndexReader(std::FILE* file, std::string path, std::uint64_t size)
      : file_(file), path_(std::move(path)), size_(size), buffer_(kBufferBytes) {}

  bool failed() const { return !error_.empty(); }
  const std::string& error() const { return error_; }
  std::uint64_t remaining() const { return size_ - offset_; }

  // The field that the next reads belong to, and where it starts: `table` alone, or its
  // entry `index`'s `field` (the name is made only for a message).
  void at(const char* table, std::uint64_t index = kNoEntry, const char* field = nullptr) {
    table_ = table;
    index_ = index;
    field_ = field;
    field_offset_ = offset_;
  }
  void fail(const std::string& why) {
    if (failed()) return;
    std::string where = table_;
    if (index_ != kNoEntry) where += "[" + std::to_string(index_) + "]";
    if (field_ != nullptr) where += std::string(".") + field_;
    error_ = path_ + ": byte " + std::to_string(field_offset_) + ", " + where + ": " + why;
  }

  template <typename T>
  T value() {
    T v{};
    bytes(&v, sizeof v);
    return v;
  }
  // A count of records of at least `min_bytes` each that the bytes left can hold.
  std::uint64_t count(std::uint64_t min_bytes, std::uint64_t limit) {
    const auto n = value<std::uint32_t>();
    if (failed()) return 0;
    if (n > limit) {
      fail(std::to_string(n) + " entries, at most " + std::to_string(limit) + " are read");
    } else if (n * min_bytes > remaining()) {
      fail(std::to_string(n) + " entries cannot fit in the " + std::to_string(remaining()) +
           " bytes left");
    }
    return failed() ? 0 : n;
  }
  std::string string() {
    const std::optional<std::uint32_t> n = string_length();
    if (!n) return {};
    return string_of(*n);
  }
  // A string kept in `text`: straight from the read buffer where it lies whole in it (no
  // string object of its own: a pack has two strings a feature). No text: read past it.
  SceneString string_into(SceneText* text) {
    const std::optional<std::uint32_t> n = string_length();
    if (!n) return {};
    if (*n > end_ - at_) {
      const std::string s = string_of(*n);
      return text ? text->add(s) : SceneString{};
    }
    const SceneString kept =
        text ? text->add({reinterpret_cast<const char*>(buffer_.data() + at_), *n}) : SceneString{};
    at_ += *n;
    offset_ += *n;
    return kept;
  }
  double centimetres() { return value<std::int32_t>() / kCmPerM; }
  // A float64 that is finite and within +-limit.
  double number(double limit) {
    const double v = value<double>();
    if (!failed() && !(std::fabs(v) <= limit))
      fail("expected a finite number within +-" + std::to_string(limit) + ", found " +
           std::to_string(v));
    return v;
  }
  // An error of the reader's caller (SceneIndexRows), as it is.
  void stop(const std::string& error) {
    if (!failed()) error_ = error;
  }
  void end_marker(std::uint32_t marker, const char* section) {
    at(section, kNoEntry, "end");
    if (value<std::uint32_t>() != marker && !failed())
      fail("no end marker: the section's records do not match its count");
  }

 private:
  // A string's length, which the bytes left must hold; none (and the error) where they do not.
  std::optional<std::uint32_t> string_length() {
    const auto n = value<std::uint32_t>();
    if (failed()) return std::nullopt;
    if (n > remaining()) {
      fail("a string of " + std::to_string(n) + " bytes with " + std::to_string(remaining()) +
           " left");
      return std::nullopt;
    }
    return n;
  }
  std::string string_of(std::uint32_t n) {
    std::string s(n, '\0');
    bytes(s.data(), n);
    return s;
  }
  void bytes(void* out, std::size_t n) {
    if (failed()) {
      std::memset(out, 0, n);
      return;
    }
    auto* to = static_cast<std::uint8_t*>(out);
    while (n > 0) {
      if (at_ == end_ && !refill()) {
        std::memset(to, 0, n);
        fail("the file ends here (cut short)");
        return;
      }
      const std::size_t k = std::min(n, end_ - at_);
      std::memcpy(to, buffer_.data() + at_, k);
      at_ += k;
      offset_ += k;
      to += k;
      n -= k;
    }
  }
  bool refill() {
    at_ = 0;
    end_ = std::fread(buffer_.data(), 1, buffer_.size(), file_);
    return end_ > 0;
  }

  std::FILE* file_;
  std::string path_;
  std::uint64_t size_;
  std::vector<std::uint8_t> buffer_;
  std::size_t at_ = 0, end_ = 0;
  std::uint64_t offset_ = 0;
  const char* table_ = "the header";
  std::uint64_t index_ = kNoEntry;
  const char* field_ = nullptr;
  std::uint64_t field_offset_ = 0;
  std::string error_;
};

// The entry `i` of a dictionary; T{} (and an error) where there is none.
template <typename T>
T lookup(IndexReader& in, std::uint32_t i, const std::vector<T>& dictionary, const char* name) {
  if (in.failed()) return T{};
  if (i >= dictionary.size()) {
    in.fail(std::to_string(i) + " is not in " + name + " (" + std::to_string(dictionary.size()) +
            " entries)");
    return T{};
  }
  return dictionary[i];
}

// A dictionary of strings: `take` gets each entry as it is read (and may fail it there, so
// the error names the entry's byte).
template <typename Take>
void read_dictionary(IndexReader& in, const char* name, Take take) {
  in.at(name);
  const std::uint64_t n =
      in.count(kMinStringBytes, std::numeric_limits<std::uint16_t>::max() + std::uint64_t{1});
  for (std::uint64_t i = 0; i < n && !in.failed(); ++i) {
    in.at(name, i);
    const std::string text = in.string();
    if (!in.failed()) take(text);
  }
}

// The features (kept, or handed to options.rows): their count.
std::uint64_t read_features(IndexReader& in, SceneLoadOptions options, Scene& scene) {
  std::vector<FeatureClass> classes;
  read_dictionary(in, "classes", [&](const std::string& text) {
    const std::optional<FeatureClass> c = feature_class_from_name(text);
    if (!c) in.fail(JsonReader::quoted(text) + " is not a feature class");
    classes.push_back(c.value_or(FeatureClass::none));
  });
  std::vector<std::uint16_t> kinds;  // the scene's index of each
  read_dictionary(in, "kinds", [&](const std::string& text) {
    const std::optional<std::uint16_t> k = scene.text->add_kind(text);
    if (!k)
      in.fail("more kinds than the scene holds (" + std::to_string(SceneText::kMaxKinds) +
              ", \"\" included)");
    kinds.push_back(k.value_or(0));
  });
  in.at("features");
  const std::uint64_t n = in.count(kMinFeatureBytes, std::numeric_limits<std::uint32_t>::max() - 1);
  const SceneIndexRows* rows = options.rows;
  scene.features.clear();
  if (rows == nullptr) scene.features.reserve(n + 1);
  scene.features.emplace_back();  // [0]: none
  if (options.source_ids && rows == nullptr) {
    scene.source_ids.reserve(n + 1);
    scene.source_ids.emplace_back();  // [0]: none
  }
  SceneFeature handed;  // a feature handed over (rows), its strings read apart
  std::string name, source;
  for (std::uint64_t i = 0; i < n && !in.failed(); ++i) {
    SceneFeature& f = rows != nullptr ? handed : scene.features.emplace_back();
    f.id = static_cast<std::uint32_t>(i + 1);
    in.at("features", i, "class");
    f.feature_class = lookup(in, in.value<std::uint16_t>(), classes, "classes");
    in.at("features", i, "kind");
    f.kind_index = lookup(in, in.value<std::uint16_t>(), kinds, "kinds");
    in.at("features", i, "flags");
    const auto flags = in.value<std::uint32_t>();
    if (flags > 1 && !in.failed()) in.fail("unknown flags " + std::to_string(flags));
    f.landmark = (flags & 1u) != 0;
    in.at("features", i, "centroid_enu");
    for (int a = 0; a < 3; ++a) f.centroid_enu[a] = static_cast<float>(in.centimetres());
    in.at("features", i, "area_m2");
    f.area_m2 = static_cast<float>(static_cast<double>(in.value<std::int64_t>()) / kCmPerM);
    in.at("features", i, "height_m");
    f.height_m = static_cast<float>(in.centimetres());
    in.at("features", i, "name");
    if (rows != nullptr) {
      name = in.string();
      in.at("features", i, "source");
      source = in.string();
      if (in.failed()) break;
      if (!options.source_ids) source.clear();
      if (Status s = rows->feature(f, scene.text->kind(f.kind_index), name, source); !s.ok())
        in.stop(s.error().message);
      continue;
    }
    f.name_text = in.string_into(scene.text.get());
    in.at("features", i, "source");
    const SceneString source_id = in.string_into(options.source_ids ? scene.text.get() : nullptr);
    if (options.source_ids) scene.source_ids.push_back(source_id);
  }
  in.end_marker(scene_pack::kIndexFeaturesEnd, "features");
  return n;
}

void read_tiles(IndexReader& in, Scene& scene) {
  in.at("tiles");
  const std::uint64_t n = in.count(kMinTileBytes, std::numeric_limits<std::uint32_t>::max());
  scene.tiles.reserve(n);
  for (std::uint64_t i = 0; i < n && !in.failed(); ++i) {
    SceneTile t;
    in.at("tiles", i, "layer");
    const auto layer = in.value<std::uint32_t>();
    if (layer == scene_pack::kIndexBaseLayer) {
      t.layer = kBaseLayer;
    } else if (layer == scene_pack::kIndexFarBaseLayer) {
      t.layer = kFarBaseLayer;
    } else if (layer <= scene.loas.size()) {
      t.layer = scene.loas[layer - 1].name;
    } else if (!in.failed()) {
      in.fail(std::to_string(layer) + " is neither 0 (the base layer), 4294967295 (the far " +
              "ground) nor one of scene.json's " + std::to_string(scene.loas.size()) + " loas");
    }
    in.at("tiles", i, "file");
    t.file = in.string();
    if (!in.failed() && !scene_pack::stays_inside_pack(t.file))
      in.fail("must stay inside the pack folder");
    in.at("tiles", i, "origin_enu");
    for (int a = 0; a < 3; ++a) t.mesh.origin_enu[a] = in.number(kMaxReach_m);
    in.at("tiles", i, "bounds_enu");
    for (int a = 0; a < 3; ++a) t.bounds_enu.min[a] = in.centimetres();
    for (int a = 0; a < 3; ++a) t.bounds_enu.max[a] = in.centimetres();
    if (!in.failed() && t.bounds_enu.empty()) in.fail("min is above max");
    in.at("tiles", i, "position_bits");
    t.position_bits = in.value<std::uint8_t>();
    if (!in.failed() && (t.position_bits < 1 || t.position_bits > 30))
      in.fail("must be in [1, 30], found " + std::to_string(t.position_bits));
    in.at("tiles", i, "position_error_m");
    t.position_error_m = in.number(kMaxReach_m);
    in.at("tiles", i, "bytes");
    t.bytes = in.value<std::uint64_t>();
    in.at("tiles", i, "vertices");
    t.vertices = in.value<std::uint64_t>();
    in.at("tiles", i, "triangles");
    t.triangles = in.value<std::uint64_t>();
    scene.tiles.push_back(std::move(t));
  }
  in.end_marker(scene_pack::kIndexTilesEnd, "tiles");
}

// The labels of `features` features (kept, or handed to rows).
void read_labels(IndexReader& in, std::uint64_t features, const SceneIndexRows* rows,
                 Scene& scene) {
  in.at("labels");
  const std::uint64_t n = in.count(kMinLabelBytes, std::numeric_limits<std::uint32_t>::max());
  if (rows == nullptr) scene.labels.reserve(n);
  for (std::uint64_t i = 0; i < n && !in.failed(); ++i) {
    SceneLabel l;
    in.at("labels", i, "text");
    l.text = in.string();
    in.at("labels", i, "feature");
    l.feature_id = in.value<std::uint32_t>();
    if (!in.failed() && l.feature_id > features)
      in.fail("no such feature id " + std::to_string(l.feature_id));
    in.at("labels", i, "polyline_enu");
    const std::uint64_t points = in.count(8, std::numeric_limits<std::uint32_t>::max());
    l.polyline_enu.reserve(points);
    for (std::uint64_t k = 0; k < points && !in.failed(); ++k) {
      const double x = in.centimetres();
      l.polyline_enu.emplace_back(x, in.centimetres());
    }
    if (rows == nullptr) {
      scene.labels.push_back(std::move(l));
    } else if (!in.failed()) {
      if (Status s = rows->label(l); !s.ok()) in.stop(s.error().message);
    }
  }
  in.end_marker(scene_pack::kIndexLabelsEnd, "labels");
}

}  // namespace

Status read_pack_index(const std::string& path, std::uint64_t expected_bytes,
                       SceneLoadOptions options, Scene& scene) {
  const std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "rb"));
  if (!file) return Error{path + ": cannot open (" + std::strerror(errno) + ")"};
  if (std::fseek(file.get(), 0, SEEK_END) != 0)
    return Error{path + ": cannot seek (" + std::strerror(errno) + ")"};
  const long size = std::ftell(file.get());
  std::rewind(file.get());
  if (size < 0) return Error{path + ": cannot tell its size"};
  if (expected_bytes != 0 && static_cast<std::uint64_t>(size) != expected_bytes) {
    return Error{path + ": truncated or altered index: " + std::to_string(size) +
                 " bytes, scene.json says " + std::to_string(expected_bytes)};
  }
  IndexReader in(file.get(), path, static_cast<std::uint64_t>(size));
  char magic[sizeof scene_pack::kIndexMagic] = {};
  for (char& c : magic) c = static_cast<char>(in.value<std::uint8_t>());
  if (!in.failed() && std::memcmp(magic, scene_pack::kIndexMagic, sizeof magic) != 0)
    in.fail("not a Berann pack index (no BERANNIX magic)");
  in.at("version");
  const auto version = in.value<std::uint32_t>();
  if (!in.failed() && version != scene_pack::kIndexVersion) {
    in.fail("this runtime reads index version " + std::to_string(scene_pack::kIndexVersion) +
            ", the index is version " + std::to_string(version) + " (re-bake it)");
  }
  const std::uint64_t features = read_features(in, options, scene);
  read_tiles(in, scene);
  read_labels(in, features, options.rows, scene);
  if (!in.failed() && in.remaining() != 0) {
    in.at("the end");
    in.fail(std::to_string(in.remaining()) + " bytes after the last section");
  }
  if (in.failed()) return Error{in.error()};
  return ok_status();
}

}  // namespace berann
