// The phone profile on a strict GLES 3.0 context: the context is created here as 3.0
// (EGL_CONTEXT_MAJOR_VERSION 3, MINOR 0, on Mesa's surfaceless platform); every embedded
// shader is GLSL ES 3.00 with nothing 3.10 added, and every GL call and enum of the renderer
// and the view is one gl3.h declares; a portrait frame (1080x2340, 720x1600) of the synthetic
// city with its route, labels and landmarks is drawn through the NavigationView with the
// vehicle low and centred and the route ahead on screen; a tap a few pixels off the vehicle or
// a building still picks it, and an ambiguous tap the nearest; and frame pacing: parked, no
// frame is drawn once the camera has settled, driving every frame is, and a route change or a
// day/night switch while parked draws again until it is shown.
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GLES3/gl3.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include <glm/geometric.hpp>

#include <berann/panorama/preset.hpp>
#include <berann/render/image.hpp>
#include <berann/view/display_profile.hpp>
#include <berann/view/navigation_view.hpp>
#include "../bake/bake_test_support.hpp"
#include "bake/bake_pipeline.hpp"
#include "bake/synth/synth_city.hpp"
#include "berann_shaders.hpp"
#include "egl/egl_config.hpp"
#include "support/test_data.hpp"
#include "view/touch_pick.hpp"

namespace berann::test {
namespace {

// A surfaceless EGL display with a context created as GLES 3.0 exactly.
class Gles30Device final : public GpuDevice {
 public:
  static Result<std::unique_ptr<Gles30Device>> create() {
    auto display =
        egl_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, "surfaceless");
    if (!display) return display.error();
    const auto attribs = gles3_config_attribs(0, 8, 0);
    EGLConfig config = nullptr;
    EGLint count = 0;
    if (!eglChooseConfig(*display, attribs.data(), &config, 1, &count) || count == 0)
      return Error{"eglChooseConfig: no GLES 3 config"};
    auto context = egl_gles30_context(*display, config);
    if (!context) return context.error();
    std::unique_ptr<Gles30Device> d(new Gles30Device(*display, *context));
    if (Status s = d->make_current(); !s.ok()) return s.error();
    return d;
  }
  ~Gles30Device() override {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display_, context_);
    eglTerminate(display_);
  }
  Status make_current() override {
    if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
      return Error{egl_fail("eglMakeCurrent")};
    return ok_status();
  }
  glm::ivec2 surface_size() const override { return {0, 0}; }
  Status present() override { return ok_status(); }
  std::string description() const override { return "GLES 3.0 context (test)"; }
  EGLint client_version() const {
    EGLint v = 0;
    eglQueryContext(display_, context_, EGL_CONTEXT_CLIENT_VERSION, &v);
    return v;
  }

 private:
  Gles30Device(EGLDisplay d, EGLContext c) : display_(d), context_(c) {}
  EGLDisplay display_;
  EGLContext context_;
};

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The identifiers `re` finds in `text`.
std::set<std::string> tokens(const std::string& text, const std::regex& re) {
  std::set<std::string> out;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator();
       ++it)
    out.insert((*it)[1].str());
  return out;
}

