// Baked packs, loaded by the runtime loader and drawn with the degressive preset at 1280x720:
// Monaco 2023 (real data) and the synthetic default city (with its DEM). Each frame is not
// empty and its feature ids include buildings, streets and water. Prints the median frame time
// (llvmpipe here: a sanity line, not a benchmark) and writes the frame as a PNG.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <map>

#include <berann/panorama/preset.hpp>
#include <berann/render/image.hpp>
#include <berann/scene/scene_pack.hpp>
#include <berann/view/follow_camera.hpp>
#include "../bake/bake_test_support.hpp"
#include "bake/bake_pipeline.hpp"
#include "bake/synth/synth_city.hpp"
#include "render/gl_fixture.hpp"
#include "support/test_data.hpp"

namespace berann::test {
namespace {

class SceneRenderGlTest : public GlTest {
 protected:
  // Bakes, loads, draws base + G0 looking along compass_rad over `target`; returns pixels per
  // feature class of the id buffer.
  std::map<FeatureClass, std::size_t> bake_and_draw(bake::BakeInputs in, const GeoPoint& target,
                                                    double compass_rad, const std::string& name,
                                                    const std::string& loa = "G0") {
    in.no_labels = true;
    in.preset_paths = bake::shipped_preset_paths(source_dir());
    in.out_dir = fresh_temp_dir(name + "_pack");
    auto baked = bake::bake(in);
    EXPECT_TRUE(baked.ok()) << (baked.ok() ? "" : baked.error().message);
    if (!baked.ok()) return {};
    LoadReport load_report;
    auto scene = load_scene_pack(in.out_dir, load_report);
    EXPECT_TRUE(scene.ok() && load_report.tiles_failed == 0);
    if (!scene.ok()) return {};
    auto renderer = make_renderer(1280, 720);
    if (!renderer) return {};
    for (const SceneTile& tile : scene->tiles) {
      if (tile.loaded && (tile.layer == kBaseLayer || tile.layer == loa))
        renderer->upload(tile.mesh);
    }
    auto presets = panorama::load_preset_set(source_dir() + "/routes/presets/degressive.json");
    EXPECT_TRUE(presets.ok());
    if (!presets.ok()) return {};
    const LocalFrame local(scene->origin);
    glm::dvec3 at = local.to_enu(target);
    FrameParams frame;
    frame.camera = place_follow_camera(at, compass_rad, Degrees{30.0}, {1280, 720});
    frame.config = panorama::interpolate(*presets, Degrees{30.0});
    std::vector<double> times;
    for (int i = 0; i < 5; ++i) {
      auto stats = renderer->draw(frame);
      EXPECT_TRUE(stats.ok());
      if (!stats.ok()) return {};
      times.push_back(stats->cpu_ms + stats->gpu_ms);
    }
    std::sort(times.begin(), times.end());
    const std::string png = fresh_temp_dir(name + "_frame") + "/" + name + "_degressive.png";
    EXPECT_TRUE(write_png(png, renderer->read_color()).ok());
    std::printf("%s 1280x720 degressive: %zu vertices, median frame %.1f ms, frame %s\n",
                name.c_str(), renderer->vertex_count(), times[times.size() / 2], png.c_str());
    std::map<FeatureClass, std::size_t> pixels;
    for (std::uint32_t id : renderer->read_feature_ids()) {
      if (id != 0 && id < scene->features.size()) ++pixels[scene->features[id].feature_class];
    }
    return pixels;
  }
};

std::size_t covered(const std::map<FeatureClass, std::size_t>& pixels) {
  std::size_t n = 0;
  for (const auto& [cls, count] : pixels) n += count;
  return n;
}

TEST_F(SceneRenderGlTest, MonacoDrawsBuildingsStreetsAndWater) {
  BERANN_REQUIRE_DATA(osm, "osm/monaco_2023-11-21.osm.pbf");
  bake::BakeInputs in;
  in.osm_path = osm;
  // Behind the port, looking north-east over Monte Carlo.
  auto pixels = bake_and_draw(in, {43.7340, 7.4210, 0.0}, 0.9, "monaco");
  EXPECT_GT(covered(pixels), 1280u * 720u / 2u) << "the frame is (nearly) empty";
  EXPECT_GT(pixels[FeatureClass::building], 1000u);
  EXPECT_GT(pixels[FeatureClass::street], 1000u);
  EXPECT_GT(pixels[FeatureClass::water], 1000u);
}

// The block cells (G1) and coarse cells (G2) draw in place of the buildings.
TEST_F(SceneRenderGlTest, MonacoLevelsOfAbstractionDraw) {
  BERANN_REQUIRE_DATA(osm, "osm/monaco_2023-11-21.osm.pbf");
  bake::BakeInputs in;
  in.osm_path = osm;
  for (const char* loa : {"G1", "G2"}) {
    auto pixels = bake_and_draw(in, {43.7340, 7.4210, 0.0}, 0.9, std::string("monaco_") + loa, loa);
    EXPECT_GT(pixels[FeatureClass::building], 20000u) << loa;
    EXPECT_GT(pixels[FeatureClass::street], 1000u) << loa;
  }
}

TEST_F(SceneRenderGlTest, DelftCityModelDraws) {
  BERANN_REQUIRE_DATA(delft, "citymodel/delft.city.json");
  bake::BakeInputs in;
  in.city_model_paths = {delft};
  auto pixels = bake_and_draw(in, {52.0122, 4.3658, 0.0}, 0.5, "delft");
  EXPECT_GT(pixels[FeatureClass::building], 20000u);
}

TEST_F(SceneRenderGlTest, DefaultSyntheticCityDrawsOnItsTerrain) {
  auto files = bake::write_synth_city(fresh_temp_dir("default_src"));
  ASSERT_TRUE(files.ok());
  bake::BakeInputs in = bake::synth_city_bake_inputs(*files);
  const bake::SynthOptions defaults;
  const LocalFrame city(defaults.center);
  // West of the river, looking east along the arterial.
  auto pixels = bake_and_draw(in, city.to_geo({-300.0, -250.0, 0.0}), 1.4, "default");
  EXPECT_GT(covered(pixels), 1280u * 720u / 2u);
  EXPECT_GT(pixels[FeatureClass::building], 1000u);
  EXPECT_GT(pixels[FeatureClass::street], 1000u);
  EXPECT_GT(pixels[FeatureClass::terrain], 1000u);
}

}  // namespace
}  // namespace berann::test
