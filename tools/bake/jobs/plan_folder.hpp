// What a plan's folder holds besides plan.json (bake_jobs.hpp), and the steps the plan, the
// jobs and the merge share over it: the file names; each job's inputs/job_k/ (its features'
// keys, block cells and sea), written by the plan and read by the job; a job's areas.bin; the
// numbering of a job's features as the plan's (PlanIds); the checks of the inputs and files against
// the plan's checksums. Private to tools/bake/jobs.
#pragma once

#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <istream>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <unordered_map>
#include <utility>
#include <vector>

#include <berann/core/file_io.hpp>
#include <berann/core/json_reader.hpp>
#include <berann/core/result.hpp>
#include "bake/jobs/bake_jobs.hpp"

namespace berann::bake::plan_folder {

inline constexpr const char* kPlanFile = "plan.json";
inline constexpr const char* kJobFile = "job.json";
inline constexpr const char* kAreasFile = "areas.bin";
inline constexpr const char* kTableDir = "table";
// What the plan writes for job k alone (relative to the plan's folder): its keys, block
// cells, sea and OSM extract (osm_extracts.hpp), in inputs/job_k/, so that a job reads and
// checks its region's share of what the plan computed, not the whole input's.
inline constexpr const char* kKeysFile = "keys.bin";
inline constexpr const char* kCellsFile = "cells.bin";
inline constexpr const char* kSeaFile = "sea.bin";
inline constexpr const char* kExtractFile = "extract.osm.pbf";
std::string job_input(std::size_t job, const char* name);  // inputs/job_k/name
inline std::string extract_file(std::size_t job) {
  return job_input(job, kExtractFile);
}

std::string hex(std::uint64_t v);                     // 16 hex digits
Result<std::uint64_t> parse_hex(const JsonValue& v);  // 16 hex digits, else v fails

static_assert(std::endian::native == std::endian::little);

// Little-endian records appended to a byte string, and read back with every count checked
// against the bytes left.
class Bytes {
 public:
  template <typename T>
  void put(T v) {
    static_assert(std::is_arithmetic_v<T>);
    bytes_.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void put_ring(const Ring& r) {
    put(std::uint64_t(r.size()));
    for (const glm::dvec2& q : r) put(q.x), put(q.y);
  }
  void put_polygon(const Polygon& p) {
    put(std::uint64_t(p.holes.size()));
    put_ring(p.outer);
    for (const Ring& h : p.holes) put_ring(h);
  }
  void put_text(std::string_view t) {
    put(std::uint64_t(t.size()));
    bytes_.append(t);
  }
  std::string& str() { return bytes_; }

 private:
  std::string bytes_;
};

class Cursor {
 public:
  Cursor(std::string path, std::istream& in, std::uint64_t size)
      : path_(std::move(path)), in_(in), size_(size) {}
  template <typename T>
  T get() {
    T v{};
    if (take(sizeof v)) in_.read(reinterpret_cast<char*>(&v), sizeof v);
    if (!in_) fail("read error");
    return v;
  }
  // A count of records of at least `each` bytes: refused where the bytes left cannot hold it.
  std::size_t count(std::size_t each, const char* what) {
    const auto n = get<std::uint64_t>();
    if (error_.empty() && n > (size_ - at_) / each)
      fail(std::string(what) + ": " + std::to_string(n) + " cannot fit the bytes left");
    return error_.empty() ? std::size_t(n) : 0;
  }
  // `n` bytes as they are into `out`.
  void bytes(char* out, std::size_t n) {
    if (n > 0 && take(n)) in_.read(out, std::streamsize(n));
    if (!in_) fail("read error");
  }
  std::string text() {
    std::string t(count(1, "text bytes"), '\0');
    bytes(t.data(), t.size());
    return t;
  }
  Ring ring() {
    Ring r(count(16, "ring points"));
    for (glm::dvec2& q : r) q.x = get<double>(), q.y = get<double>();
    return r;
  }
  Polygon polygon() {
    Polygon p;
    p.holes.resize(count(8, "holes"));
    p.outer = ring();
    for (Ring& h : p.holes) h = ring();
    return p;
  }
  bool magic(const char (&m)[8]) {
    char have[8] = {};
    if (take(8)) in_.read(have, 8);
    if (error_.empty() && (!in_ || std::memcmp(have, m, 8) != 0)) fail("not a file of this kind");
    return error_.empty();
  }
  void fail(const std::string& why) {
    if (error_.empty()) error_ = path_ + ": byte " + std::to_string(at_) + ": " + why;
  }
  bool done() const { return at_ == size_; }
  std::uint64_t at() const { return at_; }  // the bytes taken so far
  const std::string& error() const { return error_; }

