// Monaco 2023 baked into a pack, loaded by the runtime loader and drawn with the degressive
// preset at 1280x720: the frame is not empty and its feature ids include buildings, streets
// and water. Also prints the median frame time (llvmpipe here: not a benchmark, a sanity line).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <map>

#include "../bake/bake_test_support.hpp"
#include "bake/bake_pipeline.hpp"
#include "panorama/preset.hpp"
#include "render/follow_camera.hpp"
#include "render/gl_fixture.hpp"
#include "render/image.hpp"
#include "scene/scene_pack.hpp"
#include "support/test_data.hpp"

namespace berann::test {
namespace {

class SceneRenderGlTest : public GlTest {};

TEST_F(SceneRenderGlTest, MonacoDrawsBuildingsStreetsAndWater) {
  BERANN_REQUIRE_DATA(osm, "osm/monaco_2023-11-21.osm.pbf");
  bake::BakeInputs in;
  in.osm_path = osm;
  in.no_labels = true;
  in.preset_paths = bake::shipped_preset_paths(source_dir());
  in.out_dir = fresh_temp_dir("monaco_render_pack");
  auto baked = bake::bake(in);
  ASSERT_TRUE(baked.ok()) << baked.error().message;
  LoadReport load_report;
  auto scene = load_scene_pack(in.out_dir, load_report);
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  ASSERT_EQ(load_report.tiles_failed, 0u);

  auto renderer = make_renderer(1280, 720);
  ASSERT_TRUE(renderer);
  for (const SceneTile& tile : scene->tiles) {
    if (tile.loaded && (tile.layer == kBaseLayer || tile.layer == "G0")) renderer->upload(tile.mesh);
  }
  auto presets = panorama::load_preset_set(source_dir() + "/routes/presets/degressive.json");
  ASSERT_TRUE(presets.ok()) << presets.error().message;
  FrameParams frame;
  // Behind the port, looking north-east over Monte Carlo.
  const LocalFrame local(scene->origin);
  const glm::dvec3 target = local.to_enu({43.7340, 7.4210, 0.0});
  frame.camera = chase_camera(target, 0.9, Degrees{30.0}, {1280, 720});
  frame.config = panorama::interpolate(*presets, Degrees{30.0});
  std::vector<double> times;
  for (int i = 0; i < 5; ++i) {
    auto stats = renderer->draw(frame);
    ASSERT_TRUE(stats.ok()) << stats.error().message;
    times.push_back(stats->cpu_ms + stats->gpu_ms);
  }
  std::sort(times.begin(), times.end());
  std::printf("monaco 1280x720 degressive: %zu vertices uploaded, median frame %.1f ms\n",
              renderer->vertex_count(), times[times.size() / 2]);

  const std::string png = fresh_temp_dir("monaco_render_frame") + "/monaco_degressive.png";
  EXPECT_TRUE(write_png(png, renderer->read_color()).ok());
  std::printf("frame written to %s\n", png.c_str());

  std::map<FeatureClass, std::size_t> pixels;
  std::size_t covered = 0;
  for (std::uint32_t id : renderer->read_feature_ids()) {
    if (id == 0 || id >= scene->features.size()) continue;
    ++covered;
    ++pixels[scene->features[id].feature_class];
  }
  EXPECT_GT(covered, 1280u * 720u / 10u) << "the frame is (nearly) empty";
  EXPECT_GT(pixels[FeatureClass::building], 1000u);
  EXPECT_GT(pixels[FeatureClass::street], 1000u);
  EXPECT_GT(pixels[FeatureClass::water], 1000u);
}

}  // namespace
}  // namespace berann::test
