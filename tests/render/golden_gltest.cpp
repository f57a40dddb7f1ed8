// Golden image of the procedural city through the view-angle preset table. On a mismatch the
// actual frame and a diff image are written beside the build; BERANN_UPDATE_GOLDEN=1
// accepts the current frame as the new golden.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cstdlib>
#include <filesystem>
#include <string>

#include <berann/core/file_io.hpp>
#include <berann/scene/procedural_city.hpp>
#include <berann/view/follow_camera.hpp>
#include "render/gl_fixture.hpp"
#include "render/gl_program.hpp"
#include "support/test_data.hpp"

namespace berann::test {
namespace {

class GoldenGlTest : public GlTest {};

Image render_city(Renderer& renderer, double alpha) {
  const ProceduralCity city = build_procedural_city({});
  for (const Mesh& tile : city.tiles) renderer.upload(tile);
  auto set = panorama::load_preset_set(source_dir() + "/routes/presets/view_angle_table.json");
  EXPECT_TRUE(set.ok());
  FrameParams fp;
  fp.camera = place_follow_camera({-600.0, -52.0, 0.0}, 1.5707963267948966, Degrees(alpha),
                                  renderer.size());
  fp.config = panorama::interpolate(*set, Degrees(alpha));
  auto stats = renderer.draw(fp);
  EXPECT_TRUE(stats.ok()) << (stats.ok() ? "" : stats.error().message);
  return renderer.read_color();
}

TEST_F(GoldenGlTest, ProceduralCityMatchesGolden) {
  auto renderer = make_renderer(320, 180);
  ASSERT_TRUE(renderer);
  const Image actual = render_city(*renderer, 20.0);
  expect_golden(actual, BERANN_GOLDEN_DIR, BERANN_TEST_OUT_DIR, "procedural_city_20deg");
  // The frame is not trivially empty: sky on top, city below.
  const std::uint8_t* top = actual.pixel(160, 2);
  const std::uint8_t* bottom = actual.pixel(160, 170);
  EXPECT_NE(top[2], bottom[2]);
}

// The geometry pass in batches with a fence between (RendererOptions::software_batch_triangles,
// on llvmpipe here) draws the same frame as in one go.
TEST_F(GoldenGlTest, BatchedDrawsMatchTheFrameDrawnInOneGo) {
  auto draw = [](std::size_t batch_triangles) {
    RendererOptions o;
    o.size = {320, 180};
    o.software_batch_triangles = batch_triangles;
    auto renderer = Renderer::create(o);
    EXPECT_TRUE(renderer.ok()) << (renderer.ok() ? "" : renderer.error().message);
    return renderer.ok() ? render_city(**renderer, 20.0) : Image{};
  };
  const Image whole = draw(0);
  const Image batched = draw(500);
  ASSERT_GT(whole.width, 0);
  const ImageDiff d = compare_images(whole, batched, 0);
  EXPECT_EQ(d.differing_pixels, 0u);
}

// The map style's shading features are compiled in only where a palette turns them on (one
// program per set, built when a palette first asks for it): a renderer that switches palettes
// draws what one given only that palette draws, and the styled frame is not the plain one.
TEST_F(GoldenGlTest, PaletteSwitchesDrawWhatAFreshRendererDraws) {
  Palette styled = Palette::day();
  styled.tree_spacing_m = 6.0f;
  styled.trees = {0.2f, 0.5f, 0.2f};
  styled.hachure_spacing_m = 4.0f;
  styled.hachures = {0.3f, 0.3f, 0.3f};
  styled.flatten = 0.5f;
  styled.crease_strength = 0.3f;
  styled.shore_px = 2;
  styled.shore = {0.1f, 0.2f, 0.6f};
  auto frame_with = [](const Palette& palette, const Palette* then) {
    RendererOptions o;
    o.size = {320, 180};
    auto renderer = Renderer::create(o);
    EXPECT_TRUE(renderer.ok()) << (renderer.ok() ? "" : renderer.error().message);
    if (!renderer.ok()) return Image{};
    (*renderer)->set_palette(palette);
    if (then != nullptr) {
      render_city(**renderer, 20.0);
      (*renderer)->set_palette(*then);
    }
    return render_city(**renderer, 20.0);
  };
  const Palette plain = Palette::day();
  const Image styled_fresh = frame_with(styled, nullptr);
  const Image plain_fresh = frame_with(plain, nullptr);
  ASSERT_GT(styled_fresh.width, 0);
  EXPECT_EQ(compare_images(styled_fresh, frame_with(plain, &styled), 0).differing_pixels, 0u);
  EXPECT_EQ(compare_images(plain_fresh, frame_with(styled, &plain), 0).differing_pixels, 0u);
  EXPECT_GT(compare_images(plain_fresh, styled_fresh, 0).differing_pixels, 0u);
}

// A variant that does not build (here: the tree signatures' on this "driver") is reported
// once, not tried again frame after frame, and the pass draws on with the programs it has.
TEST_F(GoldenGlTest, AVariantThatFailsIsReportedOnceAndTheFrameDrawsWithoutIt) {
  const std::string_view real = embedded_shader("geometry.frag");
  const std::string broken =
      "#version 300 es\n#ifdef BERANN_TREES\n#error no trees here\n#endif\n" +
      std::string(real.substr(real.find('\n') + 1));
  const ShaderSourceOverride override("geometry.frag", broken);
  auto renderer = make_renderer(320, 180);
  ASSERT_TRUE(renderer);
  const Image plain = render_city(*renderer, 20.0);
  Palette trees = Palette::day();
  trees.tree_spacing_m = 6.0f;
  trees.trees = {0.2f, 0.5f, 0.2f};
  testing::internal::CaptureStderr();
  renderer->set_palette(trees);
  const Image first = render_city(*renderer, 20.0);
  renderer->set_palette(trees);
  const Image second = render_city(*renderer, 20.0);
  const std::string log = testing::internal::GetCapturedStderr();
  EXPECT_NE(log.find("no trees here"), std::string::npos) << log;
  EXPECT_EQ(log.find("no trees here"), log.rfind("no trees here"))
      << "reported more than once: " << log;
  EXPECT_EQ(compare_images(plain, first, 0).differing_pixels, 0u);
  EXPECT_EQ(compare_images(plain, second, 0).differing_pixels, 0u);
}

TEST_F(GoldenGlTest, CompareDetectsAChange) {
  Image a;
  a.width = a.height = 4;
  a.rgba.assign(64, 100);
  Image b = a;
  b.rgba[0] = 200;
  const ImageDiff d = compare_images(a, b, 12);
  EXPECT_EQ(d.differing_pixels, 1u);
  EXPECT_EQ(d.max_channel_delta, 100);
  EXPECT_EQ(d.diff.rgba[0], 255);
}

}  // namespace
}  // namespace berann::test
