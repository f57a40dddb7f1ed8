#include "bake/jobs/bake_jobs.hpp"

#include <algorithm>
#include <bit>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <tuple>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include <berann/core/file_io.hpp>
#include <berann/core/json_reader.hpp>
#include <berann/scene/scene_pack.hpp>
#include <berann/scene/scene_pack_format.hpp>
#include "bake/cells/cell_batches.hpp"
#include "bake/fnv_hash.hpp"

namespace berann::bake {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr const char* kPlanFile = "plan.json";
constexpr const char* kJobFile = "job.json";
constexpr const char* kAreasFile = "areas.bin";
constexpr const char* kTableDir = "table";
constexpr const char* kKeysFile = "features.keys";
constexpr const char* kCellsFile = "cells.bin";
constexpr char kKeysMagic[8] = {'B', 'E', 'R', 'A', 'N', 'N', 'F', 'K'};
constexpr char kCellsMagic[8] = {'B', 'E', 'R', 'A', 'N', 'N', 'B', 'C'};

std::string hex(std::uint64_t v) {
  char text[17];
  std::snprintf(text, sizeof text, "%016" PRIx64, v);
  return text;
}

// What tells a feature from every other, the same in the plan's whole scene and in a job's
// region: everything of its row but the area (which only the job meshing it knows), and the
// bounds and the hash of the geometry it was built from (a building with a part fewer, a
// part the job's halo left out, is another feature).
std::uint64_t feature_key(const BakedScene& scene, std::size_t id) {
  const SceneFeature& f = scene.features[id];
  std::uint64_t h = fnv::kOffset;
  fnv::value(h, f.feature_class);
  fnv::text(h, scene.text->kind(f.kind_index));
  fnv::value(h, f.landmark);
  fnv::value(h, f.centroid_enu);
  fnv::value(h, f.height_m);
  fnv::text(h, scene.text->view(f.name_text));
  fnv::text(h, scene.source_id(f));
  if (id < scene.feature_bounds.size()) {
    fnv::value(h, scene.feature_bounds[id].min);
    fnv::value(h, scene.feature_bounds[id].max);
  }
  if (id < scene.feature_shapes.size()) fnv::value(h, scene.feature_shapes[id]);
  return h;
}

std::uint64_t feature_checksum(const BakedScene& scene) {
  std::uint64_t h = fnv::kOffset;
  for (std::size_t i = 1; i < scene.features.size(); ++i) fnv::value(h, feature_key(scene, i));
  fnv::value(h, scene.labels.size());
  return h;
}

json bounds_json(const Bounds2& b) {
  return json::array({b.min.x, b.min.y, b.max.x, b.max.y});
}
Bounds2 bounds_from(const JsonValue& v) {
  const std::array<double, 4> n = v.numbers<4>();
  return Bounds2{{n[0], n[1]}, {n[2], n[3]}};
}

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
  Ring ring() {
    Ring r(count(16, "ring points"));
    for (glm::dvec2& q : r) q.x = get<double>(), q.y = get<double>();
    return r;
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

// Reads `path`, a file beginning with `magic`, front to back through `body` (holding no more
// of it than `body` keeps), which must take every byte.
template <typename Body>
Status read_records(const std::string& path, const char (&magic)[8], Body&& body) {
  std::ifstream file(path, std::ios::binary);
  std::error_code ec;
  const std::uint64_t size = fs::file_size(path, ec);
  if (!file || ec) return Error{path + ": cannot be read"};
  Cursor in(path, file, size);
  if (in.magic(magic)) body(in);
  if (in.error().empty() && !in.done()) in.fail("bytes after the last record");
  if (!in.error().empty()) return Error{in.error()};
  return ok_status();
}

// features.keys: per feature (ids 1..n) its key and its bounds.
Status write_feature_keys(const BakedScene& scene, const std::string& path) {
  Bytes out;
  out.str().append(kKeysMagic, 8);
  out.put(std::uint64_t(scene.features.size() - 1));
  for (std::size_t i = 1; i < scene.features.size(); ++i) {
    const Bounds2& b = scene.feature_bounds[i];
    out.put(feature_key(scene, i));
    for (double v : {b.min.x, b.min.y, b.max.x, b.max.y}) out.put(v);
  }
  return write_binary_file(path, out.str().data(), out.str().size());
}

// The plan's ids by key of the features whose bounds reach into `cells`, each key's in the
// plan's order.
using PlanKeys = std::unordered_map<std::uint64_t, std::vector<std::uint32_t>>;
Result<PlanKeys> read_feature_keys(const std::string& path, const Region& cells) {
  PlanKeys keys;
  Status read = read_records(path, kKeysMagic, [&](Cursor& in) {
    const std::size_t n = in.count(40, "features");
    for (std::size_t id = 1; id <= n && in.error().empty(); ++id) {
      const auto key = in.get<std::uint64_t>();
      Bounds2 b;
      b.min.x = in.get<double>(), b.min.y = in.get<double>();
      b.max.x = in.get<double>(), b.max.y = in.get<double>();
      if (cells.overlaps(b)) keys[key].push_back(static_cast<std::uint32_t>(id));
    }
  });
  if (!read.ok()) return read.error();
  return keys;
}

// cells.bin: the G1 block cells, then the G2 ones, each its height, building count and polygon.
Status write_block_cells(const BlockCellSets& sets, const std::string& path) {
  Bytes out;
  out.str().append(kCellsMagic, 8);
  for (const std::vector<BlockCell>* cells : {&sets.g1, &sets.g2}) {
    out.put(std::uint64_t(cells->size()));
    for (const BlockCell& c : *cells) {
      out.put(c.height_m);
      out.put(std::uint64_t(c.building_count));
      out.put(std::uint64_t(c.polygon.holes.size()));
      out.put_ring(c.polygon.outer);
      for (const Ring& h : c.polygon.holes) out.put_ring(h);
    }
  }
  return write_binary_file(path, out.str().data(), out.str().size());
}

// The block cells reaching into `cells`, in the plan's order.
Result<BlockCellSets> read_block_cells(const std::string& path, const Region& cells) {
  BlockCellSets sets;
  Status read = read_records(path, kCellsMagic, [&](Cursor& in) {
    for (std::vector<BlockCell>* out : {&sets.g1, &sets.g2}) {
      const std::size_t n = in.count(32, "block cells");
      for (std::size_t i = 0; i < n && in.error().empty(); ++i) {
        BlockCell c;
        c.height_m = in.get<double>();
        c.building_count = std::size_t(in.get<std::uint64_t>());
        c.polygon.holes.resize(in.count(8, "holes"));
        c.polygon.outer = in.ring();
        for (Ring& h : c.polygon.holes) h = in.ring();
        if (cells.overlaps(ring_bounds(c.polygon.outer))) out->push_back(std::move(c));
      }
    }
  });
  if (!read.ok()) return read.error();
  return sets;
}

// A job's features numbered as the plan's: the k-th of a key the k-th of the plan's features
// with that key (among those reaching into the job's cells). Found once, on the first batch.
class PlanIds {
 public:
  explicit PlanIds(PlanKeys keys) : keys_(std::move(keys)) {}

  const std::vector<std::uint32_t>& of(const BakedScene& scene) {
    std::call_once(once_, [&] {
      ids_.assign(scene.features.size(), 0);
      std::unordered_map<std::uint64_t, std::size_t> taken;
      for (std::size_t i = 1; i < scene.features.size(); ++i) {
        const std::uint64_t key = feature_key(scene, i);
        const auto it = keys_.find(key);
        if (it == keys_.end()) continue;
        std::size_t& k = taken[key];
        if (k < it->second.size()) ids_[i] = it->second[k++];
      }
      keys_.clear();
    });
    return ids_;
  }

  // Every vertex's feature id the plan's; a meshed feature the plan does not have (its
  // geometry here is not the whole input's) is an error naming it.
  Status renumber(BakedScene& scene) {
    const std::vector<std::uint32_t>& ids = of(scene);
    for (BakedTile& t : scene.tiles) {
      for (MeshVertex& v : t.mesh.vertices) {
        if (v.feature_id == 0) continue;
        const std::uint32_t id = v.feature_id < ids.size() ? ids[v.feature_id] : 0;
        if (id == 0) {
          const SceneFeature& f =
              scene.features[std::min<std::size_t>(v.feature_id, scene.features.size() - 1)];
          return Error{"feature " + std::string(scene.source_id(f)) + " (" +
                       std::string(feature_class_name(f.feature_class)) + ", meshed in tile " +
                       t.layer + " " + std::to_string(t.ix) + "," + std::to_string(t.iy) +
                       ") is not the plan's: its geometry in the job's region differs from the "
                       "whole input's (a building reaching farther than the halo from its "
                       "parts?); plan again with a larger --halo-m"};
        }
        v.feature_id = id;
      }
    }
    return ok_status();
  }

 private:
  PlanKeys keys_;
  std::once_flag once_;
  std::vector<std::uint32_t> ids_;
};

std::string absolute(const std::string& path) {
  return path.empty() ? path : fs::absolute(path).lexically_normal().string();
}

// The preset files a bake reads, as absolute paths.
std::vector<std::string> resolved_presets(const BakeInputs& in) {
  std::vector<std::string> presets = preset_paths_of(in);
  for (std::string& p : presets) p = absolute(p);
  return presets;
}

// Every file the bake reads, as the plan records them.
std::vector<std::string> input_files(const BakeInputs& in) {
  std::vector<std::string> files;
  for (const std::string* p : {&in.osm_path, &in.dem_path, &in.route_path})
    if (!p->empty()) files.push_back(*p);
  files.insert(files.end(), in.city_model_paths.begin(), in.city_model_paths.end());
  files.insert(files.end(), in.preset_paths.begin(), in.preset_paths.end());
  return files;
}

json inputs_json(const BakeInputs& in) {
  return {{"osm", in.osm_path},
          {"dem", in.dem_path},
          {"route", in.route_path},
          {"corridor_m", in.corridor_m},
          {"halo_m", in.halo_m},
          {"extent_m", in.extent_m},
          {"citymodels", in.city_model_paths},
          {"citymodel_crs", in.city_model_crs},
          {"citymodel_axis_order", in.city_model_axis_order},
          {"presets", in.preset_paths},
          {"tolerance_m", in.tolerance_m},
          {"no_tessellation", in.no_tessellation},
          {"tile_m", in.tile_size_m},
          {"no_loa", in.no_loa},
          {"no_far_base", in.no_far_base},
          {"no_labels", in.no_labels}};
}

std::vector<std::string> strings(const JsonValue& v) {
  std::vector<std::string> out;
  for (std::size_t i = 0, n = v.array(); i < n; ++i) out.push_back(v[i].string());
  return out;
}

BakeInputs inputs_from(const JsonValue& v) {
  BakeInputs in;
  in.osm_path = v["osm"].string();
  in.dem_path = v["dem"].string();
  in.route_path = v["route"].string();
  in.corridor_m = v["corridor_m"].number(0.0);
  in.halo_m = v["halo_m"].number(kMinImportHaloM, 1e6);
  in.extent_m = v["extent_m"].number(0.0);
  in.city_model_paths = strings(v["citymodels"]);
  in.city_model_crs = v["citymodel_crs"].string();
  in.city_model_axis_order = v["citymodel_axis_order"].string();
  in.preset_paths = strings(v["presets"]);
  in.tolerance_m = v["tolerance_m"].number(0.0);
  in.no_tessellation = v["no_tessellation"].boolean();
  in.tile_size_m = v["tile_m"].number(1.0, 1e6);
  in.no_loa = v["no_loa"].boolean();
  in.no_far_base = v["no_far_base"].boolean();
  in.no_labels = v["no_labels"].boolean();
  return in;
}

Result<std::uint64_t> parse_hex(const JsonValue& v) {
  const std::string text = v.string();
  if (v.failed()) return Error{"not read"};
  char* end = nullptr;
  const std::uint64_t value = std::strtoull(text.c_str(), &end, 16);
  if (text.size() != 16 || end != text.c_str() + text.size()) {
    v.fail("expected 16 hex digits");
    return Error{"not read"};
  }
  return value;
}

// The inputs and the plan's own files as they are now against the plan's checksums: a
// changed file is an error.
Status check_inputs(const BakePlan& plan, const std::string& plan_dir, const std::string& who) {
  for (const BakePlan::Checksum& f : plan.files) {
    auto now = checksum_file(plan_dir + "/" + f.path);
    if (!now.ok()) return Error{who + ": " + now.error().message};
    if (now->bytes != f.bytes || now->fnv1a64 != f.fnv1a64)
      return Error{who + ": " + now->path + " is not the file the plan wrote (" +
                   std::to_string(now->bytes) + " bytes, planned " + std::to_string(f.bytes) +
                   "): plan the bake again"};
  }
  for (const BakePlan::Checksum& c : plan.checksums) {
    auto now = checksum_file(c.path);
    if (!now.ok()) return Error{who + ": " + now.error().message};
    if (now->bytes != c.bytes || now->fnv1a64 != c.fnv1a64)
      return Error{who + ": " + c.path + " changed since the plan (" + std::to_string(now->bytes) +
                   " bytes, checksum " + hex(now->fnv1a64) + "; planned " +
                   std::to_string(c.bytes) + " bytes, " + hex(c.fnv1a64) +
                   "): plan the bake again"};
  }
  return ok_status();
}

// A bake that meshes nothing: the feature table, labels and budgets alone.
Result<BuiltScene> build_table(BakeInputs in) {
  in.owns = [](int, int) { return false; };
  in.memory_budget_mb = 0.0;  // nothing to mesh, in batches or at once
  in.batch_weight = 0.0;
  return build_baked_scene(in);
}

Status write_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  if (Status s = write_text_file(tmp, text); !s.ok()) return s;
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) return Error{path + ": " + ec.message()};
  return ok_status();
}

