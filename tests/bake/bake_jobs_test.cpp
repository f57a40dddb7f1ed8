// Tile jobs (bake/jobs/bake_jobs.hpp): the border rule on a building and a street that cross
// cells, a planned and merged bake equal to the single-process one byte for byte (and with
// every thread count), and the merge's and job's refusals: a job that did not finish, a tile
// two jobs wrote, an input changed since the plan, a plan that is not one.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include <berann/core/file_io.hpp>
#include "bake/jobs/bake_jobs.hpp"
#include "bake/jobs/plan_table.hpp"
#include "bake/osm/osm_extracts.hpp"
#include "bake/synth/synth_city.hpp"
#include "bake_test_support.hpp"
#include "citymodel/delft_variants.hpp"
#include "support/test_data.hpp"

namespace berann::bake {
namespace {

namespace fs = std::filesystem;

// Triangles per feature id over the tiles of `scene`, with the cells they lie in.
std::map<std::uint32_t, std::size_t> triangles_by_feature(const BakedScene& scene,
                                                          std::set<std::pair<int, int>>* cells) {
  std::map<std::uint32_t, std::size_t> out;
  for (const BakedTile& t : scene.tiles) {
    for (std::size_t i = 0; i + 2 < t.mesh.indices.size(); i += 3) {
      ++out[t.mesh.vertices[t.mesh.indices[i]].feature_id];
      if (cells != nullptr) cells->insert({t.ix, t.iy});
    }
  }
  return out;
}

// A building across the border x = 0 (cells -1 and 0, its centroid in 0) and a street from
// cell -2 to cell 1: the west job (ix < 0) and the east job (ix >= 0) mesh each building in
// the cell of its centroid only, and split the street triangle by triangle; together they
// are the whole bake, and each builds the same feature table.
TEST(BakeJobs, BorderRuleNoDuplicatesNoGaps) {
  CityModel model;
  model.buildings.push_back(test::box_building("straddling", -30, 100, 50, 140, 12));
  model.streets.push_back(test::street("long", {-900, 20}, {700, 20}));
  SceneBuildOptions options;
  options.tile_size_m = 500.0;
  options.max_edge_m = 7.0;
  options.build_loas = false;
  ImportReport report;
  auto all = build_scene(model, options, report);
  options.owns = [](int ix, int) { return ix < 0; };
  auto west = build_scene(model, options, report);
  options.owns = [](int ix, int) { return ix >= 0; };
  auto east = build_scene(model, options, report);
  ASSERT_TRUE(all.ok() && west.ok() && east.ok());
  ASSERT_EQ(all->features.size(), west->features.size());
  ASSERT_EQ(all->features.size(), east->features.size());
  for (std::size_t i = 1; i < all->features.size(); ++i) {
    EXPECT_EQ(all->features[i].centroid_enu, west->features[i].centroid_enu);
    EXPECT_EQ(all->features[i].centroid_enu, east->features[i].centroid_enu);
  }
  std::set<std::pair<int, int>> west_cells, east_cells;
  const auto a = triangles_by_feature(*all, nullptr);
  const auto w = triangles_by_feature(*west, &west_cells);
  const auto e = triangles_by_feature(*east, &east_cells);
  for (const auto& c : west_cells) EXPECT_LT(c.first, 0);
  for (const auto& c : east_cells) EXPECT_GE(c.first, 0);
  std::uint32_t building = 0, street = 0;
  for (std::size_t i = 1; i < all->features.size(); ++i) {
    if (all->features[i].feature_class == FeatureClass::building) building = std::uint32_t(i);
    if (all->features[i].feature_class == FeatureClass::street) street = std::uint32_t(i);
  }
  ASSERT_NE(building, 0u);
  ASSERT_NE(street, 0u);
  // The building whole in the east job (its centroid's cell), not in the west one.
  EXPECT_EQ(w.count(building), 0u);
  EXPECT_EQ(e.at(building), a.at(building));
  EXPECT_GT(all->features[building].area_m2, 0.0f);
  EXPECT_EQ(east->features[building].area_m2, all->features[building].area_m2);
  EXPECT_EQ(west->features[building].area_m2, 0.0f);
  // The street in both, its triangles once each.
  EXPECT_GT(w.at(street), 0u);
  EXPECT_GT(e.at(street), 0u);
  EXPECT_EQ(w.at(street) + e.at(street), a.at(street));
  // Every tile of the whole bake is one job's, equal to it.
  std::size_t matched = 0;
  for (const BakedTile& t : all->tiles) {
    const BakedScene& part = t.ix < 0 ? *west : *east;
    for (const BakedTile& p : part.tiles) {
      if (p.layer != t.layer || p.ix != t.ix || p.iy != t.iy) continue;
      ++matched;
      EXPECT_EQ(p.mesh.indices, t.mesh.indices);
      EXPECT_EQ(p.mesh.vertices.size(), t.mesh.vertices.size());
    }
  }
  EXPECT_EQ(matched, all->tiles.size());
  EXPECT_EQ(west->tiles.size() + east->tiles.size(), all->tiles.size());
}

// A block cell wider than a tile (a coarse G2 block) stands in every tile it covers, one
// feature cut along the tiles' borders, not whole in the tile of its centroid (where the
// runtime would stream it, and drop it, with that one tile); a job meshes its tiles' share.
TEST(BakeJobs, ALargeCellStandsInEveryTileItCovers) {
  CityModel model;
  model.buildings.push_back(test::box_building("small", 10, 10, 30, 30, 12));
  BlockCellSets cells;
  cells.g1.push_back({test::box_building("c", 10, 10, 30, 30, 0).parts[0].footprint, 12.0, 1});
  Polygon wide;
  wide.outer = test::rectangle(-640, 100, 1210, 420);  // cells -2..2 in x, 0 in y
  cells.g2.push_back({wide, 15.0, 40});
  SceneBuildOptions options;
  options.tile_size_m = 500.0;
  options.block_cells = &cells;
  ImportReport report;
  auto all = build_scene(model, options, report);
  ASSERT_TRUE(all.ok()) << all.error().message;
  std::uint32_t id = 0;
  for (const SceneFeature& f : all->features)
    if (f.feature_class == FeatureClass::building && f.height_m == 15.0f) id = f.id;
  ASSERT_NE(id, 0u);
  EXPECT_NEAR(all->features[id].area_m2, 1850.0 * 320.0, 1.0);
  std::set<int> columns;
  double roof = 0.0;
  for (const BakedTile& t : all->tiles) {
    if (t.layer != "G2") continue;
    for (std::size_t i = 0; i + 2 < t.mesh.indices.size(); i += 3) {
      const auto& a = t.mesh.vertices[t.mesh.indices[i]];
      if (a.feature_id != id) continue;
      columns.insert(t.ix);
      const auto& b = t.mesh.vertices[t.mesh.indices[i + 1]];
      const auto& c = t.mesh.vertices[t.mesh.indices[i + 2]];
      if (a.normal.z > 0.9f) {  // the roof, flat at 15 m: its area
        const glm::dvec3 u = glm::dvec3(b.position) - glm::dvec3(a.position);
        const glm::dvec3 v = glm::dvec3(c.position) - glm::dvec3(a.position);
        roof += 0.5 * std::abs(u.x * v.y - u.y * v.x);
      }
    }
  }
  EXPECT_EQ(columns, (std::set<int>{-2, -1, 0, 1, 2}));
  EXPECT_NEAR(roof, 1850.0 * 320.0, 1.0);
  options.owns = [](int ix, int) { return ix >= 1; };
  auto east = build_scene(model, options, report);
  ASSERT_TRUE(east.ok());
  for (const BakedTile& t : east->tiles) EXPECT_GE(t.ix, 1) << t.layer;
  EXPECT_EQ(east->features[id].area_m2, all->features[id].area_m2);
}

// A block cell on a hillside follows the ground (its roof everywhere its height above it), a
// cell on flat ground stands on its lowest point as before.
TEST(BakeJobs, ACellOnASlopeFollowsTheGround) {
  CityModel model;
  model.buildings.push_back(test::box_building("small", 10, 10, 30, 30, 12));
  BlockCellSets cells;
  Polygon hillside;
  hillside.outer = test::rectangle(0, 100, 200, 160);
  cells.g1.push_back({hillside, 9.0, 5});
  SceneBuildOptions options;
  options.tile_size_m = 500.0;
  options.max_edge_m = 10.0;
  options.ground = [](const glm::dvec2& p) { return 0.15 * p.x; };
  options.block_cells = &cells;
  options.build_loas = true;
  ImportReport report;
  auto scene = build_scene(model, options, report);
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  std::size_t roof = 0;
  for (const BakedTile& t : scene->tiles) {
    if (t.layer != "G1") continue;
    for (const MeshVertex& v : t.mesh.vertices) {
      if (v.normal.z < 0.9f) continue;
      const glm::dvec3 p = t.mesh.origin_enu + glm::dvec3(v.position);
      if (p.y < 99.0) continue;  // the small building's cell
      ++roof;
      EXPECT_NEAR(p.z, 0.15 * p.x + 9.0, 1e-2) << p.x;
    }
  }
  EXPECT_GT(roof, 20u);
}

// Job `job` of the plan in `dir` refuses to run, its error holding `text`.
void expect_job_refused(const std::string& dir, std::size_t job, const std::string& text) {
  auto r = run_bake_job(dir, job);
  ASSERT_FALSE(r.ok()) << "job " << job << " ran";
  EXPECT_NE(r.error().message.find(text), std::string::npos) << r.error().message;
}

class BakeJobsPack : public ::testing::Test {
 protected:
  // The sources and the single bake, once; a failure here fails every test of the suite
  // (an ASSERT in SetUpTestSuite would only skip them).
  static void SetUpTestSuite() {
    error_ = new std::string;
    src_ = new std::string(test::fresh_temp_dir("jobs_src"));
    SynthOptions synth;
    synth.target_buildings = 400;
    auto files = write_synth_city(*src_, synth);
    if (!files.ok()) {
      *error_ = "synth: " + files.error().message;
      return;
    }
    inputs_ = new BakeInputs(synth_city_bake_inputs(*files));
    inputs_->preset_paths = shipped_preset_paths(test::source_dir());
    inputs_->out_dir = test::fresh_temp_dir("jobs_single");
    inputs_->threads = 1;
    auto single = bake(*inputs_);
    if (!single.ok()) *error_ = "the single bake: " + single.error().message;
  }
  void SetUp() override { ASSERT_TRUE(error_->empty()) << *error_; }
  static void TearDownTestSuite() {
    delete inputs_;
    delete src_;
    delete error_;
  }
  // A fresh plan of `jobs` jobs, each job run.
  // batch_weight > 0: each job meshes its cells in batches of that weight. The halo is the
  // least a plan allows, so that the jobs' regions hold less than the city.
  static std::string planned(const std::string& name, std::size_t jobs, int threads = 0,
                             double batch_weight = 0.0, double halo_m = kMinImportHaloM) {
    const std::string dir = test::fresh_temp_dir(name);
    BakeInputs in = *inputs_;
    in.halo_m = halo_m;
    auto plan = plan_bake(in, jobs, dir);
    EXPECT_TRUE(plan.ok()) << (plan.ok() ? "" : plan.error().message);
    if (!plan.ok()) return dir;
    for (std::size_t k = 0; k < jobs; ++k) {
      JobRun run;
      run.threads = threads;
      run.batch_weight = batch_weight;
      auto r = run_bake_job(dir, k, run);
      EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
    }
    return dir;
  }
  static std::string* src_;
  static BakeInputs* inputs_;
  static std::string* error_;
};
std::string* BakeJobsPack::src_ = nullptr;
BakeInputs* BakeJobsPack::inputs_ = nullptr;
std::string* BakeJobsPack::error_ = nullptr;

// The plan's table is taken row by row and its block cells cell by cell (PlanTable): from the
// table built at once, its rows and cells give each job the keys.bin and cells.bin the plan
// wrote, cut in passes of two jobs' files; the records files are gone after.
void expect_job_files_cut_alike(const BakePlan& plan, const std::string& dir) {
  const char* records[] = {"keys.records", "cells_g1.records", "cells_g2.records"};
  for (const char* r : records) EXPECT_FALSE(fs::exists(dir + "/" + r)) << r;
  auto table = plan_folder::build_table(plan.inputs);
  ASSERT_TRUE(table.ok()) << table.error().message;
  ASSERT_FALSE(table->block_cells.g1.empty() || table->block_cells.g2.empty());
  const std::string again = test::fresh_temp_dir("jobs_plan_keys");
  std::vector<BakePlan::Checksum> files;
  {
    PlanTable rows(again, plan.tile_m);
    ASSERT_TRUE(rows.add_all(table->scene).ok());
    ASSERT_TRUE(rows.add_cells(table->block_cells).ok());
    EXPECT_EQ(rows.features(), plan.features);
    ASSERT_TRUE(rows.write_job_files(plan, files, 2).ok());
    EXPECT_FALSE(rows.add_cell(0, table->block_cells.g1.front()).ok()) << "the cells are cut";
  }
  for (const char* r : records) EXPECT_FALSE(fs::exists(again + "/" + r)) << r;
  ASSERT_EQ(files.size(), 2 * plan.jobs());
  std::size_t keys = 0, cells = 0;
  for (std::size_t k = 0; k < plan.jobs(); ++k) {
    for (const char* file : {plan_folder::kKeysFile, plan_folder::kCellsFile}) {
      const std::string name = plan_folder::job_input(k, file);
      EXPECT_EQ(files[k + (file == plan_folder::kKeysFile ? 0 : plan.jobs())].path, name);
      const auto want = read_text_file(dir + "/" + name);
      const auto have = read_text_file(again + "/" + name);
      ASSERT_TRUE(want.ok() && have.ok()) << name;
      EXPECT_TRUE(*want == *have) << name << ", cut two files at a time";
    }
    keys +=
        (read_text_file(again + "/" + plan_folder::job_input(k, plan_folder::kKeysFile))->size() -
         16) /
        plan_folder::kKeyRecordBytes;
    auto job_cells = plan_folder::read_block_cells(
        again + "/" + plan_folder::job_input(k, plan_folder::kCellsFile));
    ASSERT_TRUE(job_cells.ok()) << job_cells.error().message;
    cells += job_cells->g1.size() + job_cells->g2.size();
  }
  EXPECT_GE(keys, plan.features) << "every feature in a job's keys at least";
  EXPECT_GE(cells, table->block_cells.g1.size() + table->block_cells.g2.size())
      << "every cell in a job's cells at least";
}

// The merged jobs are the single bake; so is the bake by jobs in one process (berann-bake
// --by-jobs: plan, jobs in turn, merge), which leaves no plan folder behind.
TEST_F(BakeJobsPack, MergedJobsAreTheSingleBakeByteForByte) {
  const auto single = test::files_under(inputs_->out_dir);
  ASSERT_GT(single.size(), 20u);
  // 3 jobs each in small batches of its cells; 7 in the batches the budget sizes (not under
  // AddressSanitizer: the same code again, four more imports at a sanitizer's pace).
#if defined(__SANITIZE_ADDRESS__)
  for (const std::size_t jobs : {std::size_t{3}}) {
#else
  for (const std::size_t jobs : {std::size_t{3}, std::size_t{7}}) {
#endif
    const std::string plan =
        planned("jobs_plan_" + std::to_string(jobs), jobs, 2, jobs == 3 ? 25.0 : 0.0);
    auto p = read_plan(plan);
    ASSERT_TRUE(p.ok()) << p.error().message;
    EXPECT_EQ(p->jobs(), jobs);
    const std::string out = test::fresh_temp_dir("jobs_merged_" + std::to_string(jobs));
    auto merged = merge_bake_jobs(plan, out, false);
    ASSERT_TRUE(merged.ok()) << merged.error().message;
    EXPECT_TRUE(merged->missing_jobs.empty());
    test::expect_same_pack(inputs_->out_dir, out, std::to_string(jobs) + " jobs");
    if (jobs == 3) expect_job_files_cut_alike(*p, plan);
    // Every job baked some of it (the cells are shared out by weight), each from its
    // region's share of the city, not the whole of it.
    if (jobs == 3) {
      for (std::size_t k = 0; k < jobs; ++k) {
        EXPECT_GT(std::distance(fs::directory_iterator(job_dir(plan, k) + "/tiles"),
                                fs::directory_iterator{}),
                  0)
            << "job " << k;
        auto manifest = read_text_file(job_dir(plan, k) + "/job.json");
        ASSERT_TRUE(manifest.ok());
        const auto held = nlohmann::json::parse(*manifest)["region_features"].get<std::size_t>();
        EXPECT_GT(held, 0u) << "job " << k;
        EXPECT_LT(held, 0.8 * double(p->features)) << "job " << k;
      }
    }
  }
#if !defined(__SANITIZE_ADDRESS__)  // the plan, jobs and merge again, as above
  BakeInputs in = *inputs_;
  in.out_dir = test::fresh_temp_dir("jobs_in_process") + "/pack";
  in.halo_m = kMinImportHaloM;
  auto baked = bake_by_jobs(in, 3);
  ASSERT_TRUE(baked.ok()) << baked.error().message;
  EXPECT_EQ(baked->jobs, 3u);
  EXPECT_EQ(baked->merge.tiles, test::files_under(inputs_->out_dir + "/tiles").size());
  test::expect_same_pack(inputs_->out_dir, in.out_dir, "by 3 jobs in one process");
  EXPECT_FALSE(fs::exists(in.out_dir + ".jobs"));
#endif
}

TEST(BakeJobs, ABakeByJobsNamesABadInputAndLeavesNoFolder) {
  EXPECT_EQ(jobs_for_budget(1240000, 2048.0), 4u);
  EXPECT_EQ(jobs_for_budget(1240000, 0.0), 1u);
  EXPECT_EQ(jobs_for_budget(0, 2048.0), 1u);
  EXPECT_EQ(jobs_for_budget(std::size_t{1} << 40, 1.0), 100000u);
  EXPECT_EQ(jobs_for_budget(400, 1.0), 2u);
  // An input the import refuses, once the plan's folder is made: named, the folder gone (a
  // trailing slash on the pack's folder names the same one).
  BakeInputs bad;
  const std::string dir = test::fresh_temp_dir("jobs_in_process_bad");
  bad.osm_path = dir + "/garbled.osm";
  ASSERT_TRUE(write_text_file(bad.osm_path, "<osm version=\"0.6\"><node id=\"1\" lat=").ok());
  bad.out_dir = dir + "/pack/";
  EXPECT_FALSE(bake_by_jobs_by_default(bad)) << "a small input is baked at once";
  auto refused = bake_by_jobs(bad, 2);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("garbled.osm"), std::string::npos)
      << refused.error().message;
  EXPECT_FALSE(fs::exists(dir + "/pack.jobs"));
  EXPECT_FALSE(fs::exists(dir + "/pack/.jobs"));
}

TEST_F(BakeJobsPack, TheMergeNamesWhatIsWrong) {
  const std::string plan = planned("jobs_plan_bad", 2);
  const std::string out = test::fresh_temp_dir("jobs_merged_bad");
  // A job that did not finish: named, and refused unless a partial pack is asked for.
  fs::rename(job_dir(plan, 1) + "/job.json", job_dir(plan, 1) + "/job.json.away");
  auto refused = merge_bake_jobs(plan, out, false);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("job 1 of 2 did not finish"), std::string::npos)
      << refused.error().message;
  auto partial = merge_bake_jobs(plan, out, true);
  ASSERT_TRUE(partial.ok()) << partial.error().message;
  EXPECT_EQ(partial->missing_jobs, std::vector<std::size_t>{1});
  fs::rename(job_dir(plan, 1) + "/job.json.away", job_dir(plan, 1) + "/job.json");
  auto whole = merge_bake_jobs(plan, out, false);
  ASSERT_TRUE(whole.ok()) << whole.error().message;
  EXPECT_LT(partial->tiles, whole->tiles);