 private:
  bool take(std::size_t n) {
    if (!error_.empty()) return false;
    if (size_ - at_ < n) {
      fail("the file ends here (cut short)");
      return false;
    }
    at_ += n;
    return true;
  }
  std::string path_;
  std::istream& in_;
  std::uint64_t size_ = 0;
  std::uint64_t at_ = 0;
  std::string error_;
};

// A file read front to back through its Cursor, over its whole size. One that cannot be opened
// or sized fails opened() ("PATH: cannot be read") and its Cursor from the first byte.
class RecordFile {
 public:
  explicit RecordFile(const std::string& path);
  RecordFile(const RecordFile&) = delete;
  RecordFile& operator=(const RecordFile&) = delete;
  Status opened() const;
  Cursor& in() { return in_; }

 private:
  std::string path_;
  std::ifstream file_;
  bool sized_ = false;
  Cursor in_;
};

// What tells a feature from every other, the same in the plan's whole scene and in a job's
// region: everything of its row but the area (which only the job meshing it knows), and the
// bounds and the hash of the geometry it was built from (a building with a part fewer, a
// part the job's halo left out, is another feature).
std::uint64_t feature_key(const BakedScene& scene, std::size_t id);
std::uint64_t feature_key(const FeatureRow& row);  // the same of the row a table gives

// A feature's record in keys.bin (below): its key (u64), id (u32) and bounds (4 x f64).
inline constexpr std::size_t kKeyRecordBytes = 44;
using KeyRecord = std::array<char, kKeyRecordBytes>;
KeyRecord key_record(std::uint64_t key, std::uint32_t id, const Bounds2& bounds);
Bounds2 key_record_bounds(const KeyRecord& record);
// A block cell's record in the plan's cells records (PlanTable's, one file per LoA): its
// outline's bounds (4 x f64), the length of what follows (u64), then its bytes as cells.bin
// holds them (its height, building count and polygon).
std::string block_cell_record(const BlockCell& cell);
// The next of a cells records file's cells, read back (false past its last).
Result<bool> next_block_cell(Cursor& in, BlockCell& cell);

// Each job's keys.bin and cells.bin in inputs/job_k/, cut from records files in the order they
// were written (PlanTable's), appending their checksums to `files`: one pass over each file
// for each `files_at_once` jobs, their files open.
// - keys.bin: from `keys`, every feature's record in id order: the features whose bounds
//   reach into the job's cells, each its record;
// - cells.bin: from `cells` (G1, G2: block_cell_record's), the G1 block cells, then the G2
//   ones, whose outline reaches into its cells, each its height, building count and polygon.
inline constexpr std::size_t kKeyFilesAtOnce = 256;
Status write_job_keys(const BakePlan& plan, const std::string& keys, const std::string& plan_dir,
                      std::vector<BakePlan::Checksum>& files,
                      std::size_t files_at_once = kKeyFilesAtOnce);
Status write_job_cells(const BakePlan& plan, const std::array<std::string, 2>& cells,
                       const std::string& plan_dir, std::vector<BakePlan::Checksum>& files,
                       std::size_t files_at_once = kKeyFilesAtOnce);

// Each job's sea.bin in inputs/job_k/, appending its checksum (of the bytes written) to
// `files`: the sea the whole input's coastlines give (each polygon its index among them, its
// outer ring and holes) reaching its region (cells grown by the halo), so that no job reads a
// coastline.
Status write_job_sea(const BakePlan& plan, const std::vector<Polygon>& sea,
                     const std::string& plan_dir, std::vector<BakePlan::Checksum>& files);
// A job's keys.bin: the plan's ids by key, each key's in the plan's order.
using PlanKeys = std::unordered_map<std::uint64_t, std::vector<std::uint32_t>>;
Result<PlanKeys> read_feature_keys(const std::string& path);
Result<BlockCellSets> read_block_cells(const std::string& path);
Result<std::vector<SeaPolygon>> read_sea(const std::string& path);

// areas.bin: what a job measured, (u32 plan id, f32 area) pairs, by `ids` (PlanIds::of;
// features the plan does not have are left out).
using FeatureAreas = std::vector<std::pair<std::uint32_t, float>>;
Status write_areas(const BakedScene& scene, const std::vector<std::uint32_t>& ids,
                   const std::string& path);
Result<FeatureAreas> read_areas(const std::string& path);

// A job's features numbered as the plan's: the k-th of a key the k-th of the plan's features
// with that key (among those reaching into the job's cells). Found once, from the job's
// feature table, on the first batch (any thread).
class PlanIds {
 public:
  explicit PlanIds(PlanKeys keys) : keys_(std::move(keys)) {}
  // The plan's id of each of `scene`'s features (0: not the plan's).
  const std::vector<std::uint32_t>& of(const BakedScene& scene);
  // Every vertex's feature id in `meshed` (numbered as `table`, the job's feature table) the
  // plan's; a meshed feature the plan does not have (its geometry here is not the whole
  // input's) is an error naming it.
  Status renumber(BakedScene& meshed, const BakedScene& table);

