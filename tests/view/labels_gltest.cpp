// Street labels and adaptive landmarks in the rendered image (EGL surfaceless), on the
// synthetic default city baked with its labels: glyphs land on their bent street (the CPU
// twin's projection of the centreline, and the street's own ids in the G-buffer), the text is
// drawn only inside the placed glyph boxes and hidden where the scene stands in front, and a
// landmark's height in the G-buffer never drops below the configured minimum along a drive.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <unordered_map>

#include <glm/geometric.hpp>

#include <berann/core/polyline.hpp>
#include <berann/panorama/preset.hpp>
#include <berann/render/image.hpp>
#include <berann/view/navigation_view.hpp>
#include "../bake/bake_test_support.hpp"
#include "bake/bake_pipeline.hpp"
#include "bake/synth/synth_city.hpp"
#include "render/gl_fixture.hpp"
#include "support/test_data.hpp"

namespace berann::test {
namespace {

constexpr glm::ivec2 kSize{640, 360};

class LabelsGlTest : public GlTest {
 protected:
  static void SetUpTestSuite() {
    bake::SynthOptions synth;
    synth.target_buildings = 600;  // a lighter city: the test is about streets and landmarks
    auto files = bake::write_synth_city(fresh_temp_dir("labels_src"), synth);
    ASSERT_TRUE(files.ok()) << files.error().message;
    bake::BakeInputs in = bake::synth_city_bake_inputs(*files);
    in.preset_paths = bake::shipped_preset_paths(source_dir());
    in.out_dir = fresh_temp_dir("labels_pack");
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
  std::unique_ptr<NavigationView> make_view(const LabelStyle& style) {
    ViewOptions o;
    o.tiles.synchronous = true;  // a still per place: every tile it wants is drawn
    o.size = kSize;
    o.metrics = false;
    o.presets = *panorama::load_preset_set(source_dir() + "/routes/presets/view_angle_table.json");
    o.labels = style;
    auto view = NavigationView::create(*device_, o);
    EXPECT_TRUE(view.ok()) << (view.ok() ? "" : view.error().message);
    if (!view.ok()) return nullptr;
    EXPECT_TRUE((*view)->load_scene_pack(pack_).ok());
    return std::move(view).value();
  }
  // Camera targets every `step_m` along the route, heading along it.
  static std::vector<std::pair<glm::dvec2, double>> drive(const NavigationView& view,
                                                          double step_m) {
    auto route = load_route(route_);
    EXPECT_TRUE(route.ok());
    const RoutePolyline line = to_enu_polyline(*route, LocalFrame(*view.origin()));
    std::vector<std::pair<glm::dvec2, double>> out;
    for (double s = 50.0; s + 60.0 < line.length_m(); s += step_m) {
      const glm::dvec2 a = line.point_at(s), b = line.point_at(s + 20.0);
      out.emplace_back(a, std::atan2(b.x - a.x, b.y - a.y));  // compass
    }
    return out;
  }
  void glyphs_land_on_their_streets();
  void landmarks_keep_their_minimum_screen_height();
  void small_landmarks_turn_into_imposters();
  static inline std::string pack_, route_;
};

LabelStyle magenta_text() {
  auto style = load_label_style(source_dir() + "/routes/styles/labels.json");
  EXPECT_TRUE(style.ok());
  style->streets.text_rgb = {1.0f, 0.0f, 1.0f};
  style->streets.halo_px = 0.0;
  style->landmarks.names = false;
  style->streets.fade_frames = 1;  // full opacity at once: one frame a place
  return *style;
}

bool is_text(const std::uint8_t* px) {
  return px[0] > 200 && px[1] < 90 && px[2] > 200;
}

// At several places along the route: each glyph centre lies within 1 px of the CPU twin's
// projection of its bent street centreline (sampled every metre), within 2 px of a G-buffer
// pixel of its street unless a building hides it there (then it is not drawn); text pixels appear
// only inside the placed glyph boxes, and not where a building stands in front of the street.
void LabelsGlTest::glyphs_land_on_their_streets() {
  auto view = make_view(magenta_text());
  ASSERT_TRUE(view);
  const Scene& scene = view->scene();
  ASSERT_GT(scene.labels.size(), 10u);
  std::size_t glyphs = 0, on_street = 0, hidden = 0, hidden_inked = 0, stray = 0;
  double worst_px = 0.0;
  for (const auto& [at, compass] : drive(*view, 500.0)) {
    view->set_target({at, view->ground_height_at(at)}, compass, 0.0);
    view->set_view_angle_override(Degrees(25.0));
    ASSERT_TRUE(view->render_frame(0.0).ok());
    const Image img = view->read_color();
    if (glyphs == 0) (void)write_png(fresh_temp_dir("labels_frame") + "/frame.png", img);
    const std::vector<std::uint32_t> ids = view->read_feature_ids();
    const StreetLabelFrame& frame = view->street_labels();
    const Camera& cam = view->renderer().last_camera();
    std::vector<std::uint8_t> inside(ids.size(), 0);
    for (const PlacedLabel& l : frame.labels) {
      if (!l.placed) continue;
      // The bent centreline on screen, every metre.
      std::vector<glm::dvec2> line;
      const std::vector<glm::dvec2>& src = scene.labels[l.label].polyline_enu;
      for (std::size_t i = 0; i + 1 < src.size(); ++i) {
        const int n = std::max(1, int(glm::length(src[i + 1] - src[i])));
        for (int k = 0; k <= n; ++k) {
          const glm::dvec2 p = glm::mix(src[i], src[i + 1], double(k) / n);
          const auto px =
              cam.project(view->deformation().point({p, std::max(view->ground_height_at(p), 0.0)}));
          if (px) line.push_back(*px);
        }
      }
      for (std::size_t g = l.first_glyph; g < l.first_glyph + l.glyph_count; ++g) {
        const glm::dvec2 c(frame.glyphs[g].centre_px);
        const double d = distance_to_polyline(line, c);
        worst_px = std::max(worst_px, d);
        EXPECT_LT(d, 1.0) << scene.labels[l.label].text << " glyph " << g - l.first_glyph;
        ++glyphs;
        bool street = false, scene_in_front = false;
        const int cx = int(c.x), cy = int(c.y);
        for (int y = cy - 2; y <= cy + 2; ++y)
          for (int x = cx - 2; x <= cx + 2; ++x) {
            if (x < 0 || y < 0 || x >= kSize.x || y >= kSize.y) continue;
            const std::uint32_t id = ids[std::size_t(y) * kSize.x + x];
            street = street || id == l.feature_id;
            scene_in_front =
                scene_in_front || (id < scene.features.size() &&
                                   scene.features[id].feature_class == FeatureClass::building);
          }
        on_street += street;
        if (!street && scene_in_front) {
          ++hidden;
          hidden_inked +=
              is_text(img.pixel(std::clamp(cx, 0, kSize.x - 1), std::clamp(cy, 0, kSize.y - 1)));
        }
      }
    }
    // Text only inside the glyph boxes (1 px of filtering around them).
    for (const TextQuad& q : frame.quads) {
      glm::vec2 lo(1e30f), hi(-1e30f);
      for (const glm::vec2& c : q.corner_px) {
        lo = glm::min(lo, c);
        hi = glm::max(hi, c);
      }
      for (int y = std::max(0, int(lo.y) - 1); y <= std::min(kSize.y - 1, int(hi.y) + 1); ++y)
        for (int x = std::max(0, int(lo.x) - 1); x <= std::min(kSize.x - 1, int(hi.x) + 1); ++x)
          inside[std::size_t(y) * kSize.x + x] = 1;
    }
    for (int y = 0; y < kSize.y; ++y)
      for (int x = 0; x < kSize.x; ++x)
        stray += is_text(img.pixel(x, y)) && !inside[std::size_t(y) * kSize.x + x];
  }
  std::printf(
      "[ labels ] %zu glyphs, on their street %zu, hidden by buildings %zu (inked %zu), "
      "worst %.3f px from the centreline, %zu stray text pixels\n",
      glyphs, on_street, hidden, hidden_inked, worst_px, stray);
  ASSERT_GE(glyphs, 60u);
  // Where nothing stands in front, the glyph is on its street in the G-buffer.
  EXPECT_GE(double(on_street) / double(glyphs - hidden), 0.85);  // measured 0.905
  EXPECT_LE(hidden_inked, hidden / 10);
  EXPECT_EQ(stray, 0u);
}

// Along the route, each landmark whose pixels are in the frame (not cut by its border) is at
// least min_height_px tall in the G-buffer's ids (max y - min y + 1), or at its max_scale;
// without scaling some are smaller, so the test can fail.
void LabelsGlTest::landmarks_keep_their_minimum_screen_height() {
  LabelStyle style = magenta_text();
  style.landmarks.min_height_px = 30.0;
  style.landmarks.max_scale = 6.0;
  std::size_t checked[2] = {0, 0}, below[2] = {0, 0};
  double lowest[2] = {INFINITY, INFINITY};
  for (const bool scaled : {true, false}) {
    style.landmarks.enabled = scaled;
    auto view = make_view(style);
    ASSERT_TRUE(view);
    const Scene& scene = view->scene();
    for (const auto& [at, compass] : drive(*view, 300.0)) {
      view->set_target({at, view->ground_height_at(at)}, compass, 0.0);
      view->set_view_angle_override(Degrees(25.0));
      ASSERT_TRUE(view->render_frame(0.0).ok());
      const std::vector<std::uint32_t> ids = view->read_feature_ids();
      struct Extent {
        int y0 = 1 << 30, y1 = -1;
        bool border = false;
      };
      std::unordered_map<std::uint32_t, Extent> seen;
      for (const LandmarkScale& l : view->landmarks()) seen[l.feature_id];
      for (int y = 0; y < kSize.y; ++y)
        for (int x = 0; x < kSize.x; ++x) {
          const auto it = seen.find(ids[std::size_t(y) * kSize.x + x]);
          if (it == seen.end()) continue;
          it->second.y0 = std::min(it->second.y0, y);
          it->second.y1 = std::max(it->second.y1, y);
          it->second.border =
              it->second.border || y == 0 || x == 0 || y == kSize.y - 1 || x == kSize.x - 1;
        }
      for (const LandmarkScale& l : view->landmarks()) {
        const Extent& e = seen[l.feature_id];
        if (e.y1 < 0 || e.border || !l.in_view) continue;
        // Only where its foot is seen: a building in front may hide its lower part.
        const Camera& cam = view->renderer().last_camera();
        const auto foot = cam.project(view->deformation().point(l.pivot_enu));
        if (!foot || foot->x < 0 || foot->y < 0 || foot->x >= kSize.x || foot->y >= kSize.y)
          continue;
        const std::uint32_t at_foot = ids[std::size_t(foot->y) * kSize.x + std::size_t(foot->x)];
        const bool foot_hidden = at_foot != l.feature_id && at_foot < scene.features.size() &&
                                 scene.features[at_foot].feature_class == FeatureClass::building;
        if (foot_hidden) continue;
        if (scaled && l.scale >= float(style.landmarks.max_scale)) continue;
        const double h = e.y1 - e.y0 + 1;
        ++checked[scaled];
        lowest[scaled] = std::min(lowest[scaled], h);
        if (h < style.landmarks.min_height_px - 1.0) {
          ++below[scaled];
          EXPECT_FALSE(scaled) << scene.name(scene.features[l.feature_id]) << " " << h
                               << " px at scale " << l.scale << ", axis " << l.screen_height_px
                               << " px";
        }
      }
    }
  }
  std::printf(
      "[ landmarks ] scaled: %zu in view, lowest %.0f px, %zu below; unscaled: %zu in "
      "view, lowest %.0f px, %zu below\n",
      checked[1], lowest[1], below[1], checked[0], lowest[0], below[0]);
  EXPECT_GE(checked[1], 3u);
  EXPECT_GT(below[0], 0u) << "the drive never shows a landmark smaller than the minimum";
}

// A landmark that max_scale cannot bring to the minimum turns into its imposter: the opacity
// rises by 1/imposter_fade_frames a frame (a transition, never a switch in one frame), the
// frame stats count it, and its picture is drawn where it stands (the frame differs there from
// the same frame without imposters).
void LabelsGlTest::small_landmarks_turn_into_imposters() {
  LabelStyle style = magenta_text();
  style.streets.enabled = false;
  style.landmarks.min_height_px = 400.0;  // beyond any landmark here at max_scale 1.5
  style.landmarks.max_scale = 1.5;
  style.landmarks.imposter_fade_frames = 4;
  auto with = make_view(style);
  style.landmarks.imposters = false;
  auto without = make_view(style);
  ASSERT_TRUE(with && without);
  std::size_t checked = 0;
  for (const auto& [at, compass] : drive(*with, 300.0)) {
    std::vector<float> opacity;
    std::size_t slot = SIZE_MAX;
    ViewFrameStats last;
    for (int f = 0; f < 6; ++f) {
      for (NavigationView* v : {with.get(), without.get()}) {
        v->set_target({at, v->ground_height_at(at)}, compass, 0.0);
        v->set_view_angle_override(Degrees(25.0));
        auto stats = v->render_frame(0.1 * f);
        ASSERT_TRUE(stats.ok());
        if (v == with.get()) last = *stats;
      }
      const std::vector<LandmarkScale>& lm = with->landmarks();
      if (slot == SIZE_MAX)
        for (std::size_t i = 0; i < lm.size(); ++i)
          if (lm[i].in_view && lm[i].too_small && lm[i].base_px.x > 40 &&
              lm[i].base_px.x < kSize.x - 40 && lm[i].base_px.y > 60 && lm[i].base_px.y < kSize.y)
            slot = i;
      if (slot == SIZE_MAX) break;
      opacity.push_back(lm[slot].imposter);
    }
    if (slot == SIZE_MAX) continue;
    ++checked;
    ASSERT_EQ(opacity.size(), 6u);
    // From where it was (a landmark still in view after the jump keeps its imposter).
    if (checked == 1) {
      EXPECT_NEAR(opacity[0], 0.25, 1e-5);
    }
    for (std::size_t f = 1; f < opacity.size(); ++f)
      EXPECT_NEAR(opacity[f], std::min(1.0f, opacity[f - 1] + 0.25f), 1e-5) << "frame " << f;
    EXPECT_FLOAT_EQ(opacity.back(), 1.0f);
    EXPECT_GE(last.render.imposters, 1u);
    // Its picture: the frame differs from the frame without imposters above its base.
    const LandmarkScale& l = with->landmarks()[slot];
    const Image a = with->read_color(), b = without->read_color();
    std::size_t box = 0, differ = 0;
    const int h = int(style.landmarks.imposter_px);
    for (int y = int(l.base_px.y) - h + 4; y < int(l.base_px.y) - 2; ++y)
      for (int x = int(l.base_px.x) - 6; x <= int(l.base_px.x) + 6; ++x) {
        if (x < 0 || y < 0 || x >= kSize.x || y >= kSize.y) continue;
        ++box;
        const std::uint8_t *p = a.pixel(x, y), *q = b.pixel(x, y);
        differ += std::abs(int(p[0]) - int(q[0])) + std::abs(int(p[1]) - int(q[1])) +
                      std::abs(int(p[2]) - int(q[2])) >
                  30;
      }
    EXPECT_GT(differ, box / 2) << "no imposter drawn at " << l.base_px.x << "," << l.base_px.y;
    if (checked >= 2) break;
  }
  std::printf("[ imposters ] %zu places with a landmark turned into its imposter\n", checked);
  EXPECT_GE(checked, 1u);
}

// One test, so the city is baked once per process (ctest runs each test in its own).
TEST_F(LabelsGlTest, LabelsAndLandmarksOnTheDefaultCity) {
  glyphs_land_on_their_streets();
  landmarks_keep_their_minimum_screen_height();
  small_landmarks_turn_into_imposters();
}

}  // namespace
}  // namespace berann::test