TEST(Gles30Only, EveryShaderIsGlslEs300WithNothingNewer) {
  // GLSL ES 3.10+ (and 3.20) only: built-ins, qualifiers and types GLSL ES 3.00 lacks.
  const char* const newer[] = {"#extension",      "binding",
                               "std430",          "buffer ",
                               "image2D",         "imageLoad",
                               "imageStore",      "textureGather",
                               "packUnorm4x8",    "unpackUnorm4x8",
                               "packSnorm4x8",    "unpackSnorm4x8",
                               "bitfieldExtract", "bitfieldInsert",
                               "bitCount",        "findMSB",
                               "findLSB",         "frexp",
                               "ldexp",           "uaddCarry",
                               "usubBorrow",      "umulExtended",
                               "imulExtended",    "sampler2DMS",
                               "samplerBuffer",   "gl_HelperInvocation",
                               "memoryBarrier",   "atomic",
                               "gl_SampleID",     "gl_PrimitiveID",
                               "gl_Layer",        "precise",
                               "textureSamples",  "shared "};
  int stages = 0;
  const std::regex location(R"(layout\s*\(\s*location[^)]*\)\s*(\w+))");
  const std::regex comment(R"(//[^\n]*|/\*[\s\S]*?\*/)");
  for (const auto& s : shaders::kAll) {
    const std::string text = std::regex_replace(std::string(s.text), comment, "");
    const bool vert = s.name.ends_with(".vert"), frag = s.name.ends_with(".frag");
    if (vert || frag) {
      ++stages;
      EXPECT_EQ(text.rfind("#version 300 es\n", 0), 0u) << s.name;
    }
    for (const char* word : newer)
      EXPECT_EQ(text.find(word), std::string::npos) << s.name << ": " << word;
    // Explicit locations only where 3.00 allows them: vertex inputs, fragment outputs.
    for (auto it = std::sregex_iterator(text.begin(), text.end(), location);
         it != std::sregex_iterator(); ++it) {
      const std::string storage = (*it)[1].str();
      EXPECT_TRUE(storage == (vert ? "in" : "out") || (!vert && !frag))
          << s.name << ": layout(location) on " << storage;
    }
  }
  EXPECT_EQ(stages, 11);
}

TEST(Gles30Only, EveryGlCallAndEnumIsInGl3h) {
  const std::string gl3 = read_text("/usr/include/GLES3/gl3.h");
  ASSERT_FALSE(gl3.empty()) << "/usr/include/GLES3/gl3.h (Debian libgles-dev)";
  const std::set<std::string> functions = tokens(gl3, std::regex(R"(GL_APIENTRY (gl\w+))"));
  const std::set<std::string> enums = tokens(gl3, std::regex(R"(#define (GL_\w+))"));
  ASSERT_GT(functions.size(), 200u);
  const std::regex call(R"(\b(gl[A-Z]\w*)\s*\()"), name(R"(\b(GL_[A-Z0-9_]+)\b)");
  std::size_t files = 0, calls = 0;
  for (const char* dir : {"runtime/render", "runtime/view", "runtime/include/berann"}) {
    for (const auto& e : std::filesystem::recursive_directory_iterator(source_dir() + "/" + dir)) {
      if (e.path().extension() != ".cpp" && e.path().extension() != ".hpp") continue;
      const std::string text = read_text(e.path());
      ++files;
      for (const char* header : {"gl31.h", "gl32.h", "gl2ext.h", "gl3ext.h"})
        EXPECT_EQ(text.find(header), std::string::npos) << e.path() << " includes " << header;
      for (const std::string& f : tokens(text, call)) {
        ++calls;
        EXPECT_TRUE(functions.count(f)) << e.path() << ": " << f << " is not GLES 3.0";
      }
      for (const std::string& g : tokens(text, name))
        EXPECT_TRUE(enums.count(g)) << e.path() << ": " << g << " is not GLES 3.0";
    }
  }
  EXPECT_GT(files, 30u);
  EXPECT_GT(calls, 50u) << "the scan found the renderer's GL calls";
}

glm::dvec2 point_at(const RoutePolyline& r, double s) {
  std::size_t i = 1;
  while (i + 1 < r.s_m.size() && r.s_m[i] < s) ++i;
  const double seg = r.s_m[i] - r.s_m[i - 1];
  const double t = seg > 0.0 ? std::clamp((s - r.s_m[i - 1]) / seg, 0.0, 1.0) : 0.0;
  return glm::mix(r.pos_enu[i - 1], r.pos_enu[i], t);
}

// The vehicle on the route at `s_m`, heading along it, at `speed_mps`.
PoseEstimate pose_on(const RoutePolyline& line, double s_m, double speed_mps) {
  const glm::dvec2 a = point_at(line, s_m), b = point_at(line, s_m + 5.0);
  PoseEstimate pose;
  pose.status = PoseStatus::tracking;
  pose.pos_enu = a;
  pose.yaw_enu_rad = std::atan2(b.y - a.y, b.x - a.x);
  pose.speed_mps = speed_mps;
  pose.route.matched = true;
  pose.route.s_m = s_m;
  pose.route.pos_enu = a;
  return pose;
}

class PhoneGlTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto files = bake::write_synth_city(fresh_temp_dir("phone_src"));
    ASSERT_TRUE(files.ok()) << files.error().message;
    bake::BakeInputs in = bake::synth_city_bake_inputs(*files);
    in.preset_paths = bake::shipped_preset_paths(source_dir());
    in.out_dir = fresh_temp_dir("phone_pack");
    auto baked = bake::bake(in);
    ASSERT_TRUE(baked.ok()) << baked.error().message;
    pack_ = in.out_dir;
    route_ = files->route_path;
  }
  // A failed bake in SetUpTestSuite only makes gtest skip the tests (and ctest count them
  // skipped): fail each instead.
  void SetUp() override {
    ASSERT_FALSE(pack_.empty()) << "the suite's pack did not bake (the set-up's failure above)";
    auto device = Gles30Device::create();
    if (!device) {
      const char* skip = std::getenv("BERANN_SKIP_GL");
      if (skip && std::string(skip) == "1") GTEST_SKIP() << device.error().message;
      FAIL() << "no GLES 3.0 context: " << device.error().message;
    }
    device_ = std::move(device).value();
  }
  // `light`: no relevance and no metrics read-back (what pacing counts does not need them).
  std::unique_ptr<NavigationView> make_view(glm::ivec2 size, bool light = false) {
    ViewOptions o;
    o.tiles.synchronous = true;  // stills and taps: every tile a frame wants is drawn
    const std::string styles = source_dir() + "/routes/styles/";
    o.presets = *panorama::load_preset_set(source_dir() + "/routes/presets/view_angle_table.json");
    o.policy = *load_view_policy(source_dir() + "/routes/presets/view_policy.json");
    if (!light) o.relevance = *load_relevance_style(styles + "relevance.json");
    o.map_style = *load_map_style(styles + "map.json");
    o.labels = *load_label_style(styles + "labels.json");
    auto profile = display_profile("phone", size);
    EXPECT_TRUE(profile.ok());
    apply_display_profile(*profile, o);
    if (light) {
      o.metrics = false;
      o.day_night.fade_s = 1.0;
    }
    view_options_ = o;
    auto view = NavigationView::create(*device_, o);
    EXPECT_TRUE(view.ok()) << (view.ok() ? "" : view.error().message);
    if (!view.ok()) return nullptr;
    EXPECT_TRUE((*view)->load_scene_pack(pack_).ok());
    auto route = load_route(route_);
    EXPECT_TRUE(route.ok());
    EXPECT_TRUE((*view)->set_route(*route).ok());
    return std::move(view).value();
  }
  std::unique_ptr<Gles30Device> device_;
  ViewOptions view_options_;  // of the last view made
  static inline std::string pack_, route_;
};

TEST_F(PhoneGlTest, TheContextIsGles30AndThePortraitSizesFit) {
  EXPECT_EQ(device_->client_version(), 3);
  const std::string version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  EXPECT_EQ(version.rfind("OpenGL ES 3.", 0), 0u) << version;
  GLint max_texture = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_texture);
  EXPECT_GE(max_texture, 2340) << "this driver; GLES 3.0 itself promises 2048";
}

// The vehicle's pixels (ids) of the last frame: their count and centre.
std::pair<std::size_t, glm::dvec2> vehicle_pixels(const std::vector<std::uint32_t>& ids,
                                                  glm::ivec2 size) {
  std::size_t n = 0;
  glm::dvec2 sum(0.0);
  for (int y = 0; y < size.y; ++y)
    for (int x = 0; x < size.x; ++x)
      if (ids[std::size_t(y) * size.x + x] == kVehicleId) {
        ++n;
        sum += glm::dvec2(x, y);
      }
  return {n, n ? sum / double(n) : glm::dvec2(-1.0)};
}