struct JobTile {
  SceneTile entry;
  int ix = 0, iy = 0;
  std::size_t raw_bytes = 0;
};

struct JobManifest {
  std::size_t job = 0;
  std::uint64_t plan_checksum = 0;
  std::vector<JobTile> tiles;
};

Result<JobManifest> read_job(const std::string& path) {
  auto text = read_text_file(path);
  if (!text.ok()) return text.error();
  JsonReader reader(path);
  const json doc = reader.parse(*text);
  const JsonValue root = reader.root(doc);
  JobManifest m;
  if (root["format"].string() != "berann-bake-job" && !reader.failed())
    root["format"].fail("expected \"berann-bake-job\"");
  m.job = root["job"].integer<std::size_t>();
  auto plan = parse_hex(root["plan_checksum"]);
  const JsonValue tiles = root["tiles"];
  for (std::size_t i = 0, n = tiles.array(); i < n && !reader.failed(); ++i) {
    const JsonValue t = tiles[i];
    JobTile& j = m.tiles.emplace_back();
    j.entry.file = t["file"].string();
    j.entry.layer = t["layer"].string();
    j.ix = t["ix"].integer<int>();
    j.iy = t["iy"].integer<int>();
    j.entry.mesh.origin_enu = t["origin_enu"].vec3();
    j.entry.bounds_enu = {t["min"].vec3(), t["max"].vec3()};
    j.entry.position_bits = t["position_bits"].integer<int>(1, 32);
    j.entry.position_error_m = t["position_error_m"].number(0.0);
    j.entry.bytes = t["bytes"].integer<std::size_t>();
    j.entry.vertices = t["vertices"].integer<std::size_t>();
    j.entry.triangles = t["triangles"].integer<std::size_t>();
    j.raw_bytes = t["raw_bytes"].integer<std::size_t>();
    if (j.entry.file.find("..") != std::string::npos || j.entry.file.starts_with("/"))
      t["file"].fail("a tile file inside the job folder");
  }
  if (reader.failed()) return reader.error();
  m.plan_checksum = *plan;
  return m;
}

}  // namespace

