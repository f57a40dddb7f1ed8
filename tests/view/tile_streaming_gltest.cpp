// Tile streaming through the NavigationView (EGL surfaceless) on the small grid pack
// (tests/support/grid_pack.hpp): the cell under the car is drawn in the first frame, the rest
// arrive over the next frames within the upload budget, far cells only as their coarse LoA,
// and a corrupt tile is drawn without, counted and retried once.
#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include <berann/panorama/preset.hpp>
#include <berann/view/navigation_view.hpp>
#include "render/gl_fixture.hpp"
#include "support/grid_pack.hpp"
#include "support/test_data.hpp"

namespace berann::test {
namespace {

class TileStreamingGlTest : public GlTest {
 protected:
  std::unique_ptr<NavigationView> make_view(const TileStreamingOptions& tiles) {
    ViewOptions o;
    o.size = {320, 180};
    auto set = panorama::load_preset_set(source_dir() + "/routes/presets/view_angle_table.json");
    EXPECT_TRUE(set.ok());
    if (!set.ok()) return nullptr;
    o.presets = *set;
    o.tiles = tiles;
    auto view = NavigationView::create(*device_, o);
    EXPECT_TRUE(view.ok()) << (view.ok() ? "" : view.error().message);
    return view.ok() ? std::move(view).value() : nullptr;
  }
  // The grid features the last frame shows: (cell x, cell y, k) with k 0 terrain, 1..4 G0, 5 G2.
  static std::set<std::tuple<int, int, int>> drawn(const NavigationView& view) {
    std::set<std::tuple<int, int, int>> out;
    for (const std::uint32_t id : view.read_feature_ids()) {
      if (id == 0 || id > std::uint32_t(6 * kCells * kCells)) continue;
      const int c = int(id - 1) / 6;
      out.insert({c % kCells, c / kCells, int(id - 1) % 6});
    }
    return out;
  }
  static bool shows(const std::set<std::tuple<int, int, int>>& d, int ix, int iy, bool g0) {
    for (int k = g0 ? 1 : 5; k <= (g0 ? 4 : 5); ++k)
      if (d.count({ix, iy, k})) return true;
    return false;
  }
};

TEST_F(TileStreamingGlTest, NearCellsInTheFirstFrameTheRestStreamInFarCellsCoarse) {
  const std::string pack = write_grid_pack("stream_view");
  TileStreamingOptions tiles;
  tiles.upload_bytes_per_frame = 1;  // one tile a frame beyond the near ones
  auto view = make_view(tiles);
  ASSERT_TRUE(view);
  ASSERT_TRUE(view->load_scene_pack(pack).ok());
  EXPECT_EQ(view->ground_height_at({1250.0, 1250.0}), 2.0) << "cell (2, 2)'s ground, read now";
  view->set_target({1250.0, 1250.0, 2.0}, 0.0, 10.0);
  view->set_view_angle_override(Degrees(30.0));
  auto first = view->render_frame(0.0);
  ASSERT_TRUE(first.ok()) << first.error().message;
  EXPECT_GE(first->tiles.resident, 2u);
  EXPECT_EQ(first->tiles.queued, 0u) << "the first frame draws on every core";
  EXPECT_TRUE(shows(drawn(*view), 2, 2, true)) << "the buildings under the car, first frame";
  std::size_t frames = 1;
  TileStats last = first->tiles;
  for (; frames < 400 && (last.streaming() || last.resident < last.wanted); ++frames) {
    auto stats = view->render_frame(frames / 30.0);
    ASSERT_TRUE(stats.ok());
    if (frames == 1) {
      EXPECT_GT(stats->tiles.queued, 0u) << "the rest, from the second frame";
    }
    EXPECT_LE(stats->tiles.uploaded, 1u) << "the per-frame budget, frame " << frames;
    last = stats->tiles;
  }
  EXPECT_EQ(last.resident, last.wanted) << frames << " frames";
  EXPECT_GT(frames, 3u);
  const auto d = drawn(*view);
  EXPECT_TRUE(shows(d, 2, 4, false)) << "a far cell, coarse";
  EXPECT_FALSE(shows(d, 2, 4, true)) << "a far cell never as G0";
  EXPECT_TRUE(shows(d, 2, 2, true));
}

TEST_F(TileStreamingGlTest, CorruptTileIsDrawnWithoutCountedAndRetriedOnce) {
  const std::string pack = write_grid_pack("stream_view_broken");
  std::ofstream(pack + "/tiles/G0_2_2.drc", std::ios::binary | std::ios::in | std::ios::out)
      .write("NOTDRACO", 8);
  TileStreamingOptions tiles;
  tiles.synchronous = true;
  auto view = make_view(tiles);
  ASSERT_TRUE(view);
  ASSERT_TRUE(view->load_scene_pack(pack).ok());
  view->set_target({1250.0, 1250.0, 2.0}, 0.0, 10.0);
  view->set_view_angle_override(Degrees(30.0));
  testing::internal::CaptureStderr();
  ViewFrameStats stats;
  for (int i = 0; i < 5; ++i) {
    auto frame = view->render_frame(i / 30.0);
    ASSERT_TRUE(frame.ok());
    stats = *frame;
  }
  const std::string log = testing::internal::GetCapturedStderr();
  EXPECT_EQ(stats.tiles.failed, 1u);
  EXPECT_EQ(stats.tiles.retried, 1u);
  EXPECT_EQ(stats.tiles.resident + 1, stats.tiles.wanted);
  EXPECT_NE(log.find("G0_2_2.drc: not a valid Draco mesh (no DRACO header); retrying once"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("G0_2_2.drc: not a valid Draco mesh (no DRACO header); drawn without it"),
            std::string::npos)
      << log;
  const auto d = drawn(*view);
  EXPECT_FALSE(shows(d, 2, 2, true)) << "the broken tile is not drawn";
  EXPECT_TRUE(d.count({2, 2, 0})) << "its cell's ground is";
  std::size_t other_buildings = 0;
  for (const auto& [ix, iy, k] : d) other_buildings += k > 0 && (ix != 2 || iy != 2);
  EXPECT_GT(other_buildings, 0u) << "the rest of the city is";
}

}  // namespace
}  // namespace berann::test
