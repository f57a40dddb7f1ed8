// The plan of a bake in tile jobs (bake_jobs.hpp): plan_bake, which imports the inputs once
// and writes the plan's folder, and plan.json read back; a job's cells (BakePlan::cells_of).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <unordered_set>

#include <nlohmann/json.hpp>

#include <berann/core/file_io.hpp>
#include <berann/core/json_reader.hpp>
#include <berann/scene/scene_pack_format.hpp>
#include "bake/cells/cell_batches.hpp"
#include "bake/fnv_hash.hpp"
#include "bake/jobs/bake_jobs.hpp"
#include "bake/jobs/plan_folder.hpp"
#include "bake/jobs/plan_strips.hpp"
#include "bake/jobs/plan_table.hpp"
#include "bake/osm/osm_extracts.hpp"

namespace berann::bake {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using namespace plan_folder;

json bounds_json(const Bounds2& b) {
  return json::array({b.min.x, b.min.y, b.max.x, b.max.y});
}
Bounds2 bounds_from(const JsonValue& v) {
  const std::array<double, 4> n = v.numbers<4>();
  return Bounds2{{n[0], n[1]}, {n[2], n[3]}};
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

}  // namespace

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

std::size_t jobs_for_budget(std::size_t features, double memory_budget_mb) {
  if (!(memory_budget_mb > 0.0)) return 1;
  const double jobs = std::ceil(double(features) / (memory_budget_mb * kJobFeaturesPerMiB));
  return std::size_t(std::clamp(jobs, 1.0, 100000.0));
}

Result<BakePlan> plan_bake(const BakeInputs& in_raw, std::size_t jobs, const std::string& plan_dir,
                           double strip_m, std::size_t strip_objects) {
  if (jobs > 100000) return Error{"plan: --jobs must be 1..100000, or 0 (as the budget needs)"};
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
  BakeInputs table_inputs = in;
  table_inputs.osm.record_relations = !in.osm_path.empty();  // what the extracts keep whole
  StripCut cut;                                              // none: at once
  if (strip_objects > 0) {
    if (strip_m != kPlanStripsAuto)
      return Error{"plan: --strip-m and --strip-objects: one way to cut the strips"};
    cut.objects = strip_objects;
  } else if (strip_m == kPlanStripsAuto) {
    std::error_code size_ec;
    const std::uintmax_t bytes = in.osm_path.empty() ? 0 : fs::file_size(in.osm_path, size_ec);
    if (!size_ec && bytes >= kPlanStripsFromBytes)
      cut.objects = strip_objects_for_budget(in.memory_budget_mb);
  } else if (!(strip_m >= 0.0)) {
    return Error{"plan: --strip-m must be 0 (at once) or a height in m"};
  } else {
    cut.height_m = strip_m;
  }
  if (in.osm_path.empty()) cut = {};  // city models alone: read file by file at once
  const bool by_strips = cut.height_m > 0.0 || cut.objects > 0;
  if (Status s = make_directories(plan_dir); !s.ok()) return s.error();
  std::error_code ec;
  fs::remove(plan_dir + "/" + kPlanFile, ec);  // a folder planned again is no plan until done
  // The table row by row into table/, the keys' records and the cells' weights; built at
  // once, it is held until its rows are taken.
  PlanTable table(plan_dir, in.tile_size_m);
  auto built = by_strips ? build_table_by_strips(table_inputs, cut, plan_dir + "/strips", table)
                         : build_table(table_inputs);
  if (!built.ok()) return built.error();
  if (!by_strips) {
    if (Status s = table.add_all(built->scene); !s.ok()) return Error{"plan: " + s.error().message};
    if (Status s = table.add_cells(built->block_cells); !s.ok())
      return Error{"plan: " + s.error().message};
    built->block_cells = BlockCellSets{};
    BakedScene rest;
    rest.loas = std::move(built->scene.loas);
    rest.far_base = built->scene.far_base;
    built->scene = std::move(rest);
    return_freed_memory();
  }
  plan.strips = built->strips;
  plan.strip_m = plan.strips > 0 ? cut.height_m : 0.0;
  plan.strip_objects = plan.strips > 0 ? cut.objects : 0;
  // The plan holds what its corridor reaches (or a strip of it) in one process: a budget it
  // could not keep is an error, as the single bake's (cell_batches.cpp), not a budget
  // silently passed.
  if (const double peak = peak_resident_mb();
      in.memory_budget_mb > 0.0 && peak >= 0.9 * in.memory_budget_mb) {
    char text[320];
    std::snprintf(text, sizeof text,
                  "plan: memory budget %.0f MiB: the import and the feature table took %.0f MiB "
                  "(%s; give --memory-mb more or a narrower --corridor-m)",
                  in.memory_budget_mb, peak,
                  plan.strips > 0
                      ? "the plan holds two strips of the input at most: a lower --strip-m "
                        "or --strip-objects holds less"
                      : "the plan holds all its corridor reaches in one process");
    return Error{text};
  }
  plan.origin = built->result.origin;
  plan.tile_m = in.tile_size_m;
  plan.features = table.features();
  plan.terms = built->terms;
  plan.far_base = built->result.far_base;
  if (jobs == 0) jobs = jobs_for_budget(plan.features, in.memory_budget_mb);
  const CellGrid grid = table.cells();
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
  if (Status s = table.write_table(built->scene, built->result.origin, built->pack_options);
      !s.ok())
    return Error{"plan: " + s.error().message};
  // The plan's own files, checksummed: the table, each job's inputs, the extracts.
  const auto add_checksum = [&](const std::string& name) -> Status {
    auto c = checksum_file(plan_dir + "/" + name);
    if (!c.ok()) return c.error();
    c->path = name;
    plan.files.push_back(*c);
    return ok_status();
  };
  for (const char* name : {scene_pack::kSceneFile, scene_pack::kIndexFile})
    if (Status s = add_checksum(std::string(kTableDir) + "/" + name); !s.ok())
      return Error{"plan: " + s.error().message};
  // Each job's share: its features' keys, its block cells, its sea (assembled once here, so
  // that no job reads the coastlines).
  fs::remove_all(plan_dir + "/inputs", ec);  // an earlier plan's
  if (Status s = table.write_job_files(plan, plan.files); !s.ok())
    return Error{"plan: " + s.error().message};
  if (Status s = write_job_sea(plan, built->sea, plan_dir, plan.files); !s.ok())
    return Error{"plan: " + s.error().message};
  if (!in.osm_path.empty() && jobs <= kMaxExtracts) {
    // Each job's share of the OSM input, cut in one more pass over it; the table is
    // written, so only what cuts the extracts is kept.
    const std::vector<Region> osm_regions = std::move(built->osm_regions);
    const OsmRelationReach relations = std::move(built->osm_relations);
    return_freed_memory();
    if (in.progress) in.progress("extracts", 0.0);
    std::vector<OsmExtract> extracts(jobs);
    for (std::size_t k = 0; k < jobs; ++k) {
      extracts[k].region = plan.cells_of(k).grown(in.halo_m);
      extracts[k].path = plan_dir + "/" + extract_file(k);
    }
    OsmImportOptions osm = in.osm;
    osm.regions = osm_regions;  // the corridor's reach
    if (Status s =
            write_osm_extracts(in.osm_path, LocalFrame(plan.origin), relations, extracts, osm,
                               /*coastlines=*/false);
        !s.ok())
      return Error{"plan: " + s.error().message};
    if (in.progress) in.progress("extracts", 1.0);
    for (std::size_t k = 0; k < jobs; ++k)
      if (Status s = add_checksum(extract_file(k)); !s.ok())
        return Error{"plan: " + s.error().message};
    plan.extracts = true;
    for (const OsmExtract& e : extracts)
      plan.extract_objects.push_back({e.nodes, e.ways, e.relations});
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
    json entry{{"first_cell", plan.starts[k]}, {"end_cell", end}};
    if (k < plan.extract_objects.size()) {
      const auto& [nodes, ways, relations] = plan.extract_objects[k];
      entry["extract"] = {
          {"path", extract_file(k)}, {"nodes", nodes}, {"ways", ways}, {"relations", relations}};
    }
    jobs.push_back(std::move(entry));
  }
  json extents = json::array();
  for (const Bounds2& b : plan.terms.city_model_extents) extents.push_back(bounds_json(b));
  const json doc{{"format", "berann-bake-plan"},
                 {"version", 4},
                 {"origin", {plan.origin.lat_deg, plan.origin.lon_deg, plan.origin.alt_m}},
                 {"extracts", plan.extracts},
                 {"jobs", plan.jobs()},
                 {"inputs", inputs_json(plan.inputs)},
                 {"checksums", list(plan.checksums)},
                 {"files", list(plan.files)},
                 {"terms",
                  {{"osm_bounds", bounds_json(plan.terms.osm_bounds)},
                   {"model_bounds", bounds_json(plan.terms.model_bounds)},
                   {"flat_z_m", plan.terms.flat.z_m},
                   {"flat_extent", bounds_json(plan.terms.flat.extent)},
                   {"city_model_extents", extents}}},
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
                 {"features", plan.features}};
  return write_atomically(plan_dir + "/" + kPlanFile, doc.dump(2) + "\n");
}

Result<BakePlan> read_plan(const std::string& plan_dir) {
  return read_manifest<BakePlan>(
      plan_dir + "/" + kPlanFile, "berann-bake-plan",
      [](const JsonValue& root, const JsonReader& reader) {
        BakePlan plan;
        if (root["version"].integer<int>() != 4 && !reader.failed())
          root["version"].fail("this berann-bake reads plan version 4 (plan the bake again)");
        const JsonValue origin = root["origin"];
        if (origin.array(3) == 3)
          plan.origin = GeoPoint{origin[0].number(-90.0, 90.0), origin[1].number(-180.0, 180.0),
                                 origin[2].number(-1e5, 1e5)};
        plan.extracts = root["extracts"].boolean();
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
        const JsonValue extents = terms["city_model_extents"];
        for (std::size_t i = 0, n = extents.array(); i < n && !reader.failed(); ++i)
          plan.terms.city_model_extents.push_back(bounds_from(extents[i]));
        if (!reader.failed() &&
            plan.terms.city_model_extents.size() != plan.inputs.city_model_paths.size())
          extents.fail("one extent for each city model file");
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
        // Every extract a job reads is one the plan wrote and checksummed.
        if (plan.extracts && !reader.failed()) {
          if (plan.inputs.osm_path.empty()) root["extracts"].fail("extracts without an OSM input");
          std::unordered_set<std::string> listed;
          for (const BakePlan::Checksum& f : plan.files) listed.insert(f.path);
          for (std::size_t k = 0; k < plan.jobs() && !reader.failed(); ++k)
            if (!listed.contains(extract_file(k)))
              root["files"].fail("no checksum of " + extract_file(k));
        }
        plan.inputs.tile_size_m = plan.tile_m;
        return plan;
      });
}

}  // namespace berann::bake