TEST_F(PhoneGlTest, PortraitFramesShowTheVehicleTheRouteAndTheCity) {
  for (const glm::ivec2 size : {glm::ivec2(1080, 2340), glm::ivec2(720, 1600)}) {
    auto view = make_view(size);
    ASSERT_TRUE(view);
    const RoutePolyline& line = *view->route();
    Result<ViewFrameStats> stats = Error{"no frame"};
    for (int i = 0; i <= 12; ++i) {  // a few frames driving: the labels fade in
      view->set_pose(pose_on(line, 0.3 * line.length_m() + 0.4 * i, 12.0));
      stats = view->render_frame(i / 30.0);
      ASSERT_TRUE(stats.ok()) << stats.error().message;
    }
    EXPECT_TRUE(stats->drawn);
    const std::vector<std::uint32_t> ids = view->read_feature_ids();
    const auto [vehicle, centre] = vehicle_pixels(ids, size);
    std::size_t buildings = 0;
    for (std::uint32_t id : ids)
      buildings += id < view->scene().features.size() &&
                   is_pick_target(view->scene().features[id].feature_class);
    const std::string png = fresh_temp_dir("phone_frame") + "/phone_" + std::to_string(size.x) +
                            "x" + std::to_string(size.y) + ".png";
    EXPECT_TRUE(write_png(png, view->read_color()).ok());
    std::printf(
        "[ phone ] %dx%d: vehicle %zu px at (%.0f, %.0f), route ahead %zu px, buildings "
        "%.1f %%, sky %.3f, %zu labels placed -> %s\n",
        size.x, size.y, vehicle, centre.x, centre.y, stats->metrics.route_visible_px,
        100.0 * buildings / ids.size(), stats->metrics.sky_share, stats->labels_placed,
        png.c_str());
    // Portrait: the vehicle low and centred, big enough to tap, the route and the city above.
    const double marker_px = view_options_.route_style.vehicle_min_px;  // scaled by density
    EXPECT_GT(double(vehicle), 0.15 * marker_px * marker_px) << "the marker at its phone size";
    EXPECT_NEAR(centre.x, 0.5 * size.x, 0.1 * size.x);
    // kPortraitVehicleY parked; driving, the look-ahead puts it lower.
    EXPECT_GT(centre.y, (kPortraitVehicleY - 0.05) * size.y);
    EXPECT_LT(centre.y, 0.9 * size.y);
    EXPECT_GT(stats->metrics.route_visible_px, std::size_t(size.x) * size.y / 100);
    EXPECT_GT(buildings, ids.size() / 10);
    EXPECT_GT(stats->metrics.sky_share, 0.01);
    EXPECT_LT(stats->metrics.sky_share, 0.5);
    EXPECT_GT(stats->labels_placed, 0u);
  }
}

TEST_F(PhoneGlTest, ATapAFewPixelsOffATargetPicksItAndAnAmbiguousOneTheNearest) {
  const glm::ivec2 size(720, 1600);
  auto view = make_view(size);
  ASSERT_TRUE(view);
  const RoutePolyline& line = *view->route();
  view->set_pose(pose_on(line, 0.3 * line.length_m(), 0.0));
  ASSERT_TRUE(view->render_frame(0.0).ok());
  const std::vector<std::uint32_t> ids = view->read_feature_ids();
  auto target = [&](std::uint32_t id) {
    if (id == kVehicleId || id == kManoeuvreId) return true;
    return id < view->scene().features.size() &&
           is_pick_target(view->scene().features[id].feature_class);
  };
  // Taps on surfaces (street, ground, route) with targets 3..20 px away: the nearest target
  // pixel (brute force over the whole frame) is what the pick must name.
  const int reach = 20;
  ASSERT_LT(reach, 74) << "inside the profile's pick radius";
  std::size_t taps = 0, picked = 0, ambiguous = 0, ambiguous_nearest = 0, vehicle_taps = 0;
  for (int y = reach; y < size.y - reach; y += 37) {
    for (int x = reach; x < size.x - reach; x += 29) {
      const std::uint32_t under = ids[std::size_t(y) * size.x + x];
      if (under == 0 || target(under)) continue;
      double best = INFINITY;
      std::uint32_t best_id = 0;
      std::set<std::uint32_t> in_reach;
      for (int dy = -reach; dy <= reach; ++dy)
        for (int dx = -reach; dx <= reach; ++dx) {
          const std::uint32_t id = ids[std::size_t(y + dy) * size.x + (x + dx)];
          const double d = std::hypot(dx, dy);
          if (!target(id) || d > reach) continue;
          in_reach.insert(id);
          if (d < best) best = d, best_id = id;
        }
      if (best < 3.0 || best_id == 0) continue;
      const PickResult p = view->pick(x, y);
      ++taps;
      picked += p.hit && p.feature_id == best_id;
      vehicle_taps += best_id == kVehicleId;
      if (in_reach.size() >= 2) {
        ++ambiguous;
        ambiguous_nearest += p.feature_id == best_id;
      }
    }
  }
  std::printf(
      "[ phone ] taps off a target: %zu, picked the nearest %zu (ambiguous %zu: nearest "
      "%zu; near the vehicle %zu)\n",
      taps, picked, ambiguous, ambiguous_nearest, vehicle_taps);
  EXPECT_GE(taps, 50u);
  EXPECT_EQ(picked, taps);
  EXPECT_GE(ambiguous, 10u);
  EXPECT_EQ(ambiguous_nearest, ambiguous);
  // Off the vehicle by a few pixels to its side: the vehicle.
  const auto [n, centre] = vehicle_pixels(ids, size);
  ASSERT_GT(n, 0u);
  int edge = int(centre.x);
  while (edge < size.x && ids[std::size_t(centre.y) * size.x + edge] == kVehicleId) ++edge;
  const PickResult off = view->pick(edge + 6, int(centre.y));
  EXPECT_EQ(off.feature_id, kVehicleId) << "6 px right of the vehicle's edge";
  EXPECT_EQ(off.kind, "vehicle");
}

