// A tile job (its region imported, meshed, renumbered as the plan's, written as a partial
// pack with its manifest) and the merge of the jobs' partial packs (bake_jobs.hpp); the plan
// itself: bake_plan.cpp; the plan's folder: plan_folder.hpp.
#include "bake/jobs/bake_jobs.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <tuple>

#include <nlohmann/json.hpp>

#include <berann/core/file_io.hpp>
#include <berann/core/json_reader.hpp>
#include <berann/scene/scene_pack.hpp>
#include "bake/cells/cell_batches.hpp"
#include "bake/jobs/plan_folder.hpp"

namespace berann::bake {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using namespace plan_folder;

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
  return read_manifest<JobManifest>(
      path, "berann-bake-job", [](const JsonValue& root, const JsonReader& reader) {
        JobManifest m;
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
        if (plan.ok()) m.plan_checksum = *plan;
        return m;
      });
}

// The jobs' tiles as the merge reads them, none held but its key: each entry into `path` as it
// comes, then sorted by key into the single bake's order (layer, ix, iy), and handed on in it.
class TileRecords {
 public:
  explicit TileRecords(std::string path)
      : path_(std::move(path)), out_(path_, std::ios::binary | std::ios::trunc) {}
  Status add(const JobTile& t, std::size_t job) {
    if (!out_.is_open()) return Error{path_ + ": cannot be written"};
    auto [layer, fresh] = layer_index_.try_emplace(t.entry.layer, layers_.size());
    if (fresh) layers_.push_back(t.entry.layer);
    plan_folder::Bytes b;
    b.put_text(t.entry.file);
    for (int a = 0; a < 3; ++a) b.put(t.entry.mesh.origin_enu[a]);
    for (int a = 0; a < 3; ++a) b.put(t.entry.bounds_enu.min[a]);
    for (int a = 0; a < 3; ++a) b.put(t.entry.bounds_enu.max[a]);
    b.put(std::int32_t(t.entry.position_bits));
    b.put(t.entry.position_error_m);
    for (const std::size_t v : {t.entry.bytes, t.entry.vertices, t.entry.triangles, t.raw_bytes})
      b.put(std::uint64_t(v));
    keys_.push_back({std::uint32_t(layer->second), t.ix, t.iy, std::uint32_t(job), at_,
                     std::uint32_t(b.str().size())});
    out_.write(b.str().data(), std::streamsize(b.str().size()));
    at_ += b.str().size();
    if (!out_) return Error{path_ + ": write error"};
    return ok_status();
  }
  // Into order; a tile two jobs wrote is an error naming it and them.
  Status sort() {
    out_.close();
    if (!out_) return Error{path_ + ": write error"};
    std::vector<std::uint32_t> rank(layers_.size());  // each layer's place among their names
    std::uint32_t next = 0;
    for (const auto& [name, layer] : layer_index_) rank[layer] = next++;  // the map's: by name
    const auto place = [&](const Key& k) { return std::tuple(rank[k.layer], k.ix, k.iy); };
    std::sort(keys_.begin(), keys_.end(), [&](const Key& a, const Key& b) {
      return std::tuple(place(a), a.job) < std::tuple(place(b), b.job);
    });
    for (std::size_t i = 1; i < keys_.size(); ++i)
      if (place(keys_[i - 1]) == place(keys_[i]))
        return Error{"tile " + layers_[keys_[i].layer] + " " + std::to_string(keys_[i].ix) + "," +
                     std::to_string(keys_[i].iy) + " was written by jobs " +
                     std::to_string(keys_[i - 1].job) + " and " + std::to_string(keys_[i].job)};
    return ok_status();
  }
  // Each tile in order, read back, to `take` with the job that wrote it.
  template <typename Take>
  Status each(Take&& take) {
    std::ifstream in(path_, std::ios::binary);
    if (!in) return Error{path_ + ": cannot be read"};
    for (const Key& k : keys_) {
      in.seekg(std::streamoff(k.at));
      plan_folder::Cursor c(path_, in, k.bytes);
      JobTile t;
      t.entry.layer = layers_[k.layer];
      t.ix = k.ix, t.iy = k.iy;
      t.entry.file = c.text();
      for (int a = 0; a < 3; ++a) t.entry.mesh.origin_enu[a] = c.get<double>();
      for (int a = 0; a < 3; ++a) t.entry.bounds_enu.min[a] = c.get<double>();
      for (int a = 0; a < 3; ++a) t.entry.bounds_enu.max[a] = c.get<double>();
      t.entry.position_bits = c.get<std::int32_t>();
      t.entry.position_error_m = c.get<decltype(t.entry.position_error_m)>();
      t.entry.bytes = std::size_t(c.get<std::uint64_t>());
      t.entry.vertices = std::size_t(c.get<std::uint64_t>());
      t.entry.triangles = std::size_t(c.get<std::uint64_t>());
      t.raw_bytes = std::size_t(c.get<std::uint64_t>());
      if (c.error().empty() && !c.done()) c.fail("bytes after the tile");
      if (!c.error().empty()) return Error{c.error()};
      if (Status s = take(t, std::size_t(k.job)); !s.ok()) return s;
    }
    return ok_status();
  }

