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
      f.name = names[i];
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

}  // namespace
}  // namespace berann