  // Two jobs writing the same tile.
  auto job0 = read_text_file(job_dir(plan, 0) + "/job.json");
  auto job1 = read_text_file(job_dir(plan, 1) + "/job.json");
  ASSERT_TRUE(job0.ok() && job1.ok());
  nlohmann::json doubled = nlohmann::json::parse(*job1);
  doubled["tiles"].push_back(nlohmann::json::parse(*job0)["tiles"][0]);
  ASSERT_TRUE(write_text_file(job_dir(plan, 1) + "/job.json", doubled.dump()).ok());
  auto twice = merge_bake_jobs(plan, out, false);
  ASSERT_FALSE(twice.ok());
  EXPECT_NE(twice.error().message.find("was written by jobs 0 and 1"), std::string::npos)
      << twice.error().message;
  ASSERT_TRUE(write_text_file(job_dir(plan, 1) + "/job.json", *job1).ok());

  // A job index the plan does not have; a plan that is not one.
  auto beyond = run_bake_job(plan, 2);
  ASSERT_FALSE(beyond.ok());
  EXPECT_NE(beyond.error().message.find("the plan has 2 jobs"), std::string::npos);
  const std::string broken = test::fresh_temp_dir("jobs_plan_broken");
  ASSERT_TRUE(write_text_file(broken + "/plan.json", "{\"format\": \"berann-bake-plan\"}").ok());
  auto bad_plan = run_bake_job(broken, 0);
  ASSERT_FALSE(bad_plan.ok());
  EXPECT_NE(bad_plan.error().message.find("plan.json"), std::string::npos)
      << bad_plan.error().message;
}

// A bake meshed in batches of cells (on two threads) writes the pack the bake meshing the
// whole scene at once writes; a memory budget the import alone exceeds is a clear error.
TEST_F(BakeJobsPack, BatchesOfCellsWriteTheWholeScenesPack) {
  BakeInputs whole = *inputs_;
  whole.memory_budget_mb = 0.0;
  whole.out_dir = test::fresh_temp_dir("jobs_unbatched");
  auto w = bake(whole);
  ASSERT_TRUE(w.ok()) << w.error().message;
  EXPECT_EQ(w->batches, 0u);
  BakeInputs batched = *inputs_;
  batched.batch_weight = 40.0;
  batched.threads = 2;
  batched.out_dir = test::fresh_temp_dir("jobs_batched");
  auto b = bake(batched);
  ASSERT_TRUE(b.ok()) << b.error().message;
  EXPECT_GT(b->batches, 4u);
  EXPECT_EQ(b->pack.triangles, w->pack.triangles);
  EXPECT_EQ(b->report.get("loa:G1:cells"), w->report.get("loa:G1:cells"));
  EXPECT_EQ(b->report.summary(), w->report.summary());
  const auto a = test::files_under(whole.out_dir), c = test::files_under(batched.out_dir);
  ASSERT_EQ(a.size(), c.size());
  for (const auto& [name, bytes] : a) EXPECT_TRUE(c.at(name) == bytes) << name;
  // The default budget on this small city: batches, the same pack again.
  EXPECT_GT(test::files_under(inputs_->out_dir).size(), 0u);
  for (const auto& [name, bytes] : test::files_under(inputs_->out_dir))
    EXPECT_TRUE(a.at(name) == bytes) << name;

  BakeInputs tight = *inputs_;
  tight.memory_budget_mb = 1.0;
  tight.out_dir = test::fresh_temp_dir("jobs_tight");
  auto t = bake(tight);
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.error().message.find("memory budget 1 MiB: the import and the feature table alone"),
            std::string::npos)
      << t.error().message;
}