std::string job_dir(const std::string& plan_dir, std::size_t job) {
  return plan_dir + "/job_" + std::to_string(job);
}

std::size_t BakePlan::job_of(int ix, int iy) const {
  CellGrid grid;
  grid.ix0 = ix0, grid.iy0 = iy0, grid.columns = columns, grid.rows = rows;
  const std::size_t cell = grid.index_of(ix, iy);
  const auto it = std::upper_bound(starts.begin(), starts.end(), cell);
  return std::size_t(it - starts.begin()) - 1;
}

Region BakePlan::cells_of(std::size_t job) const {
  const std::size_t total = std::size_t(columns) * std::size_t(rows);
  const std::size_t first = starts[job], end = job + 1 < jobs() ? starts[job + 1] : total;
  Region region;
  const std::size_t c = std::size_t(columns), r = std::size_t(rows);
  // Cells [c0, c1] of rows [r0, r1].
  const auto add = [&](std::size_t c0, std::size_t c1, std::size_t r0, std::size_t r1) {
    constexpr double kEndless = 1e300;
    Bounds2 b;
    b.min.x = c0 == 0 ? -kEndless : double(ix0 + int(c0)) * tile_m;
    b.max.x = c1 + 1 == c ? kEndless : double(ix0 + int(c1) + 1) * tile_m;
    b.min.y = r0 == 0 ? -kEndless : double(iy0 + int(r0)) * tile_m;
    b.max.y = r1 + 1 == r ? kEndless : double(iy0 + int(r1) + 1) * tile_m;
    region.parts.push_back(b);
  };
  if (first >= end) return region;
  const std::size_t r0 = first / c, r1 = (end - 1) / c;
  if (r0 == r1) {
    add(first % c, (end - 1) % c, r0, r0);
    return region;
  }
  add(first % c, c - 1, r0, r0);
  if (r1 > r0 + 1) add(0, c - 1, r0 + 1, r1 - 1);
  add(0, (end - 1) % c, r1, r1);
  return region;
}

