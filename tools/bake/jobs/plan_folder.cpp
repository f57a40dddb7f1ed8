#include "bake/jobs/plan_folder.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <unordered_set>

#include <berann/core/check.hpp>
#include <berann/core/file_io.hpp>
#include "bake/fnv_hash.hpp"

namespace berann::bake::plan_folder {
namespace {

namespace fs = std::filesystem;

constexpr char kKeysMagic[8] = {'B', 'E', 'R', 'A', 'N', 'N', 'J', 'K'};
constexpr char kCellsMagic[8] = {'B', 'E', 'R', 'A', 'N', 'N', 'B', 'C'};
constexpr char kSeaMagic[8] = {'B', 'E', 'R', 'A', 'N', 'N', 'S', 'E'};
// Reads `path`, a file beginning with `magic`, front to back through `body` (holding no more
// of it than `body` keeps), which must take every byte.
template <typename Body>
Status read_records(const std::string& path, const char (&magic)[8], Body&& body) {
  RecordFile file(path);
  if (Status s = file.opened(); !s.ok()) return s;
  Cursor& in = file.in();
  if (in.magic(magic)) body(in);
  if (in.error().empty() && !in.done()) in.fail("bytes after the last record");
  if (!in.error().empty()) return Error{in.error()};
  return ok_status();
}

}  // namespace

namespace {
std::uint64_t size_of(const std::string& path, bool& sized) {
  std::error_code ec;
  const std::uint64_t size = fs::file_size(path, ec);
  sized = !ec;
  return sized ? size : 0;
}
}  // namespace

RecordFile::RecordFile(const std::string& path)
    : path_(path), file_(path, std::ios::binary), in_(path, file_, size_of(path, sized_)) {
  if (!file_ || !sized_) in_.fail("cannot be read");
}

Status RecordFile::opened() const {
  if (!file_.is_open() || !sized_) return Error{path_ + ": cannot be read"};
  return ok_status();
}

RemovedOnExit::~RemovedOnExit() {
  std::error_code ec;
  fs::remove_all(dir_, ec);
}

std::string hex(std::uint64_t v) {
  char text[17];
  std::snprintf(text, sizeof text, "%016" PRIx64, v);
  return text;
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

namespace {

std::uint64_t key_of(const SceneFeature& f, std::string_view kind, std::string_view name,
                     std::string_view source, const Bounds2* bounds, const std::uint64_t* shape) {
  std::uint64_t h = fnv::kOffset;
  fnv::value(h, f.feature_class);
  fnv::text(h, kind);
  fnv::value(h, f.landmark);
  fnv::value(h, f.centroid_enu);
  fnv::value(h, f.height_m);
  fnv::text(h, name);
  fnv::text(h, source);
  if (bounds != nullptr) {
    fnv::value(h, bounds->min);
    fnv::value(h, bounds->max);
  }
  if (shape != nullptr) fnv::value(h, *shape);
  return h;
}

}  // namespace

std::uint64_t feature_key(const BakedScene& scene, std::size_t id) {
  const SceneFeature& f = scene.features[id];
  return key_of(f, scene.text->kind(f.kind_index), scene.text->view(f.name_text),
                scene.source_id(f),
                id < scene.feature_bounds.size() ? &scene.feature_bounds[id] : nullptr,
                id < scene.feature_shapes.size() ? &scene.feature_shapes[id] : nullptr);
}

std::uint64_t feature_key(const FeatureRow& row) {
  return key_of(row.feature, row.kind, row.name, row.source, &row.bounds, &row.shape);
}

KeyRecord key_record(std::uint64_t key, std::uint32_t id, const Bounds2& b) {
  KeyRecord record;
  const double bounds[4] = {b.min.x, b.min.y, b.max.x, b.max.y};
  std::memcpy(record.data(), &key, sizeof key);
  std::memcpy(record.data() + 8, &id, sizeof id);
  std::memcpy(record.data() + 12, bounds, sizeof bounds);
  return record;
}

Bounds2 key_record_bounds(const KeyRecord& record) {
  double bounds[4];
  std::memcpy(bounds, record.data() + 12, sizeof bounds);
  return Bounds2{{bounds[0], bounds[1]}, {bounds[2], bounds[3]}};
}

namespace {

// The jobs whose cells (`regions`: each job's, BakePlan::cells_of, maybe grown by `grow_m`)
// reach `b`: tested among the jobs owning the cells b covers, a cell more round it and the
// grown reach, clamped into the plan's rectangle (a job's region reaches without end across
// the sides its cells lie on), in job order.
std::vector<std::size_t> jobs_reaching(const BakePlan& plan, const std::vector<Region>& regions,
                                       const Bounds2& b, double grow_m) {
  std::vector<std::size_t> out;
  if (b.empty()) return out;
  const double reach = grow_m / plan.tile_m + 1.0;
  const auto cell = [&](double v, int lo, int n) {
    const double c = std::floor(v / plan.tile_m);
    if (!(c > double(lo))) return lo;  // NaN too
    return c >= double(lo + n - 1) ? lo + n - 1 : int(c);
  };
  const int x0 = cell(b.min.x - reach * plan.tile_m, plan.ix0, plan.columns);
  const int x1 = cell(b.max.x + reach * plan.tile_m, plan.ix0, plan.columns);
  const int y0 = cell(b.min.y - reach * plan.tile_m, plan.iy0, plan.rows);
  const int y1 = cell(b.max.y + reach * plan.tile_m, plan.iy0, plan.rows);
  for (int y = y0; y <= y1; ++y)
    for (std::size_t k = plan.job_of(x0, y), last = plan.job_of(x1, y); k <= last; ++k)
      if ((out.empty() || out.back() < k) && regions[k].overlaps(b)) out.push_back(k);
  return out;
}

}  // namespace

std::string job_input(std::size_t job, const char* name) {
  return "inputs/job_" + std::to_string(job) + "/" + name;
}

namespace {

// A records file cut into each job's file: each record's bytes for the jobs' files and the
// bounds that choose the jobs it goes to.
struct JobRecords {
  std::string path;
  std::function<void(Cursor& in, std::string& bytes, Bounds2& bounds)> next;
};

// Each job's `name` in inputs/job_k/: `magic`, then each part's records whose bounds reach the
// job's cells, behind their count (u64), in the part's order; jobs [first, end) at a time,
// each of their files open.
Status write_job_records(const BakePlan& plan, const char* name, const char (&magic)[8],
                         const std::vector<JobRecords>& parts, const std::string& plan_dir,
                         std::vector<BakePlan::Checksum>& files, std::size_t files_at_once) {
  BERANN_CHECK(files_at_once > 0, "a job's file at a time at least");
  const std::size_t jobs = plan.jobs();
  std::vector<Region> cells(jobs);
  for (std::size_t k = 0; k < jobs; ++k) cells[k] = plan.cells_of(k);
  for (std::size_t first = 0; first < jobs; first += files_at_once) {
    const std::size_t end = std::min(jobs, first + files_at_once);
    std::vector<std::ofstream> out(end - first);
    std::vector<std::vector<std::uint64_t>> count(end - first,
                                                  std::vector<std::uint64_t>(parts.size(), 0));
    std::vector<std::vector<std::streamoff>> at(end - first);  // each part's count, where
    const auto fail = [&](std::size_t k, const char* why) {
      return Error{plan_dir + "/" + job_input(k, name) + ": " + why};
    };
    for (std::size_t k = first; k < end; ++k) {
      if (Status s = make_directories(plan_dir + "/" + job_input(k, "")); !s.ok()) return s;
      std::ofstream& o = out[k - first];
      o.open(plan_dir + "/" + job_input(k, name), std::ios::binary | std::ios::trunc);
      o.write(magic, 8);
      if (!o) return fail(k, "cannot be written");
    }
    std::string bytes;
    for (std::size_t p = 0; p < parts.size(); ++p) {
      const std::uint64_t zero = 0;  // the count, once known
      for (std::size_t k = first; k < end; ++k) {
        at[k - first].push_back(out[k - first].tellp());
        out[k - first].write(reinterpret_cast<const char*>(&zero), sizeof zero);
      }
      RecordFile file(parts[p].path);
      if (Status s = file.opened(); !s.ok()) return s;
      Cursor& in = file.in();
      while (!in.done() && in.error().empty()) {
        Bounds2 bounds;
        parts[p].next(in, bytes, bounds);
        if (!in.error().empty()) break;
        for (const std::size_t k : jobs_reaching(plan, cells, bounds, 0.0)) {
          if (k < first || k >= end) continue;
          out[k - first].write(bytes.data(), std::streamsize(bytes.size()));
          ++count[k - first][p];
        }
      }
      if (!in.error().empty()) return Error{in.error()};
    }
    for (std::size_t k = first; k < end; ++k) {
      std::ofstream& o = out[k - first];
      for (std::size_t p = 0; p < parts.size(); ++p) {
        o.seekp(at[k - first][p]);
        o.write(reinterpret_cast<const char*>(&count[k - first][p]), sizeof(std::uint64_t));
      }
      o.close();
      if (!o) return fail(k, "write error");
      auto c = checksum_file(plan_dir + "/" + job_input(k, name));
      if (!c.ok()) return c.error();
      c->path = job_input(k, name);
      files.push_back(*c);
    }
  }
  return ok_status();
}

}  // namespace

std::string block_cell_record(const BlockCell& cell) {
  Bytes out;
  const Bounds2 b = ring_bounds(cell.polygon.outer);
  out.put(b.min.x), out.put(b.min.y), out.put(b.max.x), out.put(b.max.y);
  Bytes body;
  body.put(cell.height_m);
  body.put(std::uint64_t(cell.building_count));
  body.put_polygon(cell.polygon);
  out.put(std::uint64_t(body.str().size()));
  out.str() += body.str();
  return std::move(out.str());
}

namespace {

// A cells record's bounds and the bytes after its length (what cells.bin holds of the cell).
Bounds2 cell_record(Cursor& in, std::string& bytes) {
  Bounds2 b;
  b.min.x = in.get<double>(), b.min.y = in.get<double>();
  b.max.x = in.get<double>(), b.max.y = in.get<double>();
  bytes.resize(in.count(1, "cell bytes"));
  in.bytes(bytes.data(), bytes.size());
  return b;
}

}  // namespace

Result<bool> next_block_cell(Cursor& in, BlockCell& cell) {
  if (in.done()) return false;
  for (int v = 0; v < 4; ++v) in.get<double>();  // the bounds: what the jobs are cut by
  const std::uint64_t bytes = in.count(1, "cell bytes"), from = in.at();
  cell.height_m = in.get<double>();
  cell.building_count = std::size_t(in.get<std::uint64_t>());
  cell.polygon = in.polygon();
  if (in.error().empty() && in.at() - from != bytes) in.fail("a cell not of its length");
  if (!in.error().empty()) return Error{in.error()};
  return true;
}

Status write_job_keys(const BakePlan& plan, const std::string& keys, const std::string& plan_dir,
                      std::vector<BakePlan::Checksum>& files, std::size_t files_at_once) {
  const JobRecords part{keys, [](Cursor& in, std::string& bytes, Bounds2& bounds) {
                          KeyRecord record;
                          in.bytes(record.data(), record.size());
                          bytes.assign(record.data(), record.size());
                          bounds = key_record_bounds(record);
                        }};
  return write_job_records(plan, kKeysFile, kKeysMagic, {part}, plan_dir, files, files_at_once);
}

Status write_job_cells(const BakePlan& plan, const std::array<std::string, 2>& cells,
                       const std::string& plan_dir, std::vector<BakePlan::Checksum>& files,
                       std::size_t files_at_once) {
  std::vector<JobRecords> parts;
  for (const std::string& path : cells)
    parts.push_back({path, [](Cursor& in, std::string& bytes, Bounds2& bounds) {
                       bounds = cell_record(in, bytes);
                     }});
  return write_job_records(plan, kCellsFile, kCellsMagic, parts, plan_dir, files, files_at_once);
}

Status write_job_sea(const BakePlan& plan, const std::vector<Polygon>& sea,
                     const std::string& plan_dir, std::vector<BakePlan::Checksum>& files) {
  const std::size_t jobs = plan.jobs();
  std::vector<Region> regions(jobs);
  for (std::size_t k = 0; k < jobs; ++k) regions[k] = plan.cells_of(k).grown(plan.inputs.halo_m);
  // Each job's polygons, gathered in one sweep over the sea.
  std::vector<std::vector<std::uint32_t>> job_sea(jobs);
  for (std::size_t i = 0; i < sea.size(); ++i)
    for (const std::size_t k :
         jobs_reaching(plan, regions, ring_bounds(sea[i].outer), plan.inputs.halo_m))
      job_sea[k].push_back(static_cast<std::uint32_t>(i));
  for (std::size_t k = 0; k < jobs; ++k) {
    if (Status s = make_directories(plan_dir + "/" + job_input(k, "")); !s.ok()) return s;
    Bytes sea_file;
    sea_file.str().append(kSeaMagic, 8);
    sea_file.put(std::uint64_t(job_sea[k].size()));
    for (const std::uint32_t i : job_sea[k]) {
      sea_file.put(i);
      sea_file.put_polygon(sea[i]);
    }
    BakePlan::Checksum c;  // of the bytes written: not read back
    c.path = job_input(k, kSeaFile);
    c.bytes = sea_file.str().size();
    c.fnv1a64 = fnv::kOffset;
    fnv::bytes(c.fnv1a64, sea_file.str().data(), c.bytes);
    if (Status s = write_binary_file(plan_dir + "/" + c.path, sea_file.str().data(), c.bytes);
        !s.ok())
      return s;
    files.push_back(std::move(c));
  }
  return ok_status();
}

Result<PlanKeys> read_feature_keys(const std::string& path) {
  PlanKeys keys;
  Status read = read_records(path, kKeysMagic, [&](Cursor& in) {
    const std::size_t n = in.count(44, "features");
    for (std::size_t i = 0; i < n && in.error().empty(); ++i) {
      const auto key = in.get<std::uint64_t>();
      const auto id = in.get<std::uint32_t>();
      for (int v = 0; v < 4; ++v) in.get<double>();  // the bounds: what put it in this file
      if (in.error().empty()) keys[key].push_back(id);
    }
  });
  if (!read.ok()) return read.error();
  return keys;
}

Result<BlockCellSets> read_block_cells(const std::string& path) {
  BlockCellSets sets;
  Status read = read_records(path, kCellsMagic, [&](Cursor& in) {
    for (std::vector<BlockCell>* out : {&sets.g1, &sets.g2}) {
      const std::size_t n = in.count(32, "block cells");
      for (std::size_t i = 0; i < n && in.error().empty(); ++i) {
        BlockCell c;
        c.height_m = in.get<double>();
        c.building_count = std::size_t(in.get<std::uint64_t>());
        c.polygon = in.polygon();
        out->push_back(std::move(c));
      }
    }
  });
  if (!read.ok()) return read.error();
  return sets;
}

Result<std::vector<SeaPolygon>> read_sea(const std::string& path) {
  std::vector<SeaPolygon> sea;
  Status read = read_records(path, kSeaMagic, [&](Cursor& in) {
    const std::size_t n = in.count(28, "sea polygons");
    for (std::size_t i = 0; i < n && in.error().empty(); ++i) {
      SeaPolygon p;
      p.index = in.get<std::uint32_t>();
      p.polygon = in.polygon();
      sea.push_back(std::move(p));
    }
  });
  if (!read.ok()) return read.error();
  return sea;
}

Status write_areas(const BakedScene& scene, const std::vector<std::uint32_t>& ids,
                   const std::string& path) {
  Bytes out;
  for (std::size_t i = 1; i < scene.features.size(); ++i) {
    if (scene.features[i].area_m2 == 0.0f || ids[i] == 0) continue;
    out.put(ids[i]);
    out.put(scene.features[i].area_m2);
  }
  return write_binary_file(path, out.str().data(), out.str().size());
}

Result<FeatureAreas> read_areas(const std::string& path) {
  auto bytes = read_binary_file(path);
  if (!bytes.ok()) return bytes.error();
  constexpr std::size_t kRecord = sizeof(std::uint32_t) + sizeof(float);
  if (bytes->size() % kRecord != 0)
    return Error{path + ": " + std::to_string(bytes->size()) +
                 " bytes, not a whole number of (id, area) records"};
  FeatureAreas areas(bytes->size() / kRecord);
  for (std::size_t k = 0; k < areas.size(); ++k) {
    std::memcpy(&areas[k].first, bytes->data() + k * kRecord, sizeof(std::uint32_t));
    std::memcpy(&areas[k].second, bytes->data() + k * kRecord + sizeof(std::uint32_t),
                sizeof(float));
  }
  return areas;
}

const std::vector<std::uint32_t>& PlanIds::of(const BakedScene& scene) {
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

Status PlanIds::renumber(BakedScene& meshed, const BakedScene& table) {
  const std::vector<std::uint32_t>& ids = of(table);
  for (BakedTile& t : meshed.tiles) {
    for (MeshVertex& v : t.mesh.vertices) {
      if (v.feature_id == 0) continue;
      const std::uint32_t id = v.feature_id < ids.size() ? ids[v.feature_id] : 0;
      if (id == 0) {
        const SceneFeature& f =
            table.features[std::min<std::size_t>(v.feature_id, table.features.size() - 1)];
        return Error{"feature " + std::string(table.source_id(f)) + " (" +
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

Status check_inputs(const BakePlan& plan, const std::string& plan_dir, const std::string& who,
                    std::optional<std::size_t> job) {
  // A job reads its own inputs/job_k/ and no table; the merge the table and no job's inputs.
  const std::string own = job ? job_input(*job, "") : std::string();
  for (const BakePlan::Checksum& f : plan.files) {
    const bool job_file = f.path.starts_with("inputs/");
    if (job ? !f.path.starts_with(own) : job_file) continue;
    auto now = checksum_file(plan_dir + "/" + f.path);
    if (!now.ok()) return Error{who + ": " + now.error().message};
    if (now->bytes != f.bytes || now->fnv1a64 != f.fnv1a64)
      return Error{who + ": " + now->path + " is not the file the plan wrote (" +
                   std::to_string(now->bytes) + " bytes, planned " + std::to_string(f.bytes) +
                   "): plan the bake again"};
  }
  // The city model files a job does not read: their extent misses its region.
  std::unordered_set<std::string> unread;
  if (job && plan.terms.city_model_extents.size() == plan.inputs.city_model_paths.size()) {
    const Region region = plan.cells_of(*job).grown(plan.inputs.halo_m);
    for (std::size_t i = 0; i < plan.inputs.city_model_paths.size(); ++i)
      if (!region.overlaps(plan.terms.city_model_extents[i]))
        unread.insert(plan.inputs.city_model_paths[i]);
  }
  for (const BakePlan::Checksum& c : plan.checksums) {
    if (job && plan.extracts && c.path == plan.inputs.osm_path) continue;
    if (unread.contains(c.path)) continue;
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

}  // namespace berann::bake::plan_folder
