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
#include <tuple>

#include <nlohmann/json.hpp>

#include <berann/core/file_io.hpp>
#include <berann/core/json_reader.hpp>
#include "bake/cells/cell_batches.hpp"

namespace berann::bake {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr const char* kPlanFile = "plan.json";
constexpr const char* kJobFile = "job.json";
constexpr const char* kAreasFile = "areas.f32";
constexpr std::uint64_t kFnvOffset = 14695981039346656037ull;
constexpr std::uint64_t kFnvPrime = 1099511628211ull;

void fnv(std::uint64_t& h, const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * kFnvPrime;
}
template <typename T>
void fnv_value(std::uint64_t& h, const T& v) {
  fnv(h, &v, sizeof v);
}
void fnv_text(std::uint64_t& h, std::string_view s) {
  fnv_value(h, s.size());
  fnv(h, s.data(), s.size());
}

std::string hex(std::uint64_t v) {
  char text[17];
  std::snprintf(text, sizeof text, "%016" PRIx64, v);
  return text;
}

// Everything of the feature table but the areas, which only the job meshing a feature knows.
std::uint64_t feature_checksum(const BakedScene& scene) {
  std::uint64_t h = kFnvOffset;
  for (std::size_t i = 1; i < scene.features.size(); ++i) {
    const SceneFeature& f = scene.features[i];
    fnv_value(h, f.feature_class);
    fnv_text(h, scene.text->kind(f.kind_index));
    fnv_value(h, f.landmark);
    fnv_value(h, f.centroid_enu);
    fnv_value(h, f.height_m);
    fnv_text(h, scene.text->view(f.name_text));
    fnv_text(h, scene.source_id(f));
  }
  fnv_value(h, scene.labels.size());
  return h;
}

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

// The inputs as they are now against the plan's checksums: a changed file is an error.
Status check_inputs(const BakePlan& plan, const std::string& who) {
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
  std::size_t features = 0;
  std::uint64_t feature_checksum = 0;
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
  m.features = root["features"].integer<std::size_t>();
  auto features = parse_hex(root["feature_checksum"]);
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
  m.feature_checksum = *features;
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

Result<BakePlan::Checksum> checksum_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return Error{path + ": cannot be read"};
  BakePlan::Checksum c;
  c.path = path;
  c.fnv1a64 = kFnvOffset;
  std::vector<char> buffer(1 << 20);
  while (f) {
    f.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    const auto n = static_cast<std::size_t>(f.gcount());
    fnv(c.fnv1a64, buffer.data(), n);
    c.bytes += n;
  }
  if (f.bad()) return Error{path + ": read error"};
  return c;
}

Result<BakePlan> plan_bake(const BakeInputs& in_raw, std::size_t jobs) {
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
  return plan;
}

Status write_plan(const BakePlan& plan, const std::string& plan_dir) {
  if (Status s = make_directories(plan_dir); !s.ok()) return s;
  json checksums = json::array();
  for (const auto& c : plan.checksums)
    checksums.push_back({{"path", c.path}, {"bytes", c.bytes}, {"fnv1a64", hex(c.fnv1a64)}});
  json jobs = json::array();
  for (std::size_t k = 0; k < plan.jobs(); ++k) {
    const std::size_t end =
        k + 1 < plan.jobs() ? plan.starts[k + 1] : std::size_t(plan.columns) * plan.rows;
    jobs.push_back({{"first_cell", plan.starts[k]}, {"end_cell", end}});
  }
  const json doc{{"format", "berann-bake-plan"},
                 {"version", 1},
                 {"jobs", plan.jobs()},
                 {"inputs", inputs_json(plan.inputs)},
                 {"checksums", checksums},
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
  if (root["version"].integer<int>() != 1 && !reader.failed())
    root["version"].fail("this berann-bake reads plan version 1");
  const std::size_t jobs = root["jobs"].integer<std::size_t>(1, 100000);
  plan.inputs = inputs_from(root["inputs"]);
  const JsonValue checksums = root["checksums"];
  for (std::size_t i = 0, n = checksums.array(); i < n && !reader.failed(); ++i) {
    BakePlan::Checksum& c = plan.checksums.emplace_back();
    c.path = checksums[i]["path"].string();
    c.bytes = checksums[i]["bytes"].integer<std::uint64_t>();
    if (auto h = parse_hex(checksums[i]["fnv1a64"]); h.ok()) c.fnv1a64 = *h;
  }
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
  if (Status s = check_inputs(*plan, who); !s.ok()) return s.error();
  auto plan_text = checksum_file(plan_dir + "/" + kPlanFile);
  if (!plan_text.ok()) return plan_text.error();
  const std::string dir = job_dir(plan_dir, job);
  std::error_code ec;
  fs::remove_all(dir, ec);  // a job run again starts clean
  if (ec) return Error{dir + ": " + ec.message()};
  BakeInputs in = plan->inputs;
  in.out_dir = dir;
  in.threads = run.threads;
  in.memory_budget_mb = run.memory_budget_mb;
  in.batch_weight = run.batch_weight;
  in.osm = run.osm;
  const BakePlan& p = *plan;
  in.owns = [&p, job](int ix, int iy) { return p.job_of(ix, iy) == job; };
  auto built = build_baked_scene(in);
  if (!built.ok()) return Error{who + ": " + built.error().message};
  const BakedScene& scene = built->scene;
  if (scene.features.size() - 1 != plan->features ||
      feature_checksum(scene) != plan->feature_checksum)
    return Error{who + ": its feature table differs from the plan's (a different berann-bake?)"};
  // Meshed in batches within the budget (written already), else at once.
  auto tiles = built->written ? Result<PackTiles>(std::move(*built->written))
                              : write_scene_tiles(scene, dir, built->pack_options);
  if (!tiles.ok()) return Error{who + ": " + tiles.error().message};
  std::vector<float> areas(scene.features.size(), 0.0f);
  for (std::size_t i = 1; i < scene.features.size(); ++i) areas[i] = scene.features[i].area_m2;
  static_assert(std::endian::native == std::endian::little);
  if (Status s =
          write_binary_file(dir + "/" + kAreasFile, areas.data(), areas.size() * sizeof(float));
      !s.ok())
    return s.error();
  json list = json::array();
  JobSummary summary;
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
                 {"features", scene.features.size() - 1},
                 {"feature_checksum", hex(feature_checksum(scene))},
                 {"tiles", list}};
  if (Status s = write_atomically(dir + "/" + kJobFile, doc.dump(1) + "\n"); !s.ok())
    return s.error();
  return summary;
}

Result<MergeSummary> merge_bake_jobs(const std::string& plan_dir, const std::string& out_dir,
                                     bool allow_missing) {
  auto plan = read_plan(plan_dir);
  if (!plan.ok()) return plan.error();
  if (Status s = check_inputs(*plan, "merge"); !s.ok()) return s.error();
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
    if (m->features != plan->features || m->feature_checksum != plan->feature_checksum)
      return Error{"merge: job " + std::to_string(k) + "'s feature table differs from the plan's"};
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
  auto built = build_table(in);
  if (!built.ok()) return Error{"merge: " + built.error().message};
  BakedScene& scene = built->scene;
  if (feature_checksum(scene) != plan->feature_checksum)
    return Error{"merge: the feature table differs from the plan's (a different berann-bake?)"};
  // Each feature's area from the job that meshed it; jobs meshing parts of one large area
  // measured the whole of it alike.
  for (const JobManifest& m : manifests) {
    const std::string path = job_dir(plan_dir, m.job) + "/" + kAreasFile;
    auto bytes = read_binary_file(path);
    if (!bytes.ok()) return Error{"merge: " + bytes.error().message};
    if (bytes->size() != scene.features.size() * sizeof(float))
      return Error{"merge: " + path + ": " + std::to_string(bytes->size()) + " bytes, expected " +
                   std::to_string(scene.features.size() * sizeof(float))};
    for (std::size_t i = 1; i < scene.features.size(); ++i) {
      float a = 0.0f;
      std::memcpy(&a, bytes->data() + i * sizeof(float), sizeof a);
      float& have = scene.features[i].area_m2;
      if (a == 0.0f) continue;
      if (have != 0.0f && have != a)
        return Error{"merge: feature " + std::to_string(i) + " has area " + std::to_string(have) +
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
  auto atlas = bake_glyphs(in, scene, built->result.report);
  if (!atlas.ok()) return Error{"merge: " + atlas.error().message};
  auto pack =
      write_pack_index(scene, merged, built->result.origin, *atlas, out_dir, built->pack_options);
  if (!pack.ok()) return Error{"merge: " + pack.error().message};
  summary.tiles = merged.entries.size();
  summary.pack = *pack;
  return summary;
}

}  // namespace berann::bake