// The import keeps only what reaches within the halo of the route corridor: a narrow corridor
// through the city bakes the same pack as the whole import cut to it, from fewer objects.
TEST_F(BakeJobsPack, TheImportKeepsWhatReachesTheCorridor) {
  BakeInputs in = *inputs_;
  in.corridor_m = 60.0;
  in.halo_m = kMinImportHaloM;
  const std::string kept_dir = test::fresh_temp_dir("jobs_corridor_kept");
  in.out_dir = kept_dir;
  auto kept = bake(in);
  ASSERT_TRUE(kept.ok()) << kept.error().message;
  in.halo_m = 1e6;  // everything reaches
  in.out_dir = test::fresh_temp_dir("jobs_corridor_whole");
  auto whole = bake(in);
  ASSERT_TRUE(whole.ok()) << whole.error().message;
  EXPECT_GT(kept->report.get("outside_region"), 100u);
  EXPECT_EQ(whole->report.get("outside_region"), 0u);
  EXPECT_GT(kept->features, 20u);
  test::expect_same_pack(in.out_dir, kept_dir, "the corridor's reach");
}

// An input that changes between the plan and a job (or the merge) is caught by its checksum.
TEST_F(BakeJobsPack, AnInputChangedSinceThePlanIsRefused) {
  const std::string copy = test::fresh_temp_dir("jobs_changed_src");
  BakeInputs in = *inputs_;
  fs::copy_file(in.route_path, copy + "/route.gpx");
  in.route_path = copy + "/route.gpx";
  const std::string dir = test::fresh_temp_dir("jobs_changed");
  auto plan = plan_bake(in, 2, dir);
  ASSERT_TRUE(plan.ok()) << plan.error().message;
  ASSERT_TRUE(run_bake_job(dir, 0).ok());
  auto text = read_text_file(in.route_path);
  ASSERT_TRUE(text.ok());
  ASSERT_TRUE(write_text_file(in.route_path, *text + "\n").ok());
  auto job = run_bake_job(dir, 1);
  ASSERT_FALSE(job.ok());
  EXPECT_NE(job.error().message.find("route.gpx changed since the plan"), std::string::npos)
      << job.error().message;
  auto merged = merge_bake_jobs(dir, test::fresh_temp_dir("jobs_changed_out"), true);
  ASSERT_FALSE(merged.ok());
  EXPECT_NE(merged.error().message.find("changed since the plan"), std::string::npos);
  // So is a plan file cut short or written over since (the block cells, the feature table).
  ASSERT_TRUE(write_text_file(in.route_path, *text).ok());
  ASSERT_TRUE(run_bake_job(dir, 1).ok());
  const std::string cells_file = dir + "/inputs/job_1/cells.bin";
  auto cells = read_binary_file(cells_file);
  ASSERT_TRUE(cells.ok());
  fs::resize_file(cells_file, cells->size() - 3);
  expect_job_refused(dir, 1, "inputs/job_1/cells.bin is not the file the plan wrote");
  // A plan file whose checksum was written over too (plan.json edited): the error names the
  // file and the byte.
  const std::string keys = dir + "/inputs/job_1/keys.bin";
  const std::string garbage = std::string("BERANNJK") + std::string(8, '\x7f') + "short";
  ASSERT_TRUE(write_text_file(keys, garbage).ok());
  auto plan_text = read_text_file(dir + "/plan.json");
  ASSERT_TRUE(plan_text.ok());
  nlohmann::json edited = nlohmann::json::parse(*plan_text);
  auto sum = checksum_file(keys);
  ASSERT_TRUE(sum.ok());
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(sum->fnv1a64));
  for (auto& f : edited["files"])
    if (f["path"] == "inputs/job_1/keys.bin") f["bytes"] = sum->bytes, f["fnv1a64"] = hex;
  ASSERT_TRUE(write_text_file(dir + "/plan.json", edited.dump(2)).ok());
  ASSERT_TRUE(write_binary_file(cells_file, cells->data(), cells->size()).ok());
  expect_job_refused(dir, 1, "keys.bin: byte 16: features:");
  ASSERT_TRUE(write_text_file(dir + "/table/index.bin", "BERANNIX").ok());
  auto table = merge_bake_jobs(dir, test::fresh_temp_dir("jobs_changed_out"), true);
  ASSERT_FALSE(table.ok());
  EXPECT_NE(table.error().message.find("index.bin is not the file the plan wrote"),
            std::string::npos)
      << table.error().message;
}