 private:
  PlanKeys keys_;
  std::once_flag once_;
  std::vector<std::uint32_t> ids_;
};

// The inputs and the plan's own files as they are now against the plan's checksums: a
// changed file is an error, `who`'s. A job checks what it reads: its own extract, not the
// others' nor the OSM input it was cut from, nor the city model files its region does not
// reach; the merge every input and no extract.
Status check_inputs(const BakePlan& plan, const std::string& plan_dir, const std::string& who,
                    std::optional<std::size_t> job);
// A bake that meshes nothing: the feature table, labels and budgets alone.
Result<BuiltScene> build_table(BakeInputs in);
// Reads the JSON manifest `path` (plan.json, job.json), whose "format" must be `format`,
// through `read(root, reader)`; a file that is not one, or a value `read` fails, is the
// reader's error naming the file and the field.
template <typename T, typename Read>
Result<T> read_manifest(const std::string& path, const std::string& format, Read&& read) {
  auto text = read_text_file(path);
  if (!text.ok()) return text.error();
  JsonReader reader(path);
  const nlohmann::json doc = reader.parse(*text);
  const JsonValue root = reader.root(doc);
  if (root["format"].string() != format && !reader.failed())
    root["format"].fail("expected \"" + format + "\"");
  T out = read(root, reader);
  if (reader.failed()) return reader.error();
  return out;
}

// A folder removed with everything in it on every way out of the scope holding this.
class RemovedOnExit {
 public:
  explicit RemovedOnExit(std::string dir) : dir_(std::move(dir)) {}
  ~RemovedOnExit();
  RemovedOnExit(const RemovedOnExit&) = delete;
  RemovedOnExit& operator=(const RemovedOnExit&) = delete;

 private:
  std::string dir_;
};

// `text` into `path` through a rename: never a half-written file.
Status write_atomically(const std::string& path, const std::string& text);

}  // namespace berann::bake::plan_folder
