#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>

#include <berann/render/camera.hpp>
#include <berann/view/follow_camera.hpp>

namespace berann {
namespace {

TEST(Camera, ProjectsTheLookAtPointToTheCentre) {
  for (double alpha : {0.0, 10.0, 45.0, 89.0, 90.0}) {
    const Camera cam = place_follow_camera({100.0, 200.0, 0.0}, 0.8, Degrees(alpha), {1280, 720});
    if (alpha < 3.0) continue;  // at 0 degrees the camera keeps a minimum height above the target
    auto p = cam.project({100.0, 200.0, 0.0});
    ASSERT_TRUE(p.has_value()) << alpha;
    EXPECT_NEAR(p->x, 640.0, 1e-6) << alpha;
    EXPECT_NEAR(p->y, 360.0, 1e-6) << alpha;
  }
}

TEST(Camera, AxesAndExtremeAngles) {
  Camera cam;
  cam.compass_rad = 0.0;  // north
  cam.view_angle = Degrees(0.0);
  // A point ahead and to the right projects right of centre; one behind does not project.
  auto right = cam.project({50.0, 500.0, 0.0});
  ASSERT_TRUE(right);
  EXPECT_GT(right->x, 640.0);
  EXPECT_FALSE(cam.project({0.0, -100.0, 0.0}).has_value());
  // Above the horizon is the upper half of the image.
  auto up = cam.project({0.0, 500.0, 50.0});
  ASSERT_TRUE(up);
  EXPECT_LT(up->y, 360.0);
  for (double bad : {std::nan(""), -20.0, 200.0}) {
    cam.view_angle = Degrees(bad);
    const glm::dmat4 vp = cam.view_projection();
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) EXPECT_TRUE(std::isfinite(vp[c][r]));
  }
}

}  // namespace
}  // namespace berann