// The plan holds what its corridor reaches in one process: a budget it could not keep is an
// error naming the ways out, not a budget silently passed.
TEST_F(BakeJobsPack, APlanOverItsBudgetIsAnError) {
  BakeInputs in = *inputs_;
  in.memory_budget_mb = 1.0;
  const std::string dir = test::fresh_temp_dir("jobs_budget");
  auto plan = plan_bake(in, 2, dir);
  ASSERT_FALSE(plan.ok());
  EXPECT_NE(plan.error().message.find("plan: memory budget 1 MiB: the import and the feature "
                                      "table took"),
            std::string::npos)
      << plan.error().message;
  EXPECT_NE(plan.error().message.find("--corridor-m"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir + "/plan.json"));
}

// A job reads its region's extract of the OSM input and its share of the plan's keys, block
// cells and sea: it runs with the input and the plan's feature table moved away (the merge,
// which checks every input, then names the input); an extract written over since is refused.
TEST_F(BakeJobsPack, AJobReadsItsExtractNotTheWholeInput) {
#if defined(__SANITIZE_ADDRESS__)
  // Five plans and their jobs at a sanitizer's pace; MergedJobsAreTheSingleBakeByteForByte and
  // the OsmExtracts tests run the extracts' code under the sanitizers.
  GTEST_SKIP() << "the checks of what a job reads run in the plain build";
#endif
  const std::string copy = test::fresh_temp_dir("jobs_extract_src");
  BakeInputs in = *inputs_;
  fs::copy_file(in.osm_path, copy + "/city.osm");
  in.osm_path = copy + "/city.osm";
  in.halo_m = kMinImportHaloM;
  const std::string whole = test::fresh_temp_dir("jobs_extract_whole");
  auto one = plan_bake(in, 1, whole);
  ASSERT_TRUE(one.ok()) << one.error().message;
  ASSERT_EQ(one->extract_objects.size(), 1u);
  const std::size_t all_ways = one->extract_objects[0][1];
  const std::string dir = test::fresh_temp_dir("jobs_extract");
  auto plan = plan_bake(in, 3, dir);
  ASSERT_TRUE(plan.ok()) << plan.error().message;
  ASSERT_TRUE(plan->extracts);
  ASSERT_EQ(plan->extract_objects.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_GT(plan->extract_objects[k][1], 0u) << "job " << k;
    EXPECT_LT(plan->extract_objects[k][1], 0.8 * double(all_ways)) << "job " << k;
  }
  // Nor the plan's feature table: its own keys (under 80 % of the features, 44 bytes each),
  // block cells and sea are in inputs/job_k/.
  for (std::size_t k = 0; k < 3; ++k)
    EXPECT_LT(double(fs::file_size(dir + "/inputs/job_" + std::to_string(k) + "/keys.bin")),
              0.8 * 44.0 * double(plan->features))
        << "job " << k;
  fs::rename(in.osm_path, copy + "/moved.osm");
  fs::rename(dir + "/table", dir + "/table.moved");
  for (std::size_t k = 0; k < 3; ++k) {
    auto r = run_bake_job(dir, k);
    ASSERT_TRUE(r.ok()) << r.error().message;
  }
  fs::rename(dir + "/table.moved", dir + "/table");
  const std::string out = test::fresh_temp_dir("jobs_extract_out");
  auto missing = merge_bake_jobs(dir, out, false);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("city.osm: cannot be read"), std::string::npos)
      << missing.error().message;
  fs::rename(copy + "/moved.osm", in.osm_path);
  auto merged = merge_bake_jobs(dir, out, false);
  ASSERT_TRUE(merged.ok()) << merged.error().message;
  test::expect_same_pack(inputs_->out_dir, out, "jobs from their extracts");
  ASSERT_TRUE(write_text_file(dir + "/inputs/job_1/extract.osm.pbf", "not an extract").ok());
  expect_job_refused(dir, 1, "inputs/job_1/extract.osm.pbf is not the file the plan");
  EXPECT_TRUE(run_bake_job(dir, 0).ok());  // another job's extract is not its business
  // A plan of more jobs than kMaxExtracts writes none: its jobs read the whole input.
  const std::string many = test::fresh_temp_dir("jobs_extract_many");
  auto wide = plan_bake(in, kMaxExtracts + 1, many);
  ASSERT_TRUE(wide.ok()) << wide.error().message;
  EXPECT_FALSE(wide->extracts);
  EXPECT_FALSE(fs::exists(many + "/inputs/job_0/extract.osm.pbf"));
  std::size_t busy = 0;  // the first job with cells
  while (busy < wide->jobs() && wide->cells_of(busy).parts.empty()) ++busy;
  ASSERT_LT(busy, wide->jobs());
  auto r = run_bake_job(many, busy);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_GT(r->features, 0u);
}