Result<BakePlan::Checksum> checksum_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return Error{path + ": cannot be read"};
  BakePlan::Checksum c;
  c.path = path;
  c.fnv1a64 = fnv::kOffset;
  std::vector<char> buffer(1 << 20);
  while (f) {
    f.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    const auto n = static_cast<std::size_t>(f.gcount());
    fnv::bytes(c.fnv1a64, buffer.data(), n);
    c.bytes += n;
  }
  if (f.bad()) return Error{path + ": read error"};
  return c;
}

Status write_plan(const BakePlan& plan, const std::string& plan_dir);

Result<BakePlan> plan_bake(const BakeInputs& in_raw, std::size_t jobs,
                           const std::string& plan_dir) {
  if (jobs < 1 || jobs > 100000) return Error{"plan: --jobs must be 1..100000"};
  BakePlan plan;
  BakeInputs& in = plan.inputs;
  in = in_raw;
  for (std::string* p : {&in.osm_path, &in.dem_path, &in.route_path}) *p = absolute(*p);
  for (std::string& p : in.city_model_paths) p = absolute(p);
  in.preset_paths = resolved_presets(in);
  in.out_dir.clear();
  in.owns = nullptr;
  for (const std::string& file : input_files(in)) {
    auto c = checksum_file(file);
    if (!c.ok()) return Error{"plan: " + c.error().message};
    plan.checksums.push_back(*c);
  }
  auto built = build_table(in);
  if (!built.ok()) return built.error();
  const BakedScene& scene = built->scene;
  plan.tile_m = in.tile_size_m;
  plan.features = scene.features.size() - 1;
  plan.feature_checksum = feature_checksum(scene);
  plan.terms = built->terms;
  plan.far_base = built->result.far_base;
  const CellGrid grid = weigh_cells(scene, plan.tile_m);
  plan.ix0 = grid.ix0, plan.iy0 = grid.iy0, plan.columns = grid.columns, plan.rows = grid.rows;
  const std::vector<double>& prefix = grid.prefix;
  // Job k starts at the first cell whose weight before it reaches k / jobs of the total;
  // never before the previous job's start (a job may be empty where cells are few).
  plan.starts.assign(jobs, 0);
  for (std::size_t k = 1; k < jobs; ++k) {
    const double target = prefix.back() * double(k) / double(jobs);
    const auto it = std::lower_bound(prefix.begin(), prefix.end() - 1, target);
    plan.starts[k] = std::max(plan.starts[k - 1], std::size_t(it - prefix.begin()));
  }
  // What the jobs and the merge take from the whole input, then plan.json.
  if (Status s = make_directories(plan_dir); !s.ok()) return s.error();
  std::error_code ec;
  fs::remove(plan_dir + "/" + kPlanFile, ec);  // a folder planned again is no plan until done
  auto table = write_pack_index(scene, PackTiles{}, built->result.origin, GlyphAtlas{},
                                plan_dir + "/" + kTableDir, built->pack_options);
  if (!table.ok()) return Error{"plan: " + table.error().message};
  if (Status s = write_feature_keys(scene, plan_dir + "/" + kKeysFile); !s.ok())
    return Error{"plan: " + s.error().message};
  if (Status s = write_block_cells(built->block_cells, plan_dir + "/" + kCellsFile); !s.ok())
    return Error{"plan: " + s.error().message};
  for (const std::string& name : {std::string(kTableDir) + "/" + scene_pack::kSceneFile,
                                  std::string(kTableDir) + "/" + scene_pack::kIndexFile,
                                  std::string(kKeysFile), std::string(kCellsFile)}) {
    auto c = checksum_file(plan_dir + "/" + name);
    if (!c.ok()) return Error{"plan: " + c.error().message};
    c->path = name;
    plan.files.push_back(*c);
  }
  if (Status s = write_plan(plan, plan_dir); !s.ok()) return s.error();
  return plan;
}

