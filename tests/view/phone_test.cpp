// The phone profile's CPU parts: the display profiles (sizes, density, pick radius, errors by
// their message), touch-sized picking on synthetic id windows (a tap a few pixels off a target
// picks it, an ambiguous tap the nearest, surfaces never win over a target in reach), and the
// frame-change test that decides which frames are skipped.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include <berann/view/display_profile.hpp>
#include "view/frame_change.hpp"
#include "view/touch_pick.hpp"

namespace berann {
namespace {

TEST(DisplayProfile, PhoneSizesDensityAndTouchTarget) {
  struct Case {
    std::optional<glm::ivec2> size;
    glm::ivec2 want;
    double dpi, radius_px;
  };
  // 68 mm wide: 1080 px is 403 dpi, 720 px 269 dpi; 7 mm is 111 and 74 px there.
  for (const Case& c : {Case{std::nullopt, {1080, 2340}, 403.4, 111.2},
                        Case{glm::ivec2(720, 1600), {720, 1600}, 268.9, 74.1}}) {
    auto p = display_profile("phone", c.size);
    ASSERT_TRUE(p.ok()) << p.error().message;
    EXPECT_EQ(p->size, c.want);
    EXPECT_NEAR(p->dpi, c.dpi, 0.1);
    EXPECT_NEAR(p->pick_radius_px(), c.radius_px, 0.1);
    EXPECT_GE(p->pick_radius_px() / p->dp_scale(), 40.0) << "at least ~44 dp";
    EXPECT_TRUE(p->skip_unchanged_frames);
  }
  // Portrait keeps 50 degrees across: 91 degrees up at 1080x2340, the vehicle 72 % down.
  auto tall = display_profile("phone");
  EXPECT_NEAR(tall->vertical_fov.value, 90.6, 0.1);
  EXPECT_NEAR(tall->frame_ahead_fraction, 0.58, 0.01);
  auto car = display_profile("car");
  ASSERT_TRUE(car.ok());
  EXPECT_EQ(car->vertical_fov.value, 50.0);
  EXPECT_EQ(car->frame_ahead_fraction, 0.3);
  EXPECT_EQ(car->size, glm::ivec2(1280, 720));
  EXPECT_EQ(car->pick_radius_px(), 0.0);
  EXPECT_FALSE(car->skip_unchanged_frames);
}

TEST(DisplayProfile, BadNamesAndSizesAreOneLine) {
  EXPECT_EQ(display_profile("tablet").error().message, "profile tablet: expected car or phone");
  EXPECT_EQ(display_profile("phone", glm::ivec2(2340, 1080)).error().message,
            "profile phone: 2340x1080 is not portrait (width < height, e.g. 1080x2340 or "
            "720x1600)");
  EXPECT_EQ(display_profile("car", glm::ivec2(0, 720)).error().message,
            "profile car: size 0x720 must be positive");
}

TEST(DisplayProfile, PhoneScalesPixelSizesByDensity) {
  ViewOptions o;
  o.labels = LabelStyle{};
  const ViewOptions before = o;
  apply_display_profile(*display_profile("phone"), o);
  const double k = 1080.0 / (68.0 / 25.4) / 160.0;
  EXPECT_EQ(o.size, glm::ivec2(1080, 2340));
  EXPECT_NEAR(o.labels->streets.min_px, before.labels->streets.min_px * k, 1e-9);
  EXPECT_NEAR(o.labels->landmarks.min_height_px, before.labels->landmarks.min_height_px * k, 1e-9);
  EXPECT_NEAR(o.route_style.vehicle_min_px, before.route_style.vehicle_min_px * k, 1e-9);
  EXPECT_TRUE(o.skip_unchanged_frames);
  EXPECT_GT(o.pick_radius_px, 100.0);
  ViewOptions car = before;
  apply_display_profile(*display_profile("car"), car);
  EXPECT_EQ(car.labels->streets.min_px, before.labels->streets.min_px);
  EXPECT_EQ(car.pick_radius_px, 0.0);
}

// A 21 x 21 window at (100, 200): ids by a painter; 7 and 8 are targets, 1 a surface.
struct Window {
  glm::ivec2 origin{100, 200}, size{21, 21};
  std::vector<std::uint32_t> ids = std::vector<std::uint32_t>(21 * 21, 1);
  void paint(glm::ivec2 px, std::uint32_t id) {
    ids[std::size_t(px.y - origin.y) * size.x + std::size_t(px.x - origin.x)] = id;
  }
  std::optional<glm::ivec2> pick(glm::ivec2 tap, double radius) const {
    return nearest_pick_target(ids, origin, size, tap, radius,
                               [](std::uint32_t id) { return id == 7 || id == 8; });
  }
};

TEST(TouchPick, ATapAFewPixelsOffATargetPicksIt) {
  Window w;
  w.paint({110, 210}, 7);
  EXPECT_EQ(w.pick({114, 213}, 8.0), glm::ivec2(110, 210)) << "5 px off, radius 8";
  EXPECT_EQ(w.pick({110, 210}, 8.0), glm::ivec2(110, 210)) << "on it";
  EXPECT_FALSE(w.pick({116, 216}, 8.0)) << "8.5 px off: out of reach";
  EXPECT_FALSE(w.pick({114, 213}, 0.0)) << "radius 0: only the tapped pixel";
}

TEST(TouchPick, AnAmbiguousTapPicksTheNearest) {
  Window w;
  w.paint({104, 210}, 7);  // 6 px left of the tap
  w.paint({113, 210}, 8);  // 3 px right
  EXPECT_EQ(w.pick({110, 210}, 10.0), glm::ivec2(113, 210));
  w.paint({110, 208}, 7);  // 2 px up: nearer still
  EXPECT_EQ(w.pick({110, 210}, 10.0), glm::ivec2(110, 208));
}

TEST(TouchPick, SurfacesSkyAndBadWindowsPickNothing) {
  Window w;
  EXPECT_FALSE(w.pick({110, 210}, 10.0)) << "only surfaces";
  w.paint({110, 211}, 0);  // the sky
  EXPECT_FALSE(w.pick({110, 210}, 10.0));
  EXPECT_FALSE(nearest_pick_target({}, {0, 0}, {4, 4}, {1, 1}, 3.0, [](std::uint32_t) {
    return true;
  })) << "a window shorter than its size";
  EXPECT_FALSE(w.pick({110, 210}, NAN));
  EXPECT_TRUE(is_pick_target(FeatureClass::landmark));
  EXPECT_TRUE(is_pick_target(FeatureClass::vehicle));
  EXPECT_FALSE(is_pick_target(FeatureClass::street));
  EXPECT_FALSE(is_pick_target(FeatureClass::route));
}

TEST(FrameChange, OnlyWhatAPixelCanShowCounts) {
  // 1280x720 at 50 degrees: half a pixel is 6.1e-4 rad; the eye 100 m up (6 cm of motion),
  // the vehicle 145 m from it (8.8 cm), its marker 14 px long each side (0.036 rad).
  FrameInputs a;
  a.camera.position_enu = {10.0, 20.0, 100.0};
  a.vehicle_valid = true;
  a.vehicle_enu = {12.0, 125.0, 0.0};
  struct Case {
    const char* what;
    void (*change)(FrameInputs&);
    bool differs;
  };
  const Case cases[] = {
      {"nothing", [](FrameInputs&) {}, false},
      {"camera 2 cm", [](FrameInputs& f) { f.camera.position_enu.x += 0.02; }, false},
      {"camera 20 cm", [](FrameInputs& f) { f.camera.position_enu.x += 0.2; }, true},
      {"heading 3e-4 rad", [](FrameInputs& f) { f.camera.compass_rad += 3e-4; }, false},
      {"heading 2e-3 rad", [](FrameInputs& f) { f.camera.compass_rad += 2e-3; }, true},
      {"heading a full turn", [](FrameInputs& f) { f.camera.compass_rad += 2.0 * M_PI; }, false},
      {"view angle 0.1 deg", [](FrameInputs& f) { f.camera.view_angle = Degrees(30.1); }, true},
      {"vehicle 3 cm", [](FrameInputs& f) { f.vehicle_enu.y += 0.03; }, false},
      {"vehicle 30 cm", [](FrameInputs& f) { f.vehicle_enu.y += 0.3; }, true},
      {"vehicle yaw 0.01 rad", [](FrameInputs& f) { f.vehicle_yaw_enu_rad += 0.01; }, false},
      {"vehicle yaw 0.1 rad", [](FrameInputs& f) { f.vehicle_yaw_enu_rad += 0.1; }, true},
      {"vehicle lost", [](FrameInputs& f) { f.vehicle_valid = false; }, true},
      {"route progress 3 cm", [](FrameInputs& f) { f.route_progress_m += 0.03; }, false},
      {"route progress 0.5 m", [](FrameInputs& f) { f.route_progress_m += 0.5; }, true},
      {"next turn appears", [](FrameInputs& f) { f.has_next_turn = true; }, true},
      {"pose status", [](FrameInputs& f) { f.pose_status = 2; }, true},
      {"night fade", [](FrameInputs& f) { f.night = 0.01; }, true},
      {"night 1e-4", [](FrameInputs& f) { f.night = 1e-4; }, false},
      {"a route change", [](FrameInputs& f) { ++f.generation; }, true},
      {"a label fading", [](FrameInputs& f) { f.labels_fading = true; }, true},
      {"NaN camera", [](FrameInputs& f) { f.camera.compass_rad = NAN; }, true},
      {"NaN vehicle", [](FrameInputs& f) { f.vehicle_enu.x = NAN; }, true},
      {"a resize",
       [](FrameInputs& f) {
         f.camera.viewport = {720, 1600};
       },
       true},
  };
  for (const Case& c : cases) {
    FrameInputs b = a;
    c.change(b);
    EXPECT_EQ(frame_differs(a, b), c.differs) << c.what;
  }
  StreetLabelFrame labels;
  EXPECT_FALSE(labels_fading(labels));
  labels.labels.push_back({});
  labels.labels.back().alpha = 1.0f;
  EXPECT_FALSE(labels_fading(labels)) << "placed and opaque";
  labels.labels.back().alpha = 0.5f;
  EXPECT_TRUE(labels_fading(labels)) << "fading in";
  labels.labels.back().placed = false;
  EXPECT_TRUE(labels_fading(labels)) << "fading out";
  labels.labels.back().alpha = 0.0f;
  EXPECT_FALSE(labels_fading(labels)) << "gone";
}

}  // namespace
}  // namespace berann
