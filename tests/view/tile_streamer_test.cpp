// Tile streaming without GL: which tiles the bent view and the look-ahead want and at which
// LoA, and the streamer's budgets, eviction, placeholders and failures, on a small pack
// written by the bake's pack writer (a 8 x 8 grid of 500 m cells: base, G0 and G2 per cell)
// and uploaded into a recording sink.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include <berann/core/check.hpp>
#include <berann/scene/scene_pack.hpp>
#include <berann/view/tile_streamer.hpp>
#include "support/grid_pack.hpp"

namespace berann {
namespace {

using test::kCells;
using test::kTileM;
using test::write_grid_pack;

class RecordingSink final : public TileSink {
 public:
  std::size_t upload(std::size_t tile, const Mesh& mesh, int loa) override {
    std::size_t slot = slots.size();
    if (!free.empty()) {
      slot = free.back();
      free.pop_back();
    } else {
      slots.emplace_back();
    }
    slots[slot] = {true, loa, mesh.origin_enu, tile};
    ++uploads;
    return slot;
  }
  void release(std::size_t slot) override {
    slots.at(slot).live = false;
    free.push_back(slot);
  }
  struct Slot {
    bool live = false;
    int loa = -1;
    glm::dvec3 origin{0.0};
    std::size_t tile = 0;
  };
  std::vector<Slot> slots;
  std::vector<std::size_t> free;
  std::size_t uploads = 0;
};

// The camera 30 m above (x, y), looking north at 20 degrees, with a bend from 300 m.
struct Frame {
  Camera camera;
  panorama::Deformation bend{panorama::BendFrame{}};
  TileView view;
  Frame(glm::dvec2 at, double compass_rad = 0.0) {
    camera.position_enu =
        glm::dvec3(at - 80.0 * glm::dvec2(std::sin(compass_rad), std::cos(compass_rad)), 30.0);
    camera.compass_rad = compass_rad;
    camera.view_angle = Degrees(20.0);
    camera.far_m = 3000.0;
    panorama::PanoramaConfig config;
    config.start_m = 300.0;
    config.end_m = 900.0;
    config.control_points = {{0.0, 0.0}, {0.3, 0.0}, {0.7, 0.15}, {1.0, 0.45}};
    bend.reset(config, panorama::BendFrame::from_compass(camera.position_enu, compass_rad, 0.0));
    view.camera = camera;
    view.deformation = &bend;
    view.target_enu = at;
    view.heading_enu = camera.forward();
  }
};

// The cells (ix, iy) of the tiles a choice wants, with their layers.
std::set<std::tuple<int, int, std::string>> wanted_cells(const Scene& scene,
                                                         const TileChoice& choice) {
  std::set<std::tuple<int, int, std::string>> out;
  for (const TileWant& w : choice.wants) {
    const SceneTile& t = scene.tiles[w.tile];
    out.insert({int(std::lround(t.mesh.origin_enu.x / kTileM)),
                int(std::lround(t.mesh.origin_enu.y / kTileM)), t.layer});
  }
  return out;
}

TEST(TileChoice, DefaultLoaIsTheNearOneUpToTheBendStartAndTheCoarsestBeyond) {
  struct Case {
    double ahead_min_m, coarse_from_m;
    std::size_t loa_count, near_loa;
    LoaSet expected;
  };
  const Case cases[] = {
      {0.0, -1.0, 3, 0, 0b001},    {299.0, -1.0, 3, 0, 0b001},  {300.0, -1.0, 3, 0, 0b100},
      {-500.0, -1.0, 3, 0, 0b001}, {150.0, 100.0, 3, 0, 0b100}, {50.0, 100.0, 3, 1, 0b010},
      {900.0, -1.0, 1, 0, 0b001},  {0.0, -1.0, 0, 0, 0},        {0.0, -1.0, 2, 5, 0b10},
  };
  for (const Case& c : cases) {
    TileReach reach;
    reach.ahead_min_m = c.ahead_min_m;
    reach.bend_start_m = 300.0;
    EXPECT_EQ(default_loa_choice(reach, c.loa_count, c.near_loa, c.coarse_from_m), c.expected)
        << c.ahead_min_m << " m ahead, " << c.loa_count << " LoAs";
  }
}

TEST(TileChoice, BentViewAndLookAheadChooseCellsNearestFirstAtTheirLoa) {
  const std::string dir = write_grid_pack("tile_choice");
  auto scene = load_scene_index(dir);
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  const TileCells cells(*scene);
  ASSERT_EQ(cells.cells().size(), std::size_t(kCells * kCells));
  EXPECT_EQ(cells.cell_size_m(), kTileM);
  const Frame f({1250.0, 1250.0});  // in cell (2, 2), looking north
  TileChoice choice;
  choose_tiles(cells, f.view, TileChoiceOptions{}, {}, choice);
  const auto wanted = wanted_cells(*scene, choice);
  // Under the car: base and G0, near, first.
  ASSERT_FALSE(choice.wants.empty());
  EXPECT_TRUE(choice.wants.front().near);
  EXPECT_TRUE(wanted.count({2, 2, "base"}) && wanted.count({2, 2, "G0"}));
  EXPECT_FALSE(wanted.count({2, 2, "G2"})) << "the near cell draws G0 only";
  // Far ahead, past the bend start: the coarse LoA only.
  EXPECT_TRUE(wanted.count({2, 4, "G2"}));
  EXPECT_FALSE(wanted.count({2, 4, "G0"})) << "the far city never costs G0 memory";
  EXPECT_FALSE(wanted.count({2, 7, "base"})) << "beyond the bent frustum's top";
  // Behind and far to the side: nothing.
  EXPECT_FALSE(wanted.count({2, 0, "base"}));
  EXPECT_FALSE(wanted.count({7, 0, "base"}));
  for (std::size_t i = 1; i < choice.wants.size(); ++i)
    EXPECT_LE(choice.wants[i - 1].priority_m, choice.wants[i].priority_m);
  // A route that turns east just ahead: the look-ahead wants the cells along it.
  RoutePolyline route;
  route.pos_enu = {{1250.0, 1250.0}, {1250.0, 1450.0}, {3950.0, 1450.0}};
  route.s_m = {0.0, 200.0, 2900.0};
  Frame turning({1250.0, 1250.0}, 0.0);
  turning.view.route = &route;
  turning.view.speed_mps = 30.0;  // 10 s: 300 m, at least min_lookahead_m = 400
  TileChoiceOptions narrow;
  narrow.near_radius_m = 10.0;
  narrow.margin_m = 20.0;
  choose_tiles(cells, turning.view, narrow, {}, choice);
  const auto along = wanted_cells(*scene, choice);
  EXPECT_TRUE(along.count({3, 2, "base"})) << "the route ahead, east of the frustum";
  EXPECT_FALSE(along.count({6, 2, "base"})) << "beyond the look-ahead";
  // A replaced LoA choice (the stylization zones') decides alone.
  const LoaChoice only_g2 = [](const TileReach&, std::size_t) { return LoaSet{0b10}; };
  choose_tiles(cells, f.view, TileChoiceOptions{}, only_g2, choice);
  for (const TileWant& w : choice.wants) EXPECT_NE(scene->tiles[w.tile].layer, "G0");
}

TEST(TileChoice, FarCellsGetTheFarGroundNearOnesTheFineBase) {
  // Cell (2, 2) holds the car (near); (2, 3) begins 330 m ahead of the camera, (2, 4) 830 m.
  const Frame f({1250.0, 1250.0});
  struct Case {
    double far_from_m;
    std::set<std::tuple<int, int, std::string>> bases;
  };
  const Case cases[] = {
      {600.0, {{2, 2, "base"}, {2, 3, "base"}, {2, 4, "base_far"}}},
      {200.0, {{2, 2, "base"}, {2, 3, "base_far"}, {2, 4, "base_far"}}},
      {0.0, {{2, 2, "base"}, {2, 3, "base"}, {2, 4, "base"}}},  // a pack without far ground
  };
  for (const Case& c : cases) {
    const std::string dir = write_grid_pack("tile_choice_far", c.far_from_m);
    auto scene = load_scene_index(dir);
    ASSERT_TRUE(scene.ok()) << scene.error().message;
    EXPECT_EQ(scene->far_base_from_m, c.far_from_m);
    const TileCells cells(*scene);
    TileChoice choice;
    TileChoiceOptions options;
    options.near_radius_m = 400.0;  // (2, 3) is near too: the fine base whatever its reach
    choose_tiles(cells, f.view, options, {}, choice);
    const auto near = wanted_cells(*scene, choice);
    EXPECT_TRUE(near.count({2, 3, "base"}) && !near.count({2, 3, "base_far"})) << c.far_from_m;
    choose_tiles(cells, f.view, TileChoiceOptions{}, {}, choice);
    const auto wanted = wanted_cells(*scene, choice);
    for (const auto& cell : c.bases) EXPECT_TRUE(wanted.count(cell)) << c.far_from_m;
    // One base variant per cell.
    std::set<std::pair<int, int>> seen;
    for (const auto& [ix, iy, layer] : wanted)
      if (is_base_layer(layer)) {
        EXPECT_TRUE(seen.insert({ix, iy}).second) << ix << ", " << iy;
      }
  }
}

struct Streaming {
  std::string dir;
  Scene scene;
  RecordingSink sink;
  std::unique_ptr<TileStreamer> streamer;
  Streaming(const std::string& name, TileStreamingOptions options, double far_from_m = 0.0)
      : dir(write_grid_pack(name, far_from_m)) {
    auto index = load_scene_index(dir);
    BERANN_CHECK(index.ok(), "the grid pack reads");
    scene = std::move(index).value();
    streamer = std::make_unique<TileStreamer>(dir, scene, std::move(options), sink);
  }
  // Frames until nothing is left to stream, at most `limit`.
  int settle(const TileView& view, int limit = 200) {
    for (int i = 0; i < limit; ++i) {
      streamer->update(view);
      if (!streamer->stats().streaming()) return i;
      streamer->wait_idle();
    }
    return limit;
  }
  std::size_t enabled_count() const {
    std::size_t n = 0;
    for (const std::uint8_t e : streamer->enabled()) n += e;
    return n;
  }
};

TEST(TileStreamer, NearTilesArriveInTheFirstFrameTheRestWithinTheUploadBudget) {
  TileStreamingOptions options;
  options.upload_bytes_per_frame = 1;  // one tile a frame beyond the near ones
  Streaming s("tile_first_frame", options);
  const Frame f({1250.0, 1250.0});
  s.streamer->update(f.view);
  const TileStats first = s.streamer->stats();
  EXPECT_GE(first.resident, 2u) << "base and G0 under the car";
  EXPECT_EQ(first.resident, first.uploaded);
  EXPECT_EQ(first.queued, 0u) << "the first frame draws on every core";
  EXPECT_GT(first.bytes_read, 0u);
  EXPECT_GE(first.read_ms, 0.0);
  EXPECT_EQ(s.streamer->terrain_at({1250.0, 1250.0}), 2.0) << "cell (2, 2)'s ground";
  EXPECT_FALSE(s.streamer->terrain_at({3900.0, 3900.0}).has_value());
  s.streamer->update(f.view);
  EXPECT_GT(s.streamer->stats().queued, 0u) << "the rest, from the second frame on";
  s.streamer->wait_idle();
  s.streamer->update(f.view);
  EXPECT_EQ(s.streamer->stats().uploaded, 1u) << "the per-frame budget";
  const int frames = s.settle(f.view);
  const TileStats done = s.streamer->stats();
  EXPECT_GT(frames, 3);
  EXPECT_EQ(done.resident, done.wanted);
  EXPECT_EQ(s.enabled_count(), done.wanted);
  EXPECT_EQ(done.failed, 0u);
  EXPECT_EQ(done.evicted, 0u);
  EXPECT_EQ(s.streamer->feature_bases().size(), s.scene.features.size());
}

TEST(TileStreamer, PrefetchedNearTilesAreAdoptedAndTheFirstFrameReadsNothing) {
  const std::string dir = write_grid_pack("tile_prefetch");
  auto index = load_scene_index(dir);
  ASSERT_TRUE(index.ok()) << index.error().message;
  Scene scene = std::move(index).value();
  const Frame f({1250.0, 1250.0});
  const double radius = TileChoiceOptions{}.near_radius_m;
  PrefetchedTiles near = prefetch_near_tiles(dir, scene, {1250.0, 1250.0}, radius);
  ASSERT_GE(near.size(), 2u) << "base and G0 under the car at least";
  // The first frame's near tiles come from the prefetch: with every tile file gone, it still
  // has them, and nothing failed.
  std::filesystem::remove_all(dir + "/tiles");
  RecordingSink sink;
  const std::size_t adopted = near.size();
  TileStreamer streamer(dir, scene, TileStreamingOptions{}, sink, 0, std::move(near));
  EXPECT_EQ(streamer.stats().prefetched, adopted);
  EXPECT_EQ(streamer.stats().decoded, adopted);
  streamer.update(f.view);
  EXPECT_GE(streamer.stats().resident, 2u);
  EXPECT_EQ(streamer.stats().near_missing, 0u);
  EXPECT_EQ(streamer.stats().failed + streamer.stats().retried, 0u) << "nothing read";
  EXPECT_EQ(streamer.terrain_at({1250.0, 1250.0}), 2.0) << "cell (2, 2)'s ground";
  // Prefetched tiles of another index are not used (a warning): the streamer reads its own.
  const std::string other = write_grid_pack("tile_prefetch_other");
  auto full = load_scene_index(other);
  ASSERT_TRUE(full.ok());
  Scene shorter = *full;
  shorter.tiles.pop_back();
  PrefetchedTiles wrong = prefetch_near_tiles(other, shorter, {1250.0, 1250.0}, radius);
  ASSERT_GT(wrong.size(), 0u);
  RecordingSink sink2;
  TileStreamer mismatched(other, *full, TileStreamingOptions{}, sink2, 0, std::move(wrong));
  EXPECT_EQ(mismatched.stats().prefetched, 0u);
  mismatched.update(f.view);
  EXPECT_GE(mismatched.stats().resident, 2u) << "read by the streamer itself";
}

TEST(TileStreamer, GpuBudgetEvictsTheLeastRecentlyWantedAndStaysWithinIt) {
  TileStreamingOptions options;
  options.gpu_budget_bytes = 32 * 1024;
  Streaming s("tile_lru", options);
  const Frame south({1250.0, 250.0});
  s.settle(south.view);
  const TileStats before = s.streamer->stats();
  EXPECT_LE(before.gpu_bytes, options.gpu_budget_bytes);
  // Drive north: the southern cells go, least recently wanted first, the budget holds.
  for (double y = 250.0; y <= 3750.0; y += 250.0) {
    const Frame f({1250.0, y});
    s.settle(f.view, 20);
    EXPECT_LE(s.streamer->stats().gpu_bytes, options.gpu_budget_bytes) << y;
    EXPECT_EQ(s.streamer->stats().near_missing, 0u) << y;
  }
  const TileStats after = s.streamer->stats();
  EXPECT_GT(after.evicted, 0u);
  std::size_t live = 0;
  for (const auto& slot : s.sink.slots) {
    live += slot.live;
    if (slot.live) {
      EXPECT_GE(slot.origin.y, 1000.0) << "a southern cell stayed resident";
    }
  }
  EXPECT_EQ(live, after.resident);
}

TEST(TileStreamer, CoarseTileStandsInUntilG0Arrives) {
  TileStreamingOptions options;
  options.coarse_from_m = 800.0;
  options.choice.near_radius_m = 100.0;
  Streaming s("tile_placeholder", options);
  const Frame far({1250.0, 750.0});  // cell (2, 3) begins 830 m ahead: coarse
  s.settle(far.view);
  // Closer: cell (2, 3) now wants G0, which the worker has not read on the first frame; its
  // G2 is drawn instead, then G0 replaces it.
  const Frame near({1250.0, 1250.0});
  s.streamer->update(near.view);
  const Scene& scene = s.scene;
  auto drawn_layers = [&](int ix, int iy) {
    std::set<std::string> layers;
    const auto enabled = s.streamer->enabled();
    for (std::size_t slot = 0; slot < enabled.size(); ++slot) {
      if (!enabled[slot]) continue;
      const auto& o = s.sink.slots[slot].origin;
      if (std::lround(o.x / kTileM) != ix || std::lround(o.y / kTileM) != iy) continue;
      layers.insert(s.sink.slots[slot].loa < 0 ? "base" : scene.loas[s.sink.slots[slot].loa].name);
    }
    return layers;
  };
  const std::set<std::string> first = drawn_layers(2, 3);
  EXPECT_EQ(first.count("G0") + first.count("G2"), 1u) << "one LoA of the cell, never both";
  s.settle(near.view);
  EXPECT_EQ(drawn_layers(2, 3), (std::set<std::string>{"base", "G0"}));
}

TEST(TileStreamer, OneBaseVariantStandsInForTheOtherNeverNeither) {
  TileStreamingOptions options;
  options.choice.near_radius_m = 100.0;
  Streaming s("tile_far_placeholder", options, 600.0);
  const Scene& scene = s.scene;
  // Which base variants of cell (ix, iy) are drawn.
  auto drawn_bases = [&](int ix, int iy) {
    std::set<std::string> layers;
    const auto enabled = s.streamer->enabled();
    for (std::size_t slot = 0; slot < enabled.size(); ++slot) {
      const SceneTile& t = scene.tiles[s.sink.slots[slot].tile];
      if (enabled[slot] && is_base_layer(t.layer) &&
          std::lround(t.mesh.origin_enu.x / kTileM) == ix &&
          std::lround(t.mesh.origin_enu.y / kTileM) == iy)
        layers.insert(t.layer);
    }
    return layers;
  };
  const Frame far({1250.0, 750.0});  // cell (2, 3) begins 830 m ahead: the far ground
  s.settle(far.view);
  EXPECT_EQ(drawn_bases(2, 3), std::set<std::string>{"base_far"});
  EXPECT_EQ(drawn_bases(2, 1), std::set<std::string>{"base"}) << "under the car";
  EXPECT_EQ(*s.streamer->terrain_at({1250.0, 1750.0}), 2.0 + test::kFarGroundLiftM)
      << "only the far ground is resident there";
  // Closer: (2, 3) wants its fine base, which the worker has not read yet; the far ground is
  // drawn meanwhile, then the fine one alone, and the heights prefer it.
  const Frame near({1250.0, 1250.0});
  s.streamer->update(near.view);
  EXPECT_EQ(drawn_bases(2, 3), std::set<std::string>{"base_far"});
  for (int i = 0; i < 200 && s.streamer->stats().streaming(); ++i) {
    s.streamer->wait_idle();
    s.streamer->update(near.view);
    EXPECT_EQ(drawn_bases(2, 3).size(), 1u) << "one of the two, never neither nor both";
  }
  EXPECT_EQ(drawn_bases(2, 3), std::set<std::string>{"base"});
  EXPECT_EQ(*s.streamer->terrain_at({1250.0, 1750.0}), 2.0);
}

TEST(TileStreamer, BrokenTileIsDrawnWithoutCountedAndRetriedOnce) {
  Streaming s("tile_broken", {});
  // Corrupt the G0 tile of cell (2, 2), under the car, keeping its size (scene.json's bytes
  // still match).
  std::string victim;
  for (const SceneTile& t : s.scene.tiles)
    if (t.layer == "G0" && std::lround(t.mesh.origin_enu.x) == 1000 &&
        std::lround(t.mesh.origin_enu.y) == 1000)
      victim = s.dir + "/" + t.file;
  ASSERT_EQ(victim, s.dir + "/tiles/G0_2_2.drc");
  {
    std::fstream f(victim, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(0);
    f.write("NOTDRACO", 8);
  }
  const Frame f({1250.0, 1250.0});
  s.settle(f.view);
  for (int i = 0; i < 10; ++i) s.settle(f.view);  // it is not tried a third time
  const TileStats st = s.streamer->stats();
  EXPECT_EQ(st.failed, 1u);
  EXPECT_EQ(st.retried, 1u);
  EXPECT_EQ(st.resident + 1, st.wanted) << "everything else is drawn";
  EXPECT_EQ(s.enabled_count(), st.resident);
}

TEST(TileStreamer, BudgetTooSmallForTheNearTilesKeepsTheNearestAndWarnsOnce) {
  TileStreamingOptions options;
  options.gpu_budget_bytes = 2100;  // the base and G0 tiles of one cell (400 + 1600 bytes)
  options.choice.near_radius_m = 600.0;
  Streaming s("tile_short", options);
  const Frame f({1250.0, 1250.0});
  testing::internal::CaptureStderr();
  s.settle(f.view, 20);
  s.settle(f.view, 20);
  const std::string log = testing::internal::GetCapturedStderr();
  const TileStats st = s.streamer->stats();
  EXPECT_GT(st.near_missing, 0u);
  EXPECT_LE(st.gpu_bytes, options.gpu_budget_bytes);
  EXPECT_NE(log.find("tile streaming: the GPU budget of 0.0 MiB is too small for the tiles near "
                     "the car"),
            std::string::npos)
      << log;
  std::size_t warnings = 0;
  for (std::size_t at = log.find("too small"); at != std::string::npos;
       at = log.find("too small", at + 1))
    ++warnings;
  EXPECT_EQ(warnings, 1u);
  // What is resident is the cell under the car.
  for (const auto& slot : s.sink.slots)
    if (slot.live) {
      EXPECT_EQ(slot.origin, glm::dvec3(1000.0, 1000.0, 2.0));
    }
}

}  // namespace
}  // namespace berann