// Real data through the jobs, each holding its region: Monaco 2016 with the DEM (the far
// ground), its coastline (the sea assembled in the plan's frame) and a route corridor; and the
// Delft city model alone (read whole, then cut to each region). The merged packs are the
// single bakes byte for byte, and some job held at most `most` of the features (the halo is
// most of a small model's region).
void expect_jobs_are_the_single_bake(BakeInputs in, const std::string& name, std::size_t jobs,
                                     double most, std::vector<JobSummary>* summaries = nullptr,
                                     std::string* planned = nullptr) {
#if defined(__SANITIZE_ADDRESS__)
  // The synthetic city's jobs run the same code under the sanitizers; these real inputs, five
  // bakes each at a sanitizer's pace, are the plain build's.
  GTEST_SKIP() << "the real-data jobs run in the plain build (the same code as the synthetic "
                  "city's jobs)";
#endif
  in.threads = 1;
  in.preset_paths = shipped_preset_paths(test::source_dir());
  in.out_dir = test::fresh_temp_dir(name + "_single");
  auto single = bake(in);
  ASSERT_TRUE(single.ok()) << single.error().message;
  const std::string plan_dir = test::fresh_temp_dir(name + "_plan");
  if (planned != nullptr) *planned = plan_dir;
  auto plan = plan_bake(in, jobs, plan_dir);
  ASSERT_TRUE(plan.ok()) << plan.error().message;
  std::size_t least = SIZE_MAX;
  for (std::size_t k = 0; k < jobs; ++k) {
    auto r = run_bake_job(plan_dir, k);
    ASSERT_TRUE(r.ok()) << r.error().message;
    if (r->tiles > 0) least = std::min(least, r->features);
    if (summaries != nullptr) summaries->push_back(*r);
  }
  EXPECT_LT(double(least), most * double(plan->features)) << name;
  const std::string out = test::fresh_temp_dir(name + "_merged");
  ASSERT_TRUE(merge_bake_jobs(plan_dir, out, false).ok());
  test::expect_same_pack(in.out_dir, out, name);
}