Status write_plan(const BakePlan& plan, const std::string& plan_dir) {
  const auto list = [](const std::vector<BakePlan::Checksum>& files) {
    json out = json::array();
    for (const auto& c : files)
      out.push_back({{"path", c.path}, {"bytes", c.bytes}, {"fnv1a64", hex(c.fnv1a64)}});
    return out;
  };
  json jobs = json::array();
  for (std::size_t k = 0; k < plan.jobs(); ++k) {
    const std::size_t end =
        k + 1 < plan.jobs() ? plan.starts[k + 1] : std::size_t(plan.columns) * plan.rows;
    jobs.push_back({{"first_cell", plan.starts[k]}, {"end_cell", end}});
  }
  const json doc{{"format", "berann-bake-plan"},
                 {"version", 2},
                 {"jobs", plan.jobs()},
                 {"inputs", inputs_json(plan.inputs)},
                 {"checksums", list(plan.checksums)},
                 {"files", list(plan.files)},
                 {"terms",
                  {{"osm_bounds", bounds_json(plan.terms.osm_bounds)},
                   {"model_bounds", bounds_json(plan.terms.model_bounds)},
                   {"flat_z_m", plan.terms.flat.z_m},
                   {"flat_extent", bounds_json(plan.terms.flat.extent)}}},
                 {"far_base",
                  {{"drawn_from_m", plan.far_base.drawn_from_m},
                   {"terrain_spacing_m", plan.far_base.terrain_spacing_m},
                   {"skirt_m", plan.far_base.skirt_m}}},
                 {"cells",
                  {{"tile_m", plan.tile_m},
                   {"ix0", plan.ix0},
                   {"iy0", plan.iy0},
                   {"columns", plan.columns},
                   {"rows", plan.rows}}},
                 {"job_cells", jobs},
                 {"features", plan.features},
                 {"feature_checksum", hex(plan.feature_checksum)}};
  return write_atomically(plan_dir + "/" + kPlanFile, doc.dump(2) + "\n");
}

