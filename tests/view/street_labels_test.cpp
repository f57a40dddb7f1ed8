// Street label placement on the CPU (street_labels.hpp) and the label style file: labels
// along bent streets never overlap, stay where they are for a small camera move, read left to
// right, fade in and out, and count what they cannot draw.
#include <berann/view/street_labels.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <string>

#include <glm/geometric.hpp>

#include <berann/panorama/preset.hpp>

#include "support/test_data.hpp"

namespace berann {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A fake atlas: printable ASCII and '?', every glyph 16x20 atlas px, advance 18, 32 px font.
GlyphAtlas test_atlas() {
  GlyphAtlas a;
  a.image_file = "glyphs.png";
  a.width = 1024;
  a.height = 256;
  a.pixel_size = 32;
  for (std::uint32_t c = 32; c < 127; ++c) {
    GlyphInfo g;
    g.codepoint = c;
    g.x = int(c % 50) * 20;
    g.y = int(c / 50) * 24;
    g.width = c == ' ' ? 0 : 16;
    g.height = c == ' ' ? 0 : 20;
    g.bearing_x = 1.0f;
    g.bearing_y = 18.0f;
    g.advance = 18.0f;
    a.glyphs.push_back(g);
  }
  return a;
}

// Streets as labels: feature i + 1 of kind `kind`, the polyline as given.
struct StreetSpec {
  std::string text;
  std::string kind;
  std::vector<glm::dvec2> line;
};
Scene street_scene(const std::vector<StreetSpec>& streets) {
  Scene s;
  s.atlas = test_atlas();
  s.features.resize(streets.size() + 1);
  for (std::size_t i = 0; i < streets.size(); ++i) {
    SceneFeature& f = s.features[i + 1];
    f.id = std::uint32_t(i + 1);
    f.feature_class = FeatureClass::street;
    f.kind_index = s.text->add_kind(streets[i].kind).value();
    s.labels.push_back({streets[i].text, f.id, streets[i].line});
  }
  return s;
}

// A grid of east-west and north-south streets ahead of a camera at the origin looking north.
Scene grid_scene() {
  std::vector<StreetSpec> streets;
  for (int k = 0; k < 8; ++k) {
    const double y = 60.0 + 70.0 * k;
    streets.push_back({"Avenue " + std::to_string(k),
                       k % 3 == 0 ? "primary" : "residential",
                       {{-400.0, y}, {400.0, y}}});
    const double x = -300.0 + 85.0 * k;
    streets.push_back({"Rue " + std::to_string(k), "tertiary", {{x, 20.0}, {x, 700.0}}});
  }
  return street_scene(streets);
}

Camera test_camera(double y = 0.0) {
  Camera c;
  c.position_enu = {0.0, y - 120.0, 90.0};
  c.compass_rad = 0.0;
  c.view_angle = Degrees(30.0);
  c.viewport = {1280, 720};
  return c;
}

panorama::Deformation degressive_bend(const Camera& c) {
  auto set = panorama::load_preset_set(test::source_dir() + "/routes/presets/degressive.json");
  EXPECT_TRUE(set.ok());
  return panorama::Deformation(panorama::interpolate(*set, c.view_angle),
                               panorama::BendFrame::from_compass(c.position_enu, 0.0, 0.0));
}

double flat(const glm::dvec2&) {
  return 0.0;
}

bool boxes_meet(const PlacedLabel& a, const PlacedLabel& b) {
  return a.box_min.x < b.box_max.x && b.box_min.x < a.box_max.x && a.box_min.y < b.box_max.y &&
         b.box_min.y < a.box_max.y;
}

std::set<std::size_t> placed_set(const StreetLabelFrame& f) {
  std::set<std::size_t> out;
  for (const PlacedLabel& l : f.labels)
    if (l.placed) out.insert(l.label);
  return out;
}

TEST(StreetLabels, RoadClassRanks) {
  EXPECT_EQ(road_class_rank("motorway"), 0);
  EXPECT_EQ(road_class_rank("primary:bridge"), 1);
  EXPECT_EQ(road_class_rank("primary_link"), 1);
  EXPECT_EQ(road_class_rank("residential:tunnel"), 4);
  EXPECT_EQ(road_class_rank("footway"), 6);
  EXPECT_EQ(road_class_rank("who knows"), 7);
  EXPECT_LT(road_class_rank("secondary"), road_class_rank("tertiary"));
}

// Every glyph box of every placed label is disjoint from every other placed label's, glyph
// for glyph, and the text is between min_px and max_px.
TEST(StreetLabels, PlacedLabelsNeverOverlap) {
  const Scene scene = grid_scene();
  StreetLabeler labeler;
  ASSERT_EQ(labeler.set_scene(scene, flat).labels, scene.labels.size());
  const Camera cam = test_camera();
  const panorama::Deformation bend = degressive_bend(cam);
  StreetLabelFrame frame;
  labeler.place(cam, bend, {}, frame);
  const auto placed = placed_set(frame);
  EXPECT_GE(placed.size(), 6u);
  EXPECT_EQ(frame.quads.size(), frame.glyphs.size());
  for (std::size_t i = 0; i < frame.labels.size(); ++i) {
    for (std::size_t j = i + 1; j < frame.labels.size(); ++j) {
      const PlacedLabel& a = frame.labels[i];
      const PlacedLabel& b = frame.labels[j];
      if (!a.placed || !b.placed || !boxes_meet(a, b)) continue;
      // The union boxes may meet where the streets cross; the glyph boxes may not.
      for (std::size_t ga = a.first_glyph; ga < a.first_glyph + a.glyph_count; ++ga) {
        for (std::size_t gb = b.first_glyph; gb < b.first_glyph + b.glyph_count; ++gb) {
          glm::vec2 amin(1e30f), amax(-1e30f), bmin(1e30f), bmax(-1e30f);
          for (const glm::vec2& c : frame.quads[ga].corner_px) {
            amin = glm::min(amin, c);
            amax = glm::max(amax, c);
          }
          for (const glm::vec2& c : frame.quads[gb].corner_px) {
            bmin = glm::min(bmin, c);
            bmax = glm::max(bmax, c);
          }
          const bool meet =
              amin.x < bmax.x && bmin.x < amax.x && amin.y < bmax.y && bmin.y < amax.y;
          EXPECT_FALSE(meet) << "labels " << a.label << " and " << b.label << " overlap";
        }
      }
    }
  }
  for (const PlacedGlyph& g : frame.glyphs) {
    EXPECT_GE(g.size_px, 12.0f - 1e-3f);
    EXPECT_LE(g.size_px, 20.0f + 1e-3f);
  }
}

// A camera moved 1 m and turned 0.2 degrees keeps the same labels at nearly the same
// places; a driven sequence of small moves never drops and re-adds a label (no flicker).
TEST(StreetLabels, HysteresisKeepsLabelsForSmallMoves) {
  const Scene scene = grid_scene();
  StreetLabeler labeler;
  labeler.set_scene(scene, flat);
  StreetLabelFrame frame;
  Camera cam = test_camera();
  labeler.place(cam, degressive_bend(cam), {}, frame);
  const auto first = placed_set(frame);
  const std::vector<PlacedGlyph> glyphs = frame.glyphs;
  cam.position_enu.y += 1.0;
  cam.compass_rad += 0.2 * M_PI / 180.0;
  labeler.place(cam, degressive_bend(cam), {}, frame);
  EXPECT_EQ(placed_set(frame), first);
  ASSERT_EQ(frame.glyphs.size(), glyphs.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < glyphs.size(); ++i)
    worst = std::max(worst, double(glm::length(frame.glyphs[i].centre_px - glyphs[i].centre_px)));
  EXPECT_LT(worst, 12.0) << "a label jumped along its street";
  // 60 frames of driving at 0.5 m a frame: a label dropped is not back within 8 frames.
  constexpr int kFrames = 60;
  std::vector<std::vector<bool>> on(scene.labels.size(), std::vector<bool>(kFrames, false));
  for (int f = 0; f < kFrames; ++f) {
    cam.position_enu.y += 0.5;
    labeler.place(cam, degressive_bend(cam), {}, frame);
    for (const std::size_t l : placed_set(frame)) on[l][std::size_t(f)] = true;
  }
  std::size_t flickers = 0;
  for (const auto& frames : on)
    for (int f = 1; f < kFrames; ++f)
      if (frames[std::size_t(f)] && !frames[std::size_t(f - 1)])
        for (int g = std::max(0, f - 8); g < f - 1; ++g) flickers += frames[std::size_t(g)];
  EXPECT_EQ(flickers, 0u);
}

// A street drawn east to west still reads left to right: every glyph upright and the text's
// first glyph on the left.
TEST(StreetLabels, TextReadsLeftToRight) {
  for (const bool westward : {false, true}) {
    std::vector<glm::dvec2> line = {{-200.0, 150.0}, {200.0, 150.0}};
    if (westward) std::swap(line[0], line[1]);
    const Scene scene = street_scene({{"Boulevard", "primary", line}});
    StreetLabeler labeler;
    labeler.set_scene(scene, flat);
    StreetLabelFrame frame;
    const Camera cam = test_camera();
    labeler.place(cam, degressive_bend(cam), {}, frame);
    ASSERT_EQ(placed_set(frame).size(), 1u);
    ASSERT_EQ(frame.glyphs.size(), 9u);
    for (const PlacedGlyph& g : frame.glyphs) EXPECT_LT(std::fabs(g.angle_rad), M_PI / 2);
    EXPECT_LT(frame.glyphs.front().centre_px.x, frame.glyphs.back().centre_px.x);
  }
}

// Keep-out boxes (the route ribbon ahead, the vehicle) take their place before any label: a
// label whose every fitting place meets one is not placed, and is placed once they are gone.
TEST(StreetLabels, NoLabelOverAKeepOutBox) {
  const Scene scene = street_scene({{"Boulevard", "primary", {{-200.0, 150.0}, {200.0, 150.0}}}});
  StreetLabeler labeler;
  labeler.set_scene(scene, flat);
  StreetLabelFrame frame;
  const Camera cam = test_camera();
  const panorama::Deformation bend = degressive_bend(cam);
  labeler.place(cam, bend, {}, frame);
  ASSERT_EQ(placed_set(frame).size(), 1u);
  const PlacedLabel& where = frame.labels.front();
  // A band over the whole street on screen, as the route ribbon along it would be.
  const LabelKeepOut band{{0.0f, where.box_min.y - 4.0f},
                          {float(cam.viewport.x), where.box_max.y + 4.0f}};
  labeler.reset_history();
  labeler.place(cam, bend, {}, frame, {&band, 1});
  EXPECT_TRUE(placed_set(frame).empty());
  // A box elsewhere: the label is placed as before.
  const LabelKeepOut corner{{0.0f, 0.0f}, {10.0f, 10.0f}};
  labeler.place(cam, bend, {}, frame, {&corner, 1});
  EXPECT_EQ(placed_set(frame).size(), 1u);
}

// Fades: a new label reaches full opacity after fade_frames; one that leaves the screen is
// gone at once, one that loses its place fades out where it was.
TEST(StreetLabels, FadesInOverFadeFrames) {
  const Scene scene = street_scene({{"Boulevard", "primary", {{-200.0, 150.0}, {200.0, 150.0}}}});
  StreetLabelStyle style;
  style.fade_frames = 4;
  StreetLabeler labeler(style);
  labeler.set_scene(scene, flat);
  StreetLabelFrame frame;
  const Camera cam = test_camera();
  const panorama::Deformation bend = degressive_bend(cam);
  for (int f = 1; f <= 5; ++f) {
    labeler.place(cam, bend, {}, frame);
    ASSERT_EQ(frame.labels.size(), 1u);
    EXPECT_NEAR(frame.labels[0].alpha, std::min(1.0, f / 4.0), 1e-6);
    for (const TextQuad& q : frame.quads) EXPECT_FLOAT_EQ(q.alpha, frame.labels[0].alpha);
  }
  Camera away = cam;
  away.compass_rad = M_PI;  // looking back: the street is behind
  labeler.place(away, degressive_bend(away), {}, frame);
  EXPECT_TRUE(frame.labels.empty());
}

// Bad input: a character not in the atlas is drawn with the replacement glyph and counted;
// labels without text or length, or with a NaN point, are skipped and counted; an atlas
// without glyphs places nothing.
TEST(StreetLabels, MissingGlyphsAndBadLabelsAreCounted) {
  Scene scene =
      street_scene({{"Caf\xC3\xA9 \xE2\x82\xAC", "primary", {{-200.0, 150.0}, {200.0, 150.0}}},
                    {"", "primary", {{-200.0, 300.0}, {200.0, 300.0}}},
                    {"One point", "primary", {{0.0, 200.0}}},
                    {"Not a number", "primary", {{0.0, 200.0}, {kNaN, 250.0}}},
                    {"Zero", "primary", {{5.0, 5.0}, {5.0, 5.0}}}});
  StreetLabeler labeler;
  const StreetLabelReport report = labeler.set_scene(scene, flat);
  EXPECT_EQ(report.labels, 1u);
  EXPECT_EQ(report.skipped_labels, 4u);
  EXPECT_EQ(report.missing_glyphs, 2u);  // é and €
  EXPECT_NE(report.first_problem.find("label 0"), std::string::npos) << report.first_problem;
  StreetLabelFrame frame;
  const Camera cam = test_camera();
  labeler.place(cam, degressive_bend(cam), {}, frame);
  ASSERT_EQ(placed_set(frame).size(), 1u);
  EXPECT_EQ(frame.quads.size(), 5u);  // C a f ? ?, the space has no quad
  const GlyphInfo& question = scene.atlas.glyphs['?' - 32];
  EXPECT_FLOAT_EQ(frame.quads[3].uv_min.x, float(question.x) / scene.atlas.width);
  // A landmark's name is drawn with lay_straight: its missing characters are counted at
  // set_scene and drawn with the same replacement glyph.
  SceneFeature museum;
  museum.id = std::uint32_t(scene.features.size());
  museum.feature_class = FeatureClass::building;
  museum.landmark = true;
  museum.name_text = scene.text->add("Mus\xC3\xA9\x65");
  scene.features.push_back(museum);
  StreetLabeler with_landmark;
  const StreetLabelReport landmark_report = with_landmark.set_scene(scene, flat);
  EXPECT_EQ(landmark_report.missing_glyphs, 3u);  // é, € and the landmark's é
  std::vector<TextQuad> name_quads;
  EXPECT_EQ(with_landmark.lay_straight(scene.name(museum), {100.0f, 100.0f}, 0.0f, 16.0f, 0.5f,
                                       1.0f, name_quads),
            5u);
  ASSERT_EQ(name_quads.size(), 5u);
  EXPECT_FLOAT_EQ(name_quads[3].uv_min.x, float(question.x) / scene.atlas.width);
  // No glyphs at all: nothing is placed, nothing breaks.
  scene.atlas.glyphs.clear();
  StreetLabeler empty;
  EXPECT_EQ(empty.set_scene(scene, flat).labels, 0u);
  empty.place(cam, degressive_bend(cam), {}, frame);
  EXPECT_TRUE(frame.quads.empty());
}

TEST(LabelStyle, ShippedFileLoads) {
  auto style = load_label_style(test::source_dir() + "/routes/styles/labels.json");
  ASSERT_TRUE(style.ok()) << style.error().message;
  EXPECT_DOUBLE_EQ(style->streets.min_px, 12.0);
  EXPECT_DOUBLE_EQ(style->landmarks.min_height_px, 48.0);
}

TEST(LabelStyle, ErrorsNameFileAndField) {
  const std::pair<const char*, const char*> cases[] = {
      {R"({"streets": {"min_px": 20, "max_px": 10}})",
       "x.json: streets.max_px: must be at least min_px (10 < 20)"},
      {R"({"streets": {"fonts": 3}})", "x.json: streets.fonts: unknown member"},
      {R"({"streets": {"text_rgb": [1, 2, 0]}})", "x.json: streets.text_rgb[1]:"},
      {R"({"landmarks": {"max_scale": 0.5}})", "x.json: landmarks.max_scale:"},
      {R"({"streets": {"max_turn_deg": 50, "keep_turn_deg": 40}})",
       "x.json: streets.keep_turn_deg: must be at least max_turn_deg (40 < 50)"},
      {R"({"labels": {}})", "x.json: labels: unknown member"},
      {R"([1])", "x.json: expected an object"},
  };
  for (const auto& [json, message] : cases) {
    auto style = parse_label_style(json, "x.json");
    ASSERT_FALSE(style.ok()) << json;
    EXPECT_EQ(style.error().message.rfind(message, 0), 0u)
        << json << " -> " << style.error().message;
  }
}

}  // namespace
}  // namespace berann
