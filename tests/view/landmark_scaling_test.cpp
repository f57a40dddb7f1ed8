// Adaptive landmark scaling on the CPU (landmark_scaling.hpp): a far landmark grows until its
// bent axis is min_height_px tall on screen (or max_scale), a near one keeps scale 1, one
// behind the camera is not in view, and a landmark without a footprint is counted, not scaled.
#include <berann/view/landmark_scaling.hpp>

#include <gtest/gtest.h>

#include <cmath>

#include <berann/panorama/preset.hpp>

#include "support/test_data.hpp"

namespace berann {
namespace {

// The eight corners of a box as mesh vertices of feature `id` (no triangles needed).
void add_box(Mesh& mesh, std::uint32_t id, glm::dvec2 centre, double half, double height) {
  for (int k = 0; k < 8; ++k) {
    MeshVertex v;
    v.position = glm::vec3(centre.x + ((k & 1) ? half : -half), centre.y + ((k & 2) ? half : -half),
                           (k & 4) ? height : 0.0);
    v.feature_id = id;
    mesh.vertices.push_back(v);
  }
}

struct Fixture {
  Scene scene;
  Mesh mesh;
  Fixture() {
    const char* names[] = {"", "Far tower", "Near tower", "Behind", "Ghost", "Plain house"};
    for (std::uint32_t i = 0; i < 6; ++i) {
      SceneFeature f;
      f.id = i;
      f.name_text = scene.text->add(names[i]);
      f.feature_class = i == 5 ? FeatureClass::building : FeatureClass::landmark;
      f.landmark = i >= 1 && i <= 4;
      scene.features.push_back(f);
    }
    add_box(mesh, 1, {0.0, 700.0}, 6.0, 30.0);
    add_box(mesh, 2, {10.0, 60.0}, 6.0, 30.0);
    add_box(mesh, 3, {0.0, -400.0}, 6.0, 30.0);
    add_box(mesh, 5, {30.0, 900.0}, 6.0, 10.0);  // not a landmark: never scaled
  }
};

Camera camera() {
  Camera c;
  c.position_enu = {0.0, -100.0, 60.0};
  c.view_angle = Degrees(20.0);
  c.viewport = {1280, 720};
  return c;
}

panorama::Deformation bend_for(const Camera& c) {
  auto set = panorama::load_preset_set(test::source_dir() + "/routes/presets/degressive.json");
  EXPECT_TRUE(set.ok());
  return panorama::Deformation(panorama::interpolate(*set, c.view_angle),
                               panorama::BendFrame::from_compass(c.position_enu, 0.0, 0.0));
}

LandmarkStyle style_with(double min_height_px, double max_scale) {
  LandmarkStyle style;
  style.min_height_px = min_height_px;
  style.max_scale = max_scale;
  return style;
}

const LandmarkScale* find(const std::vector<LandmarkScale>& all, std::uint32_t id) {
  for (const LandmarkScale& l : all)
    if (l.feature_id == id) return &l;
  return nullptr;
}

TEST(LandmarkScaling, FarLandmarksGrowToTheMinimumNearOnesKeepTheirSize) {
  Fixture fx;
  LandmarkStyle style = style_with(60.0, 8.0);
  LandmarkScaler scaler(style);
  const Mesh* meshes[] = {&fx.mesh};
  const LandmarkReport report = scaler.set_scene(fx.scene, meshes);
  EXPECT_EQ(report.landmarks, 3u);
  EXPECT_EQ(report.without_footprint, 1u);
  EXPECT_NE(report.first_problem.find("landmark 4 (\"Ghost\")"), std::string::npos)
      << report.first_problem;
  const Camera cam = camera();
  const panorama::Deformation bend = bend_for(cam);
  const std::vector<LandmarkScale>& all = scaler.update(cam, bend);
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(find(all, 4), nullptr);  // no footprint: not scaled
  EXPECT_EQ(find(all, 5), nullptr);  // not a landmark
  const LandmarkScale* far = find(all, 1);
  ASSERT_NE(far, nullptr);
  EXPECT_TRUE(far->in_view);
  EXPECT_GT(far->scale, 1.0f);
  EXPECT_LE(far->scale, 8.0f);
  EXPECT_NEAR(far->pivot_enu.y, 700.0, 1e-6);
  EXPECT_NEAR(far->height_m, 30.0, 1e-6);
  // The independent check: the bent axis at that scale, projected.
  const auto base = cam.project(bend.point(far->pivot_enu));
  const auto top = cam.project(
      bend.point(far->pivot_enu + glm::dvec3(0.0, 0.0, double(far->scale) * far->height_m)));
  ASSERT_TRUE(base && top);
  EXPECT_GE(std::fabs(top->y - base->y), 60.0 - 1e-6);
  EXPECT_LT(std::fabs(top->y - base->y), 60.0 * 1.05) << "grown no more than needed";
  const LandmarkScale* near = find(all, 2);
  ASSERT_NE(near, nullptr);
  EXPECT_TRUE(near->in_view);
  EXPECT_FLOAT_EQ(near->scale, 1.0f);
  EXPECT_GT(near->screen_height_px, 60.0);
  const LandmarkScale* behind = find(all, 3);
  ASSERT_NE(behind, nullptr);
  EXPECT_FALSE(behind->in_view);
  EXPECT_FLOAT_EQ(behind->scale, 1.0f);
  // Disabled: nothing grows.
  style.enabled = false;
  LandmarkScaler off(style);
  off.set_scene(fx.scene, meshes);
  for (const LandmarkScale& l : off.update(cam, bend)) EXPECT_FLOAT_EQ(l.scale, 1.0f);
}

// Too far for max_scale: clamped there; no meshes at all: nothing to scale, all counted.
TEST(LandmarkScaling, ClampsAtMaxScaleAndSurvivesNoMeshes) {
  Fixture fx;
  const LandmarkStyle style = style_with(400.0, 3.0);
  LandmarkScaler scaler(style);
  const Mesh* meshes[] = {&fx.mesh};
  scaler.set_scene(fx.scene, meshes);
  const Camera cam = camera();
  const LandmarkScale* far = find(scaler.update(cam, bend_for(cam)), 1);
  ASSERT_NE(far, nullptr);
  EXPECT_FLOAT_EQ(far->scale, 3.0f);
  EXPECT_LT(far->screen_height_px, 400.0);
  LandmarkScaler empty(style);
  const LandmarkReport report = empty.set_scene(fx.scene, {});
  EXPECT_EQ(report.landmarks, 0u);
  EXPECT_EQ(report.without_footprint, 4u);
  EXPECT_TRUE(empty.update(cam, bend_for(cam)).empty());
}

// The 12 triangles (outward, counter-clockwise) of a box of half sizes h about its base centre.
std::vector<glm::vec3> box_triangles(glm::vec3 h) {
  const auto c = [h](int x, int y, int z) {
    return glm::vec3(x ? h.x : -h.x, y ? h.y : -h.y, z ? 2.0f * h.z : 0.0f);
  };
  const int faces[6][4][3] = {{{0, 0, 0}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0}},   // bottom
                              {{0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}},   // top
                              {{0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1}},   // south
                              {{0, 1, 0}, {0, 1, 1}, {1, 1, 1}, {1, 1, 0}},   // north
                              {{0, 0, 0}, {0, 0, 1}, {0, 1, 1}, {0, 1, 0}},   // west
                              {{1, 0, 0}, {1, 1, 0}, {1, 1, 1}, {1, 0, 1}}};  // east
  std::vector<glm::vec3> t;
  for (const auto& f : faces) {
    const glm::vec3 q[4] = {c(f[0][0], f[0][1], f[0][2]), c(f[1][0], f[1][1], f[1][2]),
                            c(f[2][0], f[2][1], f[2][2]), c(f[3][0], f[3][1], f[3][2])};
    t.insert(t.end(), {q[0], q[1], q[2], q[0], q[2], q[3]});
  }
  return t;
}

// The best view of a long, thin slab looks at its long side (along y); of a slab long in y, at
// its side along x; always 25 degrees down; an empty list looks north.
TEST(LandmarkImposters, BestViewSeesTheLargestSide) {
  const glm::vec3 along_x = best_view_direction(box_triangles({20.0f, 1.0f, 5.0f}));
  EXPECT_GT(std::fabs(along_x.y), 0.85f);
  EXPECT_NEAR(along_x.z, -std::sin(25.0 * M_PI / 180.0), 1e-5);
  const glm::vec3 along_y = best_view_direction(box_triangles({1.0f, 20.0f, 5.0f}));
  EXPECT_GT(std::fabs(along_y.x), 0.85f);
  const glm::vec3 none = best_view_direction({});
  EXPECT_NEAR(none.y, std::cos(25.0 * M_PI / 180.0), 1e-6);
  // The sources: each landmark's triangles about its pivot, from one mesh only.
  Fixture fx;
  Mesh tris;
  const std::vector<glm::vec3> t = box_triangles({6.0f, 6.0f, 15.0f});
  for (const glm::vec3& p : t) {
    MeshVertex v;
    v.position = p + glm::vec3(0.0f, 700.0f, 0.0f);
    v.feature_id = 1;
    tris.indices.push_back(std::uint32_t(tris.vertices.size()));
    tris.vertices.push_back(v);
  }
  LandmarkScaler scaler(style_with(48.0, 8.0));
  const Mesh* meshes[] = {&tris, &tris};  // the same landmark in two LoAs
  scaler.set_scene(fx.scene, meshes);
  const std::vector<ImposterSource> sources = scaler.imposter_sources({1.0f, 0.5f, 0.2f});
  ASSERT_EQ(sources.size(), scaler.landmarks().size());
  ASSERT_EQ(sources[0].triangles.size(), t.size());      // one copy
  EXPECT_NEAR(sources[0].triangles[0].y, t[0].y, 1e-4);  // about the pivot
}

// A landmark whose top the probe finds hidden fades into its imposter over
// imposter_fade_frames; visible again, it fades back; unknown answers keep the last one. One
// too small even at max_scale turns into it too; one whose top is off screen is never hidden.
TEST(LandmarkImposters, HiddenOrTooSmallFadesIntoTheImposter) {
  Fixture fx;
  LandmarkStyle style = style_with(30.0, 8.0);
  style.imposter_fade_frames = 4;
  LandmarkScaler scaler(style);
  const Mesh* meshes[] = {&fx.mesh};
  scaler.set_scene(fx.scene, meshes);
  const Camera cam = camera();
  const panorama::Deformation bend = bend_for(cam);
  std::vector<ProbeResult> probes(scaler.landmarks().size(), ProbeResult::unknown);
  std::size_t near = 0;
  for (std::size_t i = 0; i < scaler.landmarks().size(); ++i)
    if (scaler.landmarks()[i].feature_id == 2) near = i;
  scaler.update(cam, bend, probes);
  ASSERT_TRUE(scaler.landmarks()[near].in_view);
  ASSERT_TRUE(scaler.landmarks()[near].probe);
  EXPECT_FALSE(scaler.landmarks()[near].too_small);
  EXPECT_EQ(scaler.landmarks()[near].imposter, 0.0f);
  probes[near] = ProbeResult::hidden;
  for (int f = 1; f <= 5; ++f) {
    scaler.update(cam, bend, probes);
    EXPECT_TRUE(scaler.landmarks()[near].hidden);
    EXPECT_FLOAT_EQ(scaler.landmarks()[near].imposter, std::min(1.0f, 0.25f * float(f)));
    probes[near] = ProbeResult::unknown;  // no new answer: the last one holds
  }
  probes[near] = ProbeResult::visible;
  scaler.update(cam, bend, probes);
  EXPECT_FALSE(scaler.landmarks()[near].hidden);
  EXPECT_FLOAT_EQ(scaler.landmarks()[near].imposter, 0.75f);
  // Too small: a minimum no landmark reaches at max_scale 1.
  LandmarkScaler small(style_with(5000.0, 1.0));
  small.set_scene(fx.scene, meshes);
  small.update(cam, bend);
  for (const LandmarkScale& l : small.landmarks())
    if (l.in_view) {
      EXPECT_TRUE(l.too_small) << l.feature_id;
      EXPECT_GT(l.imposter, 0.0f);
    }
  // Off screen (looking away): no probe, never hidden, no imposter.
  Camera away = cam;
  away.compass_rad = M_PI;
  std::vector<ProbeResult> all_hidden(scaler.landmarks().size(), ProbeResult::hidden);
  scaler.update(away, bend_for(away), all_hidden);
  for (const LandmarkScale& l : scaler.landmarks()) {
    if (l.in_view) continue;
    EXPECT_FALSE(l.hidden);
    EXPECT_EQ(l.imposter, 0.0f);
  }
}

}  // namespace
}  // namespace berann