TEST(BakeJobsRegion, MonacoWithItsTerrainAndSeaInJobs) {
  BERANN_REQUIRE_DATA(osm, "osm/monaco_2016-03-05.osm.pbf");
  BERANN_REQUIRE_DATA(dem, "dem/N43E007.hgt.zip");
  const std::string dir = test::fresh_temp_dir("jobs_monaco_route");
  ASSERT_TRUE(
      write_text_file(dir + "/route.gpx",
                      "<?xml version=\"1.0\"?><gpx version=\"1.1\" creator=\"t\"><trk>"
                      "<trkseg><trkpt lat=\"43.7310\" lon=\"7.4180\"/><trkpt lat=\"43.7370\" "
                      "lon=\"7.4260\"/><trkpt lat=\"43.7440\" lon=\"7.4330\"/></trkseg>"
                      "</trk></gpx>\n")
          .ok());
  BakeInputs in;
  in.osm_path = osm;
  in.dem_path = dem;
  in.route_path = dir + "/route.gpx";
  in.corridor_m = 500.0;
  in.halo_m = 100.0;
  std::string plan_dir;
  expect_jobs_are_the_single_bake(in, "jobs_monaco", 3, 0.75, nullptr, &plan_dir);
  if (IsSkipped()) return;
  // The sea was assembled once, in the plan: an extract holds only the coastlines that are
  // members of its multipolygons.
  auto plan = read_plan(plan_dir);
  ASSERT_TRUE(plan.ok()) << plan.error().message;
  std::uintmax_t sea_bytes = 0;
  for (std::size_t k = 0; k < 3; ++k)
    sea_bytes += fs::file_size(plan_dir + "/inputs/job_" + std::to_string(k) + "/sea.bin");
  EXPECT_GT(sea_bytes, 1000u);
  const LocalFrame frame(plan->origin);
  ImportReport report;
  auto whole = import_osm(osm, frame, report);
  ASSERT_TRUE(whole.ok()) << whole.error().message;
  EXPECT_GT(whole->coastlines.size(), 0u);
  OsmImportOptions on_ways;
  on_ways.locations_on_ways = true;
  for (std::size_t k = 0; k < 3; ++k) {
    auto cut = import_osm(plan_dir + "/inputs/job_" + std::to_string(k) + "/extract.osm.pbf", frame,
                          report, on_ways);
    ASSERT_TRUE(cut.ok()) << cut.error().message;
    // Only those that are some multipolygon's members (6, 6 and 2 of the 28).
    EXPECT_LT(cut->coastlines.size(), whole->coastlines.size() / 3) << "job " << k;
  }
  // A sea file written over since the plan is refused, naming it.
  ASSERT_TRUE(write_text_file(plan_dir + "/inputs/job_0/sea.bin", "BERANNSE").ok());
  expect_job_refused(plan_dir, 0, "inputs/job_0/sea.bin is not the file the plan wrote");
}