 private:
  struct Key {
    std::uint32_t layer;
    std::int32_t ix, iy;
    std::uint32_t job;
    std::uint64_t at;
    std::uint32_t bytes;
  };
  std::string path_;
  std::ofstream out_;
  std::uint64_t at_ = 0;
  std::vector<Key> keys_;
  std::map<std::string, std::size_t> layer_index_;
  std::vector<std::string> layers_;
};

}  // namespace

std::string job_dir(const std::string& plan_dir, std::size_t job) {
  return plan_dir + "/job_" + std::to_string(job);
}

Result<JobSummary> run_bake_job(const std::string& plan_dir, std::size_t job, const JobRun& run) {
  auto plan = read_plan(plan_dir);
  if (!plan.ok()) return plan.error();
  const std::string who = "job " + std::to_string(job);
  if (job >= plan->jobs())
    return Error{who + ": the plan has " + std::to_string(plan->jobs()) + " jobs (0.." +
                 std::to_string(plan->jobs() - 1) + ")"};
  if (Status s = check_inputs(*plan, plan_dir, who, job); !s.ok()) return s.error();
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
  // Its share of what the plan computed: the block cells and keys reaching into its cells,
  // the sea reaching its region.
  auto block_cells = read_block_cells(plan_dir + "/" + job_input(job, kCellsFile));
  if (!block_cells.ok()) return Error{who + ": " + block_cells.error().message};
  auto sea = read_sea(plan_dir + "/" + job_input(job, kSeaFile));
  if (!sea.ok()) return Error{who + ": " + sea.error().message};
  auto keys = read_feature_keys(plan_dir + "/" + job_input(job, kKeysFile));
  if (!keys.ok()) return Error{who + ": " + keys.error().message};
  PlanIds ids(std::move(keys).value());
  BakeInputs in = p.inputs;
  in.out_dir = dir;
  in.threads = run.threads;
  in.memory_budget_mb = run.memory_budget_mb;
  in.batch_weight = run.batch_weight;
  in.osm = run.osm;
  in.origin = p.origin;
  if (p.extracts) {  // its region's objects with their locations, cut by the plan
    in.osm_path = plan_dir + "/" + extract_file(job);
    in.osm.locations_on_ways = true;
  }
  in.owns = [&p, job](int ix, int iy) { return p.job_of(ix, iy) == job; };
  in.region = region;
  in.terms = p.terms;
  in.block_cells = &*block_cells;
  if (!p.inputs.osm_path.empty()) in.sea = std::move(sea).value();
  in.renumber = [&ids](BakedScene& meshed, const BakedScene& table) {
    return ids.renumber(meshed, table);
  };
  auto built = build_baked_scene(in);
  if (!built.ok()) return Error{who + ": " + built.error().message};
  const BakedScene& scene = built->scene;
  // Meshed in batches within the budget (written already), else at once; renumbered either way.
  auto tiles = built->written ? Result<PackTiles>(std::move(*built->written))
                              : write_scene_tiles(scene, dir, built->pack_options);
  if (!tiles.ok()) return Error{who + ": " + tiles.error().message};
  // The areas it measured, by the plan's ids.
  if (Status s = write_areas(scene, ids.of(scene), dir + "/" + kAreasFile); !s.ok())
    return s.error();
  json list = json::array();
  JobSummary summary;
  summary.features = scene.features.size() - 1;
  summary.city_models_skipped = built->result.report.get("citymodel_file_outside_region");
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
  if (Status s = check_inputs(*plan, plan_dir, "merge", std::nullopt); !s.ok()) return s.error();
  auto plan_text = checksum_file(plan_dir + "/" + kPlanFile);
  if (!plan_text.ok()) return plan_text.error();
  MergeSummary summary;
  std::vector<std::size_t> done;  // the jobs that finished
  std::vector<std::string> missing;
  for (std::size_t k = 0; k < plan->jobs(); ++k) {
    if (fs::exists(job_dir(plan_dir, k) + "/" + kJobFile)) {
      done.push_back(k);
    } else {
      summary.missing_jobs.push_back(k);
      missing.push_back(std::to_string(k));
    }
  }
  if (!missing.empty() && !allow_missing) {
    std::string list;
    for (const std::string& m : missing) list += (list.empty() ? "" : ", ") + m;
    return Error{"merge: job" + std::string(missing.size() > 1 ? "s " : " ") + list + " of " +
                 std::to_string(plan->jobs()) + " did not finish (no " + kJobFile +
                 " in its folder): run " + (missing.size() > 1 ? "them" : "it") +
                 " again, or merge with --allow-missing"};
  }
  // The tiles, each job's manifest read in turn: each tile's entry into a records file in the
  // pack's folder (removed after), its key held (32 bytes a tile). Sorted, the keys give the
  // single bake's order (layer, ix, iy), and two jobs writing one tile sit side by side.
  if (Status s = make_directories(out_dir); !s.ok()) return s.error();
  const std::string tile_records = out_dir + "/tiles.records";
  const plan_folder::RemovedOnExit remove_records(tile_records);
  TileRecords tiles(tile_records);
  for (const std::size_t k : done) {
    const std::string path = job_dir(plan_dir, k) + "/" + kJobFile;
    auto m = read_job(path);
    if (!m.ok()) return Error{"merge: " + m.error().message};
    if (m->job != k)
      return Error{"merge: " + path + " is the manifest of job " + std::to_string(m->job)};
    if (m->plan_checksum != plan_text->fnv1a64)
      return Error{"merge: job " + std::to_string(k) + " was baked for another plan (" + path +
                   ")"};
    for (const JobTile& t : m->tiles)
      if (Status s = tiles.add(t, k); !s.ok()) return Error{"merge: " + s.error().message};
  }
  if (Status s = tiles.sort(); !s.ok()) return Error{"merge: " + s.error().message};
  BakeInputs in = plan->inputs;
  in.out_dir = out_dir;
  // Each feature's area from the job that meshed it (jobs meshing parts of one large area
  // measured the whole of it alike): the one thing of the table held by id.
  std::vector<float> areas(plan->features + 1, 0.0f);
  for (const std::size_t job : done) {
    const std::string path = job_dir(plan_dir, job) + "/" + kAreasFile;
    auto job_areas = read_areas(path);
    if (!job_areas.ok()) return Error{"merge: " + job_areas.error().message};
    for (const auto& [id, a] : *job_areas) {
      if (id == 0 || id >= areas.size())
        return Error{"merge: " + path + ": feature " + std::to_string(id) + " is not the plan's"};
      float& have = areas[id];
      if (have != 0.0f && have != a)
        return Error{"merge: feature " + std::to_string(id) + " has area " + std::to_string(have) +
                     " in one job and " + std::to_string(a) + " in job " + std::to_string(job)};
      have = a;
    }
  }
  // The plan's feature table and labels read row by row into the pack's index, each feature
  // with its area, none held; what the glyphs need (each label text and landmark name once)
  // gathered on the way. Read and checked before the pack's tiles are touched (the folder
  // holds the tiles' and the index's records so far, removed after).
  PackIndexStream rows(out_dir);
  std::set<std::string, std::less<>> texts, names;
  SceneIndexRows take;
  take.feature = [&](const SceneFeature& f, std::string_view kind, std::string_view name,
                     std::string_view source) -> Status {
    if (f.id >= areas.size())
      return Error{"the plan's table holds more than the plan's " + std::to_string(plan->features) +
                   " features"};
    SceneFeature with_area = f;
    with_area.area_m2 = areas[f.id];
    if (f.landmark && !name.empty() && !names.contains(name)) names.emplace(name);
    return rows.feature(with_area, kind, name, source);
  };
  take.label = [&](const SceneLabel& l) -> Status {
    if (!texts.contains(l.text)) texts.insert(l.text);
    return rows.label(l);
  };
  SceneLoadOptions load;
  load.source_ids = true;
  load.rows = &take;
  auto table = load_scene_index(plan_dir + "/" + kTableDir, load);
  if (!table.ok()) return Error{"merge: " + table.error().message};
  if (rows.features() != plan->features)
    return Error{"merge: the plan's table holds " + std::to_string(rows.features()) +
                 " features, the plan " + std::to_string(plan->features)};
  std::error_code ec;
  fs::remove_all(out_dir + "/tiles", ec);
  if (Status s = make_directories(out_dir + "/tiles"); !s.ok()) return s.error();
  // Each tile copied in order, its entry into the index (none held).
  PackTiles merged;
  const Status copied = tiles.each([&](const JobTile& t, std::size_t job) -> Status {
    const std::string from = job_dir(plan_dir, job) + "/" + t.entry.file;
    const std::string to = out_dir + "/" + t.entry.file;
    if (fs::file_size(from, ec) != t.entry.bytes || ec)
      return Error{from + ": not the " + std::to_string(t.entry.bytes) + " bytes job " +
                   std::to_string(job) + " wrote"};
    fs::copy_file(from, to, fs::copy_options::overwrite_existing, ec);
    if (ec) return Error{to + ": " + ec.message()};
    if (Status s = rows.tile(t.entry, table->loas); !s.ok()) return s;
    ++merged.summary.tiles;
    merged.summary.vertices += t.entry.vertices;
    merged.summary.triangles += t.entry.triangles;
    merged.summary.tile_bytes += t.entry.bytes;
    merged.summary.raw_bytes += t.raw_bytes;
    return ok_status();
  });
  if (!copied.ok()) return Error{"merge: " + copied.error().message};
  areas = {};
  std::vector<SceneLabel> label_texts;
  for (const std::string& t : texts) label_texts.push_back({t, 0, {}});
  texts.clear();
  ImportReport report;
  auto atlas = bake_glyphs(in, label_texts, {names.begin(), names.end()}, report);
  if (!atlas.ok()) return Error{"merge: " + atlas.error().message};
  PackOptions pack_options;
  pack_options.tolerance_m = table->tolerance_m;
  const BakedScene::FarBase far{plan->far_base.drawn_from_m, plan->far_base.terrain_spacing_m,
                                plan->far_base.skirt_m};
  auto pack = write_pack_index(rows, table->loas, far, merged, table->origin, *atlas, out_dir,
                               pack_options);
  if (!pack.ok()) return Error{"merge: " + pack.error().message};
  summary.tiles = merged.summary.tiles;
  summary.pack = *pack;
  return summary;
}

