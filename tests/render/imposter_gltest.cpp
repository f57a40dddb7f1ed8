// The imposter pass on the GPU: occlusion probes answer hidden behind a wall and visible beside
// it (a frame or more later, never waited for), the imposter atlas holds a picture for a real
// source and none for an empty one, and an imposter quad is drawn over the frame.
#include <gtest/gtest.h>

#include <vector>

#include <GLES3/gl3.h>

#include <berann/render/renderer.hpp>
#include <berann/scene/procedural_city.hpp>
#include "render/gl_fixture.hpp"

namespace berann::test {
namespace {

class ImposterGlTest : public GlTest {};

TextQuad quad_at(glm::vec2 centre, float half, float depth, glm::vec2 uv_min = {},
                 glm::vec2 uv_max = {}) {
  TextQuad q;
  q.corner_px[0] = centre + glm::vec2(-half, half);
  q.corner_px[1] = centre + glm::vec2(half, half);
  q.corner_px[2] = centre + glm::vec2(half, -half);
  q.corner_px[3] = centre + glm::vec2(-half, -half);
  q.uv_min = uv_min;
  q.uv_max = uv_max;
  q.depth = depth;
  return q;
}

TEST_F(ImposterGlTest, ProbesSeeTheWallAndTheAtlasHoldsThePicture) {
  auto renderer = make_renderer(160, 120);
  ASSERT_TRUE(renderer);
  // A wall 40 m wide and 40 m high, 50 m north of the camera.
  Mesh wall;
  append_quad_grid(wall, glm::vec3(-20.0f, 50.0f, 0.0f), glm::vec3(40.0f, 0.0f, 0.0f),
                   glm::vec3(0.0f, 0.0f, 40.0f), 4, 4, 7, FeatureClass::building);
  renderer->upload(wall);
  FrameParams fp;
  fp.mode = BendMode::off;
  fp.camera.position_enu = {0.0, 0.0, 10.0};
  fp.camera.view_angle = Degrees(0.0);
  fp.camera.viewport = renderer->size();
  const Projector proj(fp.camera);
  const auto behind = proj.project({0.0, 80.0, 10.0});   // through the wall
  const auto beside = proj.project({40.0, 80.0, 10.0});  // past its east end
  ASSERT_TRUE(behind && beside);
  // The atlas: a box and an empty source.
  std::vector<ImposterSource> sources(2);
  sources[0].triangles = {glm::vec3(-3, -3, 0), glm::vec3(3, -3, 0),  glm::vec3(3, -3, 20),
                          glm::vec3(-3, -3, 0), glm::vec3(3, -3, 20), glm::vec3(-3, -3, 20)};
  sources[0].view_dir = {0.0f, 1.0f, -0.4f};
  const std::vector<ImposterCell> cells = renderer->set_imposter_sources(sources);
  ASSERT_EQ(cells.size(), 2u);
  EXPECT_TRUE(cells[0].ok);
  EXPECT_GT(cells[0].aspect, 0.15f);  // 6 m wide, 20 m high
  EXPECT_LT(cells[0].aspect, 0.6f);
  EXPECT_FALSE(cells[1].ok);
  // One imposter quad in the sky's corner, two probes.
  const TextQuad imposter = quad_at({20.0f, 20.0f}, 14.0f, 0.0f, cells[0].uv_min, cells[0].uv_max);
  const TextQuad probes[] = {quad_at(glm::vec2(*behind), 2.0f, float(behind->z)),
                             quad_at(glm::vec2(*beside), 2.0f, float(beside->z))};
  renderer->set_imposters({&imposter, 1}, probes);
  ProbeResult answer[2] = {ProbeResult::unknown, ProbeResult::unknown};
  for (int frame = 0; frame < 4; ++frame) {
    auto stats = renderer->draw(fp);
    ASSERT_TRUE(stats.ok()) << stats.error().message;
    EXPECT_EQ(stats->imposters, 1u);
    glFinish();
    answer[0] = renderer->imposter_probe(0);
    answer[1] = renderer->imposter_probe(1);
  }
  EXPECT_EQ(answer[0], ProbeResult::hidden);
  EXPECT_EQ(answer[1], ProbeResult::visible);
  EXPECT_EQ(renderer->imposter_probe(5), ProbeResult::unknown);  // no such slot
  // The imposter's picture over the sky: the wall's face in the imposter colour.
  const Image img = renderer->read_color();
  std::size_t drawn = 0;
  for (int y = 8; y < 32; ++y)
    for (int x = 8; x < 32; ++x) {
      const std::uint8_t* p = img.pixel(x, y);
      drawn += p[0] > p[2] + 40;  // warm, not the blue sky
    }
  EXPECT_GT(drawn, 40u);
}

}  // namespace
}  // namespace berann::test