TEST(BakeJobsRegion, ACityModelInJobs) {
  BERANN_REQUIRE_DATA(delft, "citymodel/delft.city.json");
  BakeInputs in;
  in.city_model_paths = {delft};
  in.no_labels = true;
  in.tile_size_m = 50.0;  // a small model (300 m across): cells enough to share out
  in.halo_m = kMinImportHaloM;
  expect_jobs_are_the_single_bake(in, "jobs_delft", 6, 0.8);
}

// City models in three files a kilometre and a half apart (Delft, and some of its buildings
// moved east and north): a job reads only the files whose extent reaches into its region.
TEST(BakeJobsRegion, AJobReadsOnlyTheCityModelFilesReachingItsRegion) {
  BERANN_REQUIRE_DATA(delft, "citymodel/delft.city.json");
  const std::string dir = test::fresh_temp_dir("jobs_models_src");
  const nlohmann::json doc = test::read_delft(delft);
  BakeInputs in;
  in.city_model_paths = {delft};
  for (const auto& [name, offset] :
       {std::pair{"east", glm::dvec2(1500.0, 0.0)}, std::pair{"north", glm::dvec2(0.0, 1500.0)}}) {
    const std::string path = dir + "/" + name + ".city.json";
    ASSERT_TRUE(
        write_text_file(path, test::spread(doc, std::vector<glm::dvec2>(60, offset)).dump()).ok());
    in.city_model_paths.push_back(path);
  }
  in.no_labels = true;
  in.tile_size_m = 100.0;
  in.halo_m = kMinImportHaloM;
  std::vector<JobSummary> jobs;
  expect_jobs_are_the_single_bake(in, "jobs_models", 4, 0.8, &jobs);
  if (IsSkipped()) return;  // under the sanitizers (the helper's skip)
  ASSERT_EQ(jobs.size(), 4u);
  // A job of the south rows reads Delft and the east file, one of the north rows the north
  // file alone; a job of the rows between reads none (it meshes the flat ground there).
  std::set<std::size_t> skipped;
  for (const JobSummary& j : jobs) skipped.insert(j.city_models_skipped);
  EXPECT_TRUE(skipped.count(1)) << "no job skipped just the north file";
  EXPECT_TRUE(skipped.count(2)) << "no job read the north file alone";
  EXPECT_TRUE(skipped.count(3)) << "no job between read nothing";
  EXPECT_FALSE(skipped.count(0)) << "a job read every file";
}

// What a job matches its features to the plan's by holds their geometry: a building with a
// part fewer (inside the same bounds, at the same height, its centroid nearly where it was)
// is another shape; the same model gives the same shapes every time.
TEST(BakeJobsRegion, AFeatureShapeIsItsGeometry) {
  CityModel whole, fewer;
  Building b = test::box_building("b", 0, 0, 100, 20, 10);
  b.parts.push_back(test::box_building("p", 40, 5, 41, 6, 9).parts[0]);  // 1 m2, lower
  whole.buildings.push_back(b);
  b.parts.pop_back();
  fewer.buildings.push_back(b);
  SceneBuildOptions options;
  options.build_loas = false;
  ImportReport report;
  auto a = build_scene(whole, options, report), again = build_scene(whole, options, report);
  auto c = build_scene(fewer, options, report);
  ASSERT_TRUE(a.ok() && again.ok() && c.ok());
  ASSERT_EQ(a->feature_shapes.size(), a->features.size());
  const std::size_t id = a->features.size() - 1;  // the building, after the ground
  EXPECT_EQ(a->features[id].feature_class, FeatureClass::building);
  EXPECT_EQ(a->feature_shapes[id], again->feature_shapes[id]);
  EXPECT_NE(a->feature_shapes[id], c->feature_shapes[id]);
  EXPECT_EQ(a->feature_bounds[id].max, c->feature_bounds[id].max);
  // A region tests nothing against an empty or NaN rectangle, indexed or not.
  Region r;
  r.parts.push_back(Bounds2{glm::dvec2(0.0), glm::dvec2(10.0)});
  const double nan = std::nan("");
  for (int indexed = 0; indexed < 2; ++indexed) {
    if (indexed) r.index(5.0);
    EXPECT_FALSE(r.overlaps(Bounds2{}));
    EXPECT_FALSE(r.overlaps(Bounds2{{nan, 0.0}, {1.0, 1.0}}));
    EXPECT_TRUE(r.overlaps(Bounds2{glm::dvec2(9.0), glm::dvec2(1e300)}));
  }
}