bool bake_by_jobs_by_default(const BakeInputs& in) {
  std::error_code ec;
  return !in.osm_path.empty() && in.memory_budget_mb > 0.0 &&
         fs::file_size(in.osm_path, ec) >= kPlanStripsFromBytes && !ec;
}

Result<JobsBakeSummary> bake_by_jobs(const BakeInputs& in, std::size_t jobs) {
  if (in.out_dir.empty()) return Error{"bake by jobs: no --out"};
  fs::path pack = fs::path(in.out_dir).lexically_normal();
  if (!pack.has_filename()) pack = pack.parent_path();  // "out/pack/"
  const std::string work = pack.string() + ".jobs";
  const plan_folder::RemovedOnExit remove(work);
  JobsBakeSummary summary;
  auto t = std::chrono::steady_clock::now();
  const auto lap = [&t] {
    const auto now = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(now - t).count();
    t = now;
    return s;
  };
  auto plan = plan_bake(in, jobs, work);
  if (!plan.ok()) return plan.error();
  summary.jobs = plan->jobs(), summary.features = plan->features, summary.strips = plan->strips;
  summary.plan_s = lap();
  JobRun run;
  run.threads = in.threads;
  run.memory_budget_mb = in.memory_budget_mb;
  run.osm = in.osm;
  for (std::size_t k = 0; k < plan->jobs(); ++k) {
    if (in.progress) in.progress("jobs", double(k) / double(plan->jobs()));
    return_freed_memory();  // the plan's, the job before's
    if (auto r = run_bake_job(work, k, run); !r.ok()) return r.error();
  }
  if (in.progress) in.progress("jobs", 1.0);
  summary.jobs_s = lap();
  return_freed_memory();
  if (in.progress) in.progress("merge", 0.0);
  auto merged = merge_bake_jobs(work, in.out_dir, false);
  if (!merged.ok()) return merged.error();
  if (in.progress) in.progress("merge", 1.0);
  summary.merge = std::move(merged).value();
  summary.merge_s = lap();
  return summary;
}

}  // namespace berann::bake