Result<BakePlan> read_plan(const std::string& plan_dir) {
  const std::string path = plan_dir + "/" + kPlanFile;
  auto text = read_text_file(path);
  if (!text.ok()) return text.error();
  JsonReader reader(path);
  const json doc = reader.parse(*text);
  const JsonValue root = reader.root(doc);
  BakePlan plan;
  if (root["format"].string() != "berann-bake-plan" && !reader.failed())
    root["format"].fail("expected \"berann-bake-plan\"");
  if (root["version"].integer<int>() != 2 && !reader.failed())
    root["version"].fail("this berann-bake reads plan version 2 (plan the bake again)");
  const std::size_t jobs = root["jobs"].integer<std::size_t>(1, 100000);
  plan.inputs = inputs_from(root["inputs"]);
  const auto list = [&](const JsonValue& files, std::vector<BakePlan::Checksum>& out) {
    for (std::size_t i = 0, n = files.array(); i < n && !reader.failed(); ++i) {
      BakePlan::Checksum& c = out.emplace_back();
      c.path = files[i]["path"].string();
      c.bytes = files[i]["bytes"].integer<std::uint64_t>();
      if (auto h = parse_hex(files[i]["fnv1a64"]); h.ok()) c.fnv1a64 = *h;
    }
  };
  list(root["checksums"], plan.checksums);
  list(root["files"], plan.files);
  for (const BakePlan::Checksum& f : plan.files)
    if (f.path.find("..") != std::string::npos || f.path.starts_with("/"))
      root["files"].fail("a file inside the plan's folder");
  const JsonValue terms = root["terms"];
  plan.terms.osm_bounds = bounds_from(terms["osm_bounds"]);
  plan.terms.model_bounds = bounds_from(terms["model_bounds"]);
  plan.terms.flat.z_m = terms["flat_z_m"].number();
  plan.terms.flat.extent = bounds_from(terms["flat_extent"]);
  const JsonValue far = root["far_base"];
  plan.far_base = {far["drawn_from_m"].number(0.0), far["terrain_spacing_m"].number(0.0),
                   far["skirt_m"].number(0.0)};
  const JsonValue cells = root["cells"];
  plan.tile_m = cells["tile_m"].number(1.0, 1e6);
  plan.ix0 = cells["ix0"].integer<int>();
  plan.iy0 = cells["iy0"].integer<int>();
  plan.columns = cells["columns"].integer<int>(1, 1 << 20);
  plan.rows = cells["rows"].integer<int>(1, 1 << 20);
  const JsonValue ranges = root["job_cells"];
  const std::size_t n = ranges.array(jobs);
  const std::size_t total = std::size_t(plan.columns) * std::size_t(plan.rows);
  std::size_t expected = 0;
  for (std::size_t k = 0; k < n && !reader.failed(); ++k) {
    const std::size_t first = ranges[k]["first_cell"].integer<std::size_t>();
    const std::size_t end = ranges[k]["end_cell"].integer<std::size_t>();
    if (first != expected || end < first || end > total)
      ranges[k].fail("the jobs' cells must follow each other from 0 to columns x rows");
    plan.starts.push_back(first);
    expected = end;
  }
  if (!reader.failed() && expected != total)
    ranges.fail("the jobs' cells must cover columns x rows");
  plan.features = root["features"].integer<std::size_t>();
  if (auto h = parse_hex(root["feature_checksum"]); h.ok()) plan.feature_checksum = *h;
  if (reader.failed()) return reader.error();
  plan.inputs.tile_size_m = plan.tile_m;
  return plan;
}