// A job's region is its cells: the rectangles of its first row, the rows between and its last
// row, reaching without end across the plan's sides. Every point, inside the plan's rectangle
// or beyond it, lies in the region of the job that owns its cell, and in no other's (but on
// the borders they share).
TEST(BakeJobsRegion, AJobsCellsAreItsRowsRectangles) {
  BakePlan plan;
  plan.tile_m = 500.0;
  plan.ix0 = -1, plan.iy0 = -2, plan.columns = 7, plan.rows = 6;
  plan.starts = {0, 3, 6, 6, 20};  // job 2 has no cells
  EXPECT_TRUE(plan.cells_of(2).parts.empty());
  ASSERT_EQ(plan.cells_of(0).parts.size(), 1u);
  EXPECT_EQ(plan.cells_of(0).parts[0].max, glm::dvec2(1000.0, -500.0));
  EXPECT_LT(plan.cells_of(0).parts[0].min.x, -1e299);
  EXPECT_EQ(plan.cells_of(3).parts.size(), 3u);  // row 0's last cell, row 1, row 2's first 6
  for (double y = -3100.0; y < 3100.0; y += 97.0)
    for (double x = -2600.0; x < 5200.0; x += 89.0) {
      const int ix = int(std::floor(x / plan.tile_m)), iy = int(std::floor(y / plan.tile_m));
      const std::size_t owner = plan.job_of(ix, iy);
      for (std::size_t k = 0; k < plan.jobs(); ++k)
        EXPECT_EQ(plan.cells_of(k).overlaps(Bounds2{{x, y}, {x, y}}), k == owner)
            << x << "," << y << " job " << k;
    }
}

// A building whose parts lie farther from a job's cells than the halo: the job that meshes it
// from what its region holds (the outline, or some of the parts) has another centroid than
// the whole input gives, and says so, naming the building and the halo; with a halo that
// reaches the parts, the jobs are the single bake byte for byte.
TEST(BakeJobsRegion, ABuildingBeyondTheHaloIsAnErrorNamingIt) {
  const std::string dir = test::fresh_temp_dir("jobs_halo");
  const GeoPoint origin{45.0, 7.0, 0.0};
  const LocalFrame frame(origin);
  std::string nodes, ways;
  int next = 1;
  // A closed way around the rectangle, with its tags.
  const auto box = [&](int id, double x0, double y0, double x1, double y1, const char* tags) {
    const int first = next;
    for (const auto& [x, y] : {std::pair{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}) {
      const GeoPoint g = frame.to_geo({x, y, 0.0});
      char line[160];
      std::snprintf(line, sizeof line, "<node id=\"%d\" lat=\"%.9f\" lon=\"%.9f\"/>\n", next++,
                    g.lat_deg, g.lon_deg);
      nodes += line;
    }
    ways += "<way id=\"" + std::to_string(id) + "\">";
    for (int n = first; n < next; ++n) ways += "<nd ref=\"" + std::to_string(n) + "\"/>";
    ways += "<nd ref=\"" + std::to_string(first) + "\"/>" + tags + "</way>\n";
  };
  // 1.2 km long, its parts at its two ends: their centroid at x 664 m, the outline's at 600.
  box(100, 0, 0, 1200, 20, "<tag k=\"building\" v=\"yes\"/><tag k=\"height\" v=\"9\"/>");
  box(101, 0, 0, 100, 20, "<tag k=\"building:part\" v=\"yes\"/>");
  box(102, 1100, 0, 1200, 20, "<tag k=\"building:part\" v=\"yes\"/>");
  box(103, 1150, 0, 1200, 10, "<tag k=\"building:part\" v=\"yes\"/>");
  for (int c = -2; c <= 3; ++c)  // a small building in each cell of the row
    if (c != 1)
      box(200 + c, c * 500.0 + 200.0, 200, c * 500.0 + 210.0, 210,
          "<tag k=\"building\" v=\"yes\"/>");
  ASSERT_TRUE(write_text_file(
                  dir + "/city.osm",
                  "<?xml version=\"1.0\"?>\n<osm version=\"0.6\">\n" + nodes + ways + "</osm>\n")
                  .ok());
  ASSERT_TRUE(write_text_file(dir + "/route.gpx",
                              "<?xml version=\"1.0\"?><gpx version=\"1.1\" creator=\"t\"><trk>"
                              "<trkseg><trkpt lat=\"45.0\" lon=\"7.0\"/><trkpt lat=\"45.0\" "
                              "lon=\"7.001\"/></trkseg></trk></gpx>\n")
                  .ok());
  BakeInputs in;
  in.osm_path = dir + "/city.osm";
  in.route_path = dir + "/route.gpx";
  in.corridor_m = 3000.0;
  in.no_labels = true;
  in.no_loa = true;
  in.preset_paths = shipped_preset_paths(test::source_dir());
  in.threads = 1;
  in.out_dir = dir + "/single";
  ASSERT_TRUE(bake(in).ok());
  const auto run = [&](const std::string& name, double halo_m) -> Status {
    BakeInputs with = in;
    with.halo_m = halo_m;
    auto plan = plan_bake(with, 6, dir + "/" + name);
    if (!plan.ok()) return plan.error();
    EXPECT_EQ(plan->columns, 6);
    for (std::size_t k = 0; k < plan->jobs(); ++k)
      if (auto r = run_bake_job(dir + "/" + name, k); !r.ok()) return r.error();
    auto merged = merge_bake_jobs(dir + "/" + name, dir + "/" + name + "_pack", false);
    return merged.ok() ? ok_status() : Status(merged.error());
  };
  const Status near = run("near", kMinImportHaloM);
  ASSERT_FALSE(near.ok());
  EXPECT_NE(near.error().message.find("feature osm:way/100 (building"), std::string::npos)
      << near.error().message;
  EXPECT_NE(near.error().message.find("--halo-m"), std::string::npos);
  const Status far = run("far", 1200.0);
  ASSERT_TRUE(far.ok()) << far.error().message;
  test::expect_same_pack(in.out_dir, dir + "/far_pack", "a halo of the building's length");
  // A corridor width that is not a distance is refused, naming the option.
  BakeInputs no_width = in;
  no_width.corridor_m = std::nan("");
  auto refused = bake(no_width);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("--corridor-m"), std::string::npos);
  // Too small a halo is refused by the plan.
  BakeInputs tiny_halo = in;
  tiny_halo.halo_m = 10.0;
  auto tiny = plan_bake(tiny_halo, 2, dir + "/tiny");
  ASSERT_FALSE(tiny.ok());
  EXPECT_NE(tiny.error().message.find("--halo-m"), std::string::npos);
}

}  // namespace
}  // namespace berann::bake
