// Per-feature styles reach the GPU by feature id, without re-uploading meshes: a lowered
// building covers fewer pixels and its top comes down toward its base; a faded one takes the
// palette's fade colour; ids without a style, and the overlays above the count, are untouched.
#include <gtest/gtest.h>

#include <vector>

#include <berann/render/palette.hpp>
#include <berann/scene/procedural_city.hpp>
#include <berann/view/follow_camera.hpp>
#include "render/gl_fixture.hpp"

namespace berann::test {
namespace {

class FeatureStyleGlTest : public GlTest {};

// A 40 m cube (feature 1, class building) on a ground plate (feature 2) standing on z = 5.
Mesh tower_scene() {
  Mesh m;
  m.origin_enu = {0.0, 0.0, 5.0};
  append_quad_grid(m, {-200, -200, 0}, {400, 0, 0}, {0, 400, 0}, 4, 4, 2, FeatureClass::ground);
  const float s = 20.0f, h = 40.0f;
  append_quad_grid(m, {-s, -s, 0}, {0, 2 * s, 0}, {0, 0, h}, 2, 2, 1, FeatureClass::building);
  append_quad_grid(m, {s, -s, 0}, {0, 0, h}, {0, 2 * s, 0}, 2, 2, 1, FeatureClass::building);
  append_quad_grid(m, {-s, -s, 0}, {0, 0, h}, {2 * s, 0, 0}, 2, 2, 1, FeatureClass::building);
  append_quad_grid(m, {-s, s, 0}, {2 * s, 0, 0}, {0, 0, h}, 2, 2, 1, FeatureClass::building);
  append_quad_grid(m, {-s, -s, h}, {2 * s, 0, 0}, {0, 2 * s, 0}, 2, 2, 1, FeatureClass::building);
  return m;
}

struct Coverage {
  std::size_t pixels = 0;
  int top_row = 1 << 30;  // the highest screen row of the tower
};

Coverage draw(Renderer& r) {
  FrameParams fp;
  fp.camera = place_follow_camera({0.0, 0.0, 5.0}, 0.0, Degrees(20.0), r.size());
  fp.mode = BendMode::off;
  EXPECT_TRUE(r.draw(fp).ok());
  Coverage c;
  const std::vector<std::uint32_t> ids = r.read_feature_ids();
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (ids[i] != 1) continue;
    ++c.pixels;
    c.top_row = std::min(c.top_row, static_cast<int>(i / r.size().x));
  }
  return c;
}

TEST_F(FeatureStyleGlTest, HeightScaleAndFadeByFeatureId) {
  auto r = make_renderer(320, 180);
  ASSERT_TRUE(r);
  r->upload(tower_scene());
  const Coverage plain = draw(*r);
  ASSERT_GT(plain.pixels, 500u);

  const std::vector<float> bases = {0.0f, 5.0f, 5.0f};
  r->set_feature_bases(bases);
  const Coverage unstyled = draw(*r);  // bases alone change nothing
  EXPECT_EQ(unstyled.pixels, plain.pixels);

  std::vector<FeatureStyle> styles(3);
  styles[1].height_scale = 0.25f;
  r->set_feature_styles(styles);
  const Coverage lowered = draw(*r);
  EXPECT_LT(lowered.pixels, plain.pixels * 6 / 10);
  EXPECT_GT(lowered.top_row, plain.top_row + 10);

  styles[1] = FeatureStyle{1.0f, 1.0f};
  r->set_feature_styles(styles);
  const Coverage faded = draw(*r);
  EXPECT_EQ(faded.pixels, plain.pixels);
  const Image img = r->read_color();
  const std::vector<std::uint32_t> ids = r->read_feature_ids();
  const glm::vec3 fade = Palette::day().fade;
  std::size_t checked = 0;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (ids[i] != 1) continue;
    // Interior pixels (edges darken at id changes): the fade colour.
    const int x = static_cast<int>(i % 320), y = static_cast<int>(i / 320);
    if (x + 1 >= 320 || y == 0 || ids[i + 1] != 1 || ids[i - 320] != 1) continue;
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(img.rgba[4 * i + k], fade[k] * 255.0f, 2.0f) << "pixel " << i;
    if (++checked > 200) break;
  }
  EXPECT_GT(checked, 100u);

  // No bases: styling off again (the count is 0), the tower as drawn at first.
  r->set_feature_bases({});
  EXPECT_EQ(draw(*r).pixels, plain.pixels);
}

// A released mesh is no longer drawn and its vertices no longer counted; the next upload
// reuses its index (tiles streamed in and out keep the mesh table small).
TEST_F(FeatureStyleGlTest, ReleasedMeshesAreNotDrawnAndTheirSlotIsReused) {
  auto r = make_renderer(320, 180);
  ASSERT_TRUE(r);
  const std::size_t tower = r->upload(tower_scene());
  const std::size_t vertices = r->vertex_count();
  ASSERT_GT(draw(*r).pixels, 500u);
  r->release(tower);
  r->release(tower);  // twice: nothing more happens
  EXPECT_EQ(r->vertex_count(), 0u);
  EXPECT_EQ(draw(*r).pixels, 0u);
  EXPECT_EQ(r->upload(tower_scene(), 1), tower);
  EXPECT_EQ(r->vertex_count(), vertices);
  EXPECT_GT(draw(*r).pixels, 500u);
}

// An overlay behind the tower shows through it (blended) in the colour, never in the ids.
TEST_F(FeatureStyleGlTest, HiddenOverlaysShowThroughInColourOnly) {
  Image images[2];
  std::vector<std::uint32_t> ids[2];
  for (int k = 0; k < 2; ++k) {
    RendererOptions o;
    o.size = {320, 180};
    o.overlay_xray_alpha = k == 0 ? 0.0f : 0.5f;
    auto r = Renderer::create(o);
    ASSERT_TRUE(r.ok());
    (*r)->upload(tower_scene());
    Mesh ribbon;  // 8 m wide, on the ground behind the tower, across the view
    ribbon.origin_enu = {0.0, 0.0, 5.2};
    append_quad_grid(ribbon, {-100, 40, 0}, {200, 0, 0}, {0, 8, 0}, 20, 1, 0xFFFFFF02u,
                     FeatureClass::route);
    (*r)->set_overlay((*r)->add_overlay(), ribbon);
    FrameParams fp;
    fp.camera = place_follow_camera({0.0, 0.0, 5.0}, 0.0, Degrees(20.0), (*r)->size());
    fp.mode = BendMode::off;
    ASSERT_TRUE((*r)->draw(fp).ok());
    images[k] = (*r)->read_color();
    ids[k] = (*r)->read_feature_ids();
  }
  EXPECT_EQ(ids[0], ids[1]) << "the x-ray never changes the ids";
  std::size_t route_px = 0, tinted = 0;
  for (std::size_t i = 0; i < ids[0].size(); ++i) {
    route_px += ids[0][i] == 0xFFFFFF02u;
    if (ids[0][i] != 1) continue;  // the tower's pixels: tinted where the ribbon is behind
    const int db = int(images[1].rgba[4 * i + 2]) - int(images[0].rgba[4 * i + 2]);
    const int dr = int(images[1].rgba[4 * i]) - int(images[0].rgba[4 * i]);
    tinted += db > 10 && dr < 0;  // toward the route's blue
  }
  EXPECT_GT(route_px, 100u) << "the ribbon beside the tower is visible as itself";
  EXPECT_GT(tinted, 30u) << "the ribbon behind the tower shows through it";
}

}  // namespace
}  // namespace berann::test