Result<JobSummary> run_bake_job(const std::string& plan_dir, std::size_t job, const JobRun& run) {
  auto plan = read_plan(plan_dir);
  if (!plan.ok()) return plan.error();
  const std::string who = "job " + std::to_string(job);
  if (job >= plan->jobs())
    return Error{who + ": the plan has " + std::to_string(plan->jobs()) + " jobs (0.." +
                 std::to_string(plan->jobs() - 1) + ")"};
  if (Status s = check_inputs(*plan, plan_dir, who); !s.ok()) return s.error();
  auto plan_text = checksum_file(plan_dir + "/" + kPlanFile);
  if (!plan_text.ok()) return plan_text.error();
  const std::string dir = job_dir(plan_dir, job);
  std::error_code ec;
  fs::remove_all(dir, ec);  // a job run again starts clean
  if (ec) return Error{dir + ": " + ec.message()};
  const BakePlan& p = *plan;
  // The job's region: its cells, and the halo its import reaches beyond them.
  const Region cells = p.cells_of(job);
  const Region region = cells.grown(p.inputs.halo_m);
  auto block_cells = read_block_cells(plan_dir + "/" + kCellsFile, cells);
  if (!block_cells.ok()) return Error{who + ": " + block_cells.error().message};
  auto keys = read_feature_keys(plan_dir + "/" + kKeysFile, cells);
  if (!keys.ok()) return Error{who + ": " + keys.error().message};
  PlanIds ids(std::move(keys).value());
  BakeInputs in = p.inputs;
  in.out_dir = dir;
  in.threads = run.threads;
  in.memory_budget_mb = run.memory_budget_mb;
  in.batch_weight = run.batch_weight;
  in.osm = run.osm;
  in.owns = [&p, job](int ix, int iy) { return p.job_of(ix, iy) == job; };
  in.region = region;
  in.terms = p.terms;
  in.block_cells = &*block_cells;
  in.renumber = [&ids](BakedScene& scene) { return ids.renumber(scene); };
  auto built = build_baked_scene(in);
  if (!built.ok()) return Error{who + ": " + built.error().message};
  BakedScene& scene = built->scene;
  // Meshed in batches within the budget (written already, renumbered), else at once.
  if (!built->written) {
    if (Status s = ids.renumber(scene); !s.ok()) return Error{who + ": " + s.error().message};
  }
  auto tiles = built->written ? Result<PackTiles>(std::move(*built->written))
                              : write_scene_tiles(scene, dir, built->pack_options);
  if (!tiles.ok()) return Error{who + ": " + tiles.error().message};
  // The areas it measured, by the plan's ids.
  const std::vector<std::uint32_t>& plan_ids = ids.of(scene);
  Bytes areas;
  for (std::size_t i = 1; i < scene.features.size(); ++i) {
    if (scene.features[i].area_m2 == 0.0f || plan_ids[i] == 0) continue;
    areas.put(plan_ids[i]);
    areas.put(scene.features[i].area_m2);
  }
  static_assert(std::endian::native == std::endian::little);
  if (Status s = write_binary_file(dir + "/" + kAreasFile, areas.str().data(), areas.str().size());
      !s.ok())
    return s.error();
  json list = json::array();
  JobSummary summary;
  summary.features = scene.features.size() - 1;
  for (std::size_t i = 0; i < tiles->entries.size(); ++i) {
    const SceneTile& e = tiles->entries[i];
    const auto [ix, iy] = tiles->cells[i];
    const glm::dvec3 o = e.mesh.origin_enu, lo = e.bounds_enu.min, hi = e.bounds_enu.max;
    list.push_back(
        {{"file", e.file},
         {"layer", e.layer},
         {"ix", ix},
         {"iy", iy},
         {"origin_enu", {o.x, o.y, o.z}},
         {"min", {lo.x, lo.y, lo.z}},
         {"max", {hi.x, hi.y, hi.z}},
         {"position_bits", e.position_bits},
         {"position_error_m", e.position_error_m},
         {"bytes", e.bytes},
         {"vertices", e.vertices},
         {"triangles", e.triangles},
         {"raw_bytes", e.vertices * sizeof(MeshVertex) + e.triangles * 3 * sizeof(std::uint32_t)}});
    ++summary.tiles;
    summary.triangles += e.triangles;
    summary.bytes += e.bytes;
  }
  const json doc{{"format", "berann-bake-job"},
                 {"job", job},
                 {"plan_checksum", hex(plan_text->fnv1a64)},
                 {"region_features", summary.features},
                 {"tiles", list}};
  if (Status s = write_atomically(dir + "/" + kJobFile, doc.dump(1) + "\n"); !s.ok())
    return s.error();
  return summary;
}

