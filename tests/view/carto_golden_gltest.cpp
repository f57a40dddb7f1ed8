// Golden images of the whole cartographic panorama (EGL surfaceless): the synthetic city baked
// with its LoAs and labels, drawn through NavigationView with the stylization zones, the map
// style, street labels, adaptive landmarks, the relevance style and the route, on the vehicle
// a little way along its route, for the degressive and the progressive preset set at two view
// angles each. On a mismatch the actual frame and a diff are written to the build's
// test-out/; BERANN_UPDATE_GOLDEN=1 accepts the current frames.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <berann/core/polyline.hpp>
#include <berann/panorama/preset.hpp>
#include <berann/view/navigation_view.hpp>
#include "../bake/bake_test_support.hpp"
#include "bake/bake_pipeline.hpp"
#include "bake/synth/synth_city.hpp"
#include "render/gl_fixture.hpp"
#include "support/test_data.hpp"

namespace berann::test {
namespace {

constexpr glm::ivec2 kSize{480, 270};

class CartoGoldenGlTest : public GlTest {
 protected:
  static void SetUpTestSuite() {
    bake::SynthOptions synth;
    synth.target_buildings = 600;
    auto files = bake::write_synth_city(fresh_temp_dir("carto_golden_src"), synth);
    ASSERT_TRUE(files.ok()) << files.error().message;
    bake::BakeInputs in = bake::synth_city_bake_inputs(*files);
    in.preset_paths = bake::shipped_preset_paths(source_dir());
    in.out_dir = fresh_temp_dir("carto_golden_pack");
    auto baked = bake::bake(in);
    ASSERT_TRUE(baked.ok()) << baked.error().message;
    pack_ = in.out_dir;
    route_ = files->route_path;
  }
  // A failed bake in SetUpTestSuite only makes gtest skip the tests (and ctest count them
  // skipped): fail each instead.
  void SetUp() override {
    GlTest::SetUp();
    if (IsSkipped()) return;
    ASSERT_FALSE(pack_.empty()) << "the suite's pack did not bake (the set-up's failure above)";
  }

  // The frame at `alpha` with the preset set `presets_file`, the vehicle `s_m` along the
  // route, after a few frames for the label fades and the camera to settle.
  Image render(const std::string& presets_file, double alpha, double s_m) {
    ViewOptions o;
    o.tiles.synchronous = true;  // a still per place: every tile it wants is drawn
    o.size = kSize;
    o.metrics = false;
    auto presets = panorama::load_preset_set(source_dir() + "/routes/presets/" + presets_file);
    auto relevance = load_relevance_style(source_dir() + "/routes/styles/relevance.json");
    auto map = load_map_style(source_dir() + "/routes/styles/map.json");
    auto labels = load_label_style(source_dir() + "/routes/styles/labels.json");
    EXPECT_TRUE(presets.ok() && relevance.ok() && map.ok() && labels.ok());
    if (!presets.ok() || !relevance.ok() || !map.ok() || !labels.ok()) return {};
    o.presets = *presets;
    o.relevance = *relevance;
    o.map_style = *map;
    o.labels = *labels;
    auto made = NavigationView::create(*device_, o);
    EXPECT_TRUE(made.ok()) << (made.ok() ? "" : made.error().message);
    if (!made.ok()) return {};
    NavigationView& view = **made;
    EXPECT_TRUE(view.load_scene_pack(pack_).ok());
    auto route = load_route(route_);
    EXPECT_TRUE(route.ok());
    if (!route.ok()) return {};
    EXPECT_TRUE(view.set_route(*route).ok());
    view.set_night_override(false);
    view.set_view_angle_override(Degrees(alpha));
    const RoutePolyline line = to_enu_polyline(*route, LocalFrame(*view.origin()));
    const double speed = 10.0;
    for (int f = 0; f <= 12; ++f) {  // 1.2 s at 10 Hz: fades done, camera settled
      const double t = 0.1 * f;
      const double s = s_m - speed * (1.2 - t);
      PoseEstimate pose;
      const glm::dvec2 d = line.point_at(s + 10.0) - line.point_at(s - 10.0);
      pose.t_s = t;
      pose.status = PoseStatus::tracking;
      pose.pos_enu = line.point_at(s);
      pose.yaw_enu_rad = std::atan2(d.y, d.x);
      pose.speed_mps = speed;
      pose.route.matched = true;
      pose.route.s_m = s;
      pose.route.remaining_m = line.length_m() - s;
      pose.route.pos_enu = pose.pos_enu;
      pose.route.yaw_enu_rad = pose.yaw_enu_rad;
      view.set_pose(pose);
      auto stats = view.render_frame(t);
      EXPECT_TRUE(stats.ok()) << (stats.ok() ? "" : stats.error().message);
      if (!stats.ok()) return {};
    }
    return view.read_color();
  }

  void check(const std::string& presets_file, double alpha, const std::string& name) {
    const Image actual = render(presets_file, alpha, 420.0);
    ASSERT_EQ(actual.width, kSize.x);
    expect_golden(actual, std::string(BERANN_VIEW_GOLDEN_DIR), BERANN_TEST_OUT_DIR, name);
  }

  static inline std::string pack_, route_;
};

// One test, so the city is baked once per process (ctest runs each test in its own).
TEST_F(CartoGoldenGlTest, DegressiveAndProgressiveAtTwoAnglesEach) {
  check("degressive.json", 15.0, "carto_degressive_15deg");
  check("degressive.json", 35.0, "carto_degressive_35deg");
  check("progressive.json", 50.0, "carto_progressive_50deg");
  check("progressive.json", 70.0, "carto_progressive_70deg");
}

}  // namespace
}  // namespace berann::test