TEST_F(PhoneGlTest, ParkedFramesAreSkippedDrivingFramesDrawn) {
  // 360x780: 10 m/s moves the vehicle more than half a pixel a frame (at 180x390 it may not).
  auto view = make_view({360, 780}, true);
  ASSERT_TRUE(view);
  const RoutePolyline& line = *view->route();
  double t = 0.0, s = 0.3 * line.length_m();
  // Frames at 30 Hz with the vehicle at route position s moving at `speed`: drawn, skipped.
  auto run = [&](int frames, double speed) {
    std::pair<int, int> out{0, 0};
    for (int i = 0; i < frames; ++i) {
      t += 1.0 / 30.0;
      s += speed / 30.0;
      view->set_pose(pose_on(line, s, speed));
      auto st = view->render_frame(t);
      EXPECT_TRUE(st.ok());
      if (!st.ok()) break;
      (st->drawn ? out.first : out.second) += 1;
      EXPECT_EQ(st->frames.drawn + st->frames.skipped, std::uint64_t(t * 30.0 + 0.5));
      EXPECT_TRUE(view->present().ok());
    }
    return out;
  };
  const auto settle = run(200, 0.0);  // parked: the camera and the labels settle
  const auto parked = run(100, 0.0);  // then nothing changes
  const auto driving = run(60, 10.0);
  const auto stopping = run(250, 0.0);  // the look-ahead shrinks back (a second's lag)
  const auto parked_again = run(60, 0.0);
  ASSERT_TRUE(view->set_route(*load_route(route_)).ok());  // a new route while parked
  const auto route_change = run(30, 0.0);
  view->set_night_override(true);  // a day/night switch: the fade is drawn, then nothing
  const auto fade = run(60, 0.0);
  const auto night = run(30, 0.0);
  std::printf(
      "[ pacing ] drawn/skipped: settle %d/%d, parked %d/%d, driving %d/%d, stopping "
      "%d/%d, parked %d/%d, route change %d/%d, night fade %d/%d, night %d/%d\n",
      settle.first, settle.second, parked.first, parked.second, driving.first, driving.second,
      stopping.first, stopping.second, parked_again.first, parked_again.second, route_change.first,
      route_change.second, fade.first, fade.second, night.first, night.second);
  EXPECT_LT(settle.first, 100) << "the first frame and the settling ones draw";
  EXPECT_EQ(parked.first, 0);
  EXPECT_EQ(driving.second, 0) << "every moving frame draws";
  EXPECT_LT(stopping.first, 220);
  EXPECT_EQ(parked_again.first, 0);
  EXPECT_GE(route_change.first, 1);
  EXPECT_LT(route_change.first, 15);
  EXPECT_GE(fade.first, 25) << "the 1 s fade at 30 Hz";
  EXPECT_LT(fade.first, 60);
  EXPECT_EQ(night.first, 0);
}

}  // namespace
}  // namespace berann::test
