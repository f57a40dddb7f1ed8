// The draw list on the CPU: culled with bent bounds, near to far, empty meshes skipped,
// storage kept between frames.
#include <berann/render/draw_list.hpp>

#include <gtest/gtest.h>

#include <berann/panorama/preset.hpp>
#include <berann/view/follow_camera.hpp>

#include "support/test_data.hpp"

namespace berann {
namespace {

Aabb box_at(double x, double y, double h = 20.0) {
  return {{x - 10.0, y - 10.0, 0.0}, {x + 10.0, y + 10.0, h}};
}

struct Frame {
  Camera camera;
  panorama::Deformation bend{panorama::BendFrame{}};
};

// Looking north from (0, -300) at 10 degrees, with the degressive presets.
Frame frame(bool bent) {
  Frame f;
  f.camera = place_follow_camera({0.0, 0.0, 0.0}, 0.0, Degrees(10.0), {1280, 720});
  const auto bf = panorama::BendFrame::from_compass(f.camera.position_enu, 0.0, 0.0);
  if (bent) {
    auto set = panorama::load_preset_set(test::source_dir() + "/routes/presets/degressive.json");
    EXPECT_TRUE(set.ok());
    f.bend.reset(panorama::interpolate(*set, Degrees(10.0)), bf);
  } else {
    f.bend.reset_identity(bf);
  }
  return f;
}

TEST(DrawList, NearToFarAndEmptyMeshesSkipped) {
  const Frame f = frame(true);
  const std::vector<Aabb> bounds = {box_at(0, 450), box_at(0, 100), Aabb{{1, 1, 1}, {0, 0, 0}},
                                    box_at(30, 250)};
  DrawList list;
  list.build(bounds, f.bend, f.camera, true);
  ASSERT_EQ(list.items().size(), 3u);
  EXPECT_EQ(list.items()[0].mesh, 1u);
  EXPECT_EQ(list.items()[1].mesh, 3u);
  EXPECT_EQ(list.items()[2].mesh, 0u);
  EXPECT_EQ(list.culled(), 0u);
  EXPECT_LT(list.items()[0].distance2_m2, list.items()[1].distance2_m2);
}

// Ground meshes (flat: streets, water, terrain) come after every mesh that stands up, each
// group near to far, so early depth rejects the ground the buildings hide; a mask shorter than
// the bounds leaves the rest standing.
TEST(DrawList, GroundAfterWhatStandsOnItEachNearToFar) {
  const Frame f = frame(true);
  const std::vector<Aabb> bounds = {box_at(0, 450), box_at(0, 100, 0.0), box_at(30, 250),
                                    box_at(0, 300, 0.0), box_at(0, 50)};
  const std::vector<std::uint8_t> ground = {0, 1, 0, 1};
  DrawList list;
  list.build(bounds, f.bend, f.camera, true, {}, {}, {}, ground);
  ASSERT_EQ(list.items().size(), 5u);
  const std::size_t order[] = {4, 2, 0, 1, 3};
  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_EQ(list.items()[k].mesh, order[k]) << k;
    EXPECT_EQ(list.items()[k].ground, k >= 3) << k;
  }
}

// A mesh the view leaves out (another LoA, not resident) is neither drawn nor counted as
// culled; a mask shorter than the bounds leaves the rest enabled.
TEST(DrawList, DisabledMeshesLeftOut) {
  const Frame f = frame(true);
  const std::vector<Aabb> bounds = {box_at(0, 450), box_at(0, 100), box_at(30, 250)};
  const std::vector<std::uint8_t> enabled = {1, 0};
  DrawList list;
  list.build(bounds, f.bend, f.camera, true, enabled);
  ASSERT_EQ(list.items().size(), 2u);
  EXPECT_EQ(list.items()[0].mesh, 2u);
  EXPECT_EQ(list.items()[1].mesh, 0u);
  EXPECT_EQ(list.culled(), 0u);
}

// With zones (G0 to 200 m ahead, blend +-20 m, G1 beyond): a LoA mesh is listed only where a
// zone of its LoA reaches its box, drawn whole inside one zone's core and with the screen door
// where its box reaches a blend; a mesh holding overridden features (enabled 2) is listed
// anywhere, zoned; meshes without a LoA are drawn whole, as without zones.
TEST(DrawList, ZonesListEachLoaWhereItsZoneReaches) {
  const Frame f = frame(true);
  panorama::StylizationZones z;
  z.count = 2;
  z.loa = {0, 1};
  z.edge_m[0] = 200.0;
  z.half_blend_m[0] = 20.0;
  const double cam_y = f.camera.position_enu.y;  // looking north: distance ahead = y - cam_y
  auto ahead = [&](double d) { return box_at(0, cam_y + d); };  // spans d -10 .. d +10
  const std::vector<Aabb> bounds = {ahead(100), ahead(100), ahead(200), ahead(200),
                                    ahead(400), ahead(400), ahead(400), ahead(100)};
  const std::vector<int> layers = {0, 1, 0, 1, 0, 1, 0, DrawZones::kAlwaysDrawn};
  const std::vector<std::uint8_t> enabled = {1, 1, 1, 1, 1, 1, 2, 1};
  DrawZones zones;
  zones.zones = &z;
  zones.layers = layers;
  zones.forward = f.bend.frame().forward;
  DrawList list;
  list.build(bounds, f.bend, f.camera, false, enabled, zones);
  std::vector<int> zoned_of(bounds.size(), -1);  // -1 not listed, 0 whole, 1 zoned
  for (const DrawItem& item : list.items()) zoned_of[item.mesh] = item.zoned;
  EXPECT_EQ(zoned_of, (std::vector<int>{0, -1, 1, 1, -1, 0, 1, 0}));
  EXPECT_EQ(list.out_of_zone(), 2u);
  EXPECT_EQ(list.zoned(), 3u);
  // No zones: every mesh listed whole.
  list.build(bounds, f.bend, f.camera, false, enabled, DrawZones{});
  EXPECT_EQ(list.items().size(), bounds.size());
  EXPECT_EQ(list.zoned(), 0u);
}

// Culling is conservative against the bent geometry itself: a culled box has no bent point
// on screen, on a grid of boxes around the camera, bent and plain; and it does cull (the
// boxes behind, beside and, bent, lifted above the top of the screen).
TEST(DrawList, CullsOnlyWhatTheBentViewCannotShow) {
  for (const bool bent : {false, true}) {
    const Frame f = frame(bent);
    std::vector<Aabb> bounds;
    for (double y = -2000.0; y <= 8000.0; y += 250.0)
      for (double x = -4000.0; x <= 4000.0; x += 250.0) bounds.push_back(box_at(x, y, 40.0));
    DrawList list;
    list.build(bounds, f.bend, f.camera, true);
    std::vector<bool> drawn(bounds.size(), false);
    for (const DrawItem& item : list.items()) drawn[item.mesh] = true;
    std::size_t culled = 0, visible_culled = 0;
    for (std::size_t i = 0; i < bounds.size(); ++i) {
      if (drawn[i]) continue;
      ++culled;
      const Aabb& b = bounds[i];
      for (int k = 0; k <= 8 * 8 * 4; ++k) {  // samples through the box
        const glm::dvec3 p(b.min.x + (b.max.x - b.min.x) * ((k % 9) / 8.0),
                           b.min.y + (b.max.y - b.min.y) * (((k / 9) % 9) / 8.0),
                           b.min.z + (b.max.z - b.min.z) * ((k / 81) / 3.0));
        const auto px = f.camera.project(f.bend.point(p));
        if (px && px->x >= 0 && px->y >= 0 && px->x < 1280 && px->y < 720) {
          ++visible_culled;
          break;
        }
      }
    }
    EXPECT_EQ(list.culled(), culled);
    EXPECT_EQ(visible_culled, 0u) << (bent ? "bent" : "plain");
    EXPECT_GT(culled, bounds.size() / 3) << (bent ? "bent" : "plain");
    EXPECT_GT(list.items().size(), 5u) << (bent ? "bent" : "plain");
  }
}

TEST(DrawList, OutsideFrustumNeedsAllCornersBeyondOnePlane) {
  const Frame f = frame(false);
  const glm::dmat4 vp = f.camera.view_projection();
  EXPECT_FALSE(outside_frustum(vp, f.camera.position_enu, box_at(0, 200)));
  // A box straddling the left edge: corners on both sides, so drawn.
  const Aabb straddle{{-2000.0, 400.0, 0.0}, {0.0, 420.0, 10.0}};
  EXPECT_FALSE(outside_frustum(vp, f.camera.position_enu, straddle));
  EXPECT_TRUE(outside_frustum(vp, f.camera.position_enu, box_at(-3000, 100)));
}

// A row of 1 m squares along y, from y0 to y0 + n metres, at ground level (one feature).
Mesh square_row(double y0, int n, std::uint8_t feature_class = 2) {
  Mesh m;
  m.origin_enu = {0.0, y0, 0.0};
  for (int k = 0; k < n; ++k) {
    const auto base = static_cast<std::uint32_t>(m.vertices.size());
    for (int c = 0; c < 4; ++c) {
      MeshVertex v;
      v.position = {float(c & 1), float(k + (c >> 1)), 0.0f};
      v.feature_class = feature_class;
      m.vertices.push_back(v);
    }
    for (std::uint32_t i : {0u, 1u, 2u, 2u, 1u, 3u}) m.indices.push_back(base + i);
  }
  return m;
}

// Chunks hold every triangle once, in their original order within a chunk, at most the
// limit each, inside their bounds; compact along the row.
TEST(DrawList, ChunksRegroupEveryTriangleOnce) {
  const Mesh m = square_row(0.0, 100);
  const MeshChunks c = chunk_mesh(m, 16);
  ASSERT_EQ(c.first.size(), c.bounds.size() + 1);
  EXPECT_EQ(c.first.front(), 0u);
  EXPECT_EQ(c.first.back(), m.indices.size());
  EXPECT_GE(c.bounds.size(), 200u / 16);
  std::vector<int> seen(m.indices.size() / 3, 0);
  for (std::size_t k = 0; k + 1 < c.first.size(); ++k) {
    const std::uint32_t n = (c.first[k + 1] - c.first[k]) / 3;
    EXPECT_LE(n, 16u);
    EXPECT_LE(c.bounds[k].max.y - c.bounds[k].min.y, 9.0);  // about 16 triangles = 8 m
    std::uint32_t last = 0;
    for (std::uint32_t i = c.first[k]; i < c.first[k + 1]; i += 3) {
      // Triangle t of the row is indices 3t..3t+2 of the source.
      const std::uint32_t t = (c.indices[i] / 4) * 2 + (c.indices[i] % 4 == 2);
      ASSERT_LT(t, seen.size());
      ++seen[t];
      EXPECT_GE(t, last);
      last = t;
      for (int v = 0; v < 3; ++v) {
        const glm::dvec3 p = glm::dvec3(m.vertices[c.indices[i + v]].position) + m.origin_enu;
        EXPECT_TRUE(p.y >= c.bounds[k].min.y && p.y <= c.bounds[k].max.y);
      }
    }
  }
  for (int n : seen) EXPECT_EQ(n, 1);
  // Small meshes stay whole; a chunk with a landmark keeps the mesh's bounds.
  EXPECT_EQ(chunk_mesh(m, 1000).bounds.size(), 1u);
  const Mesh landmark = square_row(0.0, 100, static_cast<std::uint8_t>(FeatureClass::landmark));
  for (const Aabb& b : chunk_mesh(landmark, 16).bounds) EXPECT_EQ(b.max.y, 100.0);
}

// A mesh partly in view is listed chunk by chunk: the chunks behind the camera are culled,
// the rest sorted near to far among the other meshes.
TEST(DrawList, ChunksCulledAndSortedOnTheirOwn) {
  const Frame f = frame(true);
  const Mesh row = square_row(-1000.0, 2000);  // y -1000..1000 at x 0..1, under the camera
  const MeshChunks c = chunk_mesh(row, 200);
  const std::vector<Aabb> bounds = {row.bounds_enu(), box_at(30, 250)};
  const std::vector<std::vector<Aabb>> chunks = {c.bounds, {}};
  DrawList list;
  list.build(bounds, f.bend, f.camera, true, {}, {}, chunks);
  EXPECT_EQ(list.culled(), 0u);
  EXPECT_GT(list.chunks_culled(), 0u);
  EXPECT_LT(list.items().size(), c.bounds.size() + 1);
  bool whole_box_seen = false;
  for (std::size_t k = 0; k < list.items().size(); ++k) {
    const DrawItem& item = list.items()[k];
    if (k > 0) {
      EXPECT_LE(list.items()[k - 1].distance2_m2, item.distance2_m2);
    }
    if (item.mesh == 1) {
      EXPECT_EQ(item.chunk, DrawItem::kWhole);
      whole_box_seen = true;
    } else {
      EXPECT_LT(item.chunk, c.bounds.size());
      EXPECT_GT(c.bounds[item.chunk].max.y, -300.0);  // nothing far behind the camera
    }
  }
  EXPECT_TRUE(whole_box_seen);
}

}  // namespace
}  // namespace berann