Result<MergeSummary> merge_bake_jobs(const std::string& plan_dir, const std::string& out_dir,
                                     bool allow_missing) {
  auto plan = read_plan(plan_dir);
  if (!plan.ok()) return plan.error();
  if (Status s = check_inputs(*plan, plan_dir, "merge"); !s.ok()) return s.error();
  auto plan_text = checksum_file(plan_dir + "/" + kPlanFile);
  if (!plan_text.ok()) return plan_text.error();
  MergeSummary summary;
  std::vector<JobManifest> manifests;
  std::vector<std::string> missing;
  for (std::size_t k = 0; k < plan->jobs(); ++k) {
    const std::string path = job_dir(plan_dir, k) + "/" + kJobFile;
    if (!fs::exists(path)) {
      summary.missing_jobs.push_back(k);
      missing.push_back(std::to_string(k));
      continue;
    }
    auto m = read_job(path);
    if (!m.ok()) return Error{"merge: " + m.error().message};
    if (m->job != k)
      return Error{"merge: " + path + " is the manifest of job " + std::to_string(m->job)};
    if (m->plan_checksum != plan_text->fnv1a64)
      return Error{"merge: job " + std::to_string(k) + " was baked for another plan (" + path +
                   ")"};
    manifests.push_back(std::move(m).value());
  }
  if (!missing.empty() && !allow_missing) {
    std::string list;
    for (const std::string& m : missing) list += (list.empty() ? "" : ", ") + m;
    return Error{"merge: job" + std::string(missing.size() > 1 ? "s " : " ") + list + " of " +
                 std::to_string(plan->jobs()) + " did not finish (no " + kJobFile +
                 " in its folder): run " + (missing.size() > 1 ? "them" : "it") +
                 " again, or merge with --allow-missing"};
  }
  // The tiles, each from the one job that wrote it, in the single bake's order.
  std::map<std::tuple<std::string, int, int>, std::pair<const JobTile*, std::size_t>> tiles;
  for (const JobManifest& m : manifests)
    for (const JobTile& t : m.tiles) {
      auto [it, fresh] = tiles.try_emplace({t.entry.layer, t.ix, t.iy}, &t, m.job);
      if (!fresh)
        return Error{"merge: tile " + t.entry.layer + " " + std::to_string(t.ix) + "," +
                     std::to_string(t.iy) + " was written by jobs " +
                     std::to_string(it->second.second) + " and " + std::to_string(m.job)};
    }
  BakeInputs in = plan->inputs;
  in.out_dir = out_dir;
  // The plan's feature table and labels, each feature's area from the job that meshed it
  // (jobs meshing parts of one large area measured the whole of it alike).
  SceneLoadOptions load;
  load.source_ids = true;
  auto table = load_scene_index(plan_dir + "/" + kTableDir, load);
  if (!table.ok()) return Error{"merge: " + table.error().message};
  if (table->features.size() != plan->features + 1)
    return Error{"merge: the plan's table holds " + std::to_string(table->features.size() - 1) +
                 " features, the plan " + std::to_string(plan->features)};
  BakedScene scene;
  scene.features = std::move(table->features);
  scene.source_ids = std::move(table->source_ids);
  scene.text = table->text;
  scene.labels = std::move(table->labels);
  scene.loas = std::move(table->loas);
  scene.far_base = {plan->far_base.drawn_from_m, plan->far_base.terrain_spacing_m,
                    plan->far_base.skirt_m};
  for (SceneFeature& f : scene.features) f.area_m2 = 0.0f;
  for (const JobManifest& m : manifests) {
    const std::string path = job_dir(plan_dir, m.job) + "/" + kAreasFile;
    auto bytes = read_binary_file(path);
    if (!bytes.ok()) return Error{"merge: " + bytes.error().message};
    constexpr std::size_t kRecord = sizeof(std::uint32_t) + sizeof(float);
    if (bytes->size() % kRecord != 0)
      return Error{"merge: " + path + ": " + std::to_string(bytes->size()) +
                   " bytes, not a whole number of (id, area) records"};
    for (std::size_t at = 0; at < bytes->size(); at += kRecord) {
      std::uint32_t id = 0;
      float a = 0.0f;
      std::memcpy(&id, bytes->data() + at, sizeof id);
      std::memcpy(&a, bytes->data() + at + sizeof id, sizeof a);
      if (id == 0 || id >= scene.features.size())
        return Error{"merge: " + path + ": feature " + std::to_string(id) + " is not the plan's"};
      float& have = scene.features[id].area_m2;
      if (have != 0.0f && have != a)
        return Error{"merge: feature " + std::to_string(id) + " has area " + std::to_string(have) +
                     " in one job and " + std::to_string(a) + " in job " + std::to_string(m.job)};
      have = a;
    }
  }
  std::error_code ec;
  fs::remove_all(out_dir + "/tiles", ec);
  if (Status s = make_directories(out_dir + "/tiles"); !s.ok()) return s.error();
  PackTiles merged;
  for (const auto& [key, at] : tiles) {
    const JobTile& t = *at.first;
    const std::string from = job_dir(plan_dir, at.second) + "/" + t.entry.file;
    const std::string to = out_dir + "/" + t.entry.file;
    if (fs::file_size(from, ec) != t.entry.bytes || ec)
      return Error{"merge: " + from + ": not the " + std::to_string(t.entry.bytes) + " bytes job " +
                   std::to_string(at.second) + " wrote"};
    fs::copy_file(from, to, fs::copy_options::overwrite_existing, ec);
    if (ec) return Error{"merge: " + to + ": " + ec.message()};
    merged.entries.push_back(t.entry);
    ++merged.summary.tiles;
    merged.summary.vertices += t.entry.vertices;
    merged.summary.triangles += t.entry.triangles;
    merged.summary.tile_bytes += t.entry.bytes;
    merged.summary.raw_bytes += t.raw_bytes;
  }
  ImportReport report;
  auto atlas = bake_glyphs(in, scene, report);
  if (!atlas.ok()) return Error{"merge: " + atlas.error().message};
  PackOptions pack_options;
  pack_options.tolerance_m = table->tolerance_m;
  auto pack = write_pack_index(scene, merged, table->origin, *atlas, out_dir, pack_options);
  if (!pack.ok()) return Error{"merge: " + pack.error().message};
  summary.tiles = merged.entries.size();
  summary.pack = *pack;
  return summary;
}

}  // namespace berann::bake
