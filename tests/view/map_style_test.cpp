// The map style file: the shipped one loads and styles streets by road class, bridges and
// block cells; kinds resolve with their ":bridge" suffix; bad files name file, field, reason.
#include <gtest/gtest.h>

#include <berann/view/map_style.hpp>
#include "support/test_data.hpp"

namespace berann {
namespace {

TEST(MapStyle, ShippedStyleColoursRoadClassesBridgesAndCells) {
  auto style = load_map_style(test::source_dir() + "/routes/styles/map.json");
  ASSERT_TRUE(style.ok()) << style.error().message;
  const std::uint8_t motorway = style->index_of(FeatureClass::street, "motorway");
  const std::uint8_t primary = style->index_of(FeatureClass::street, "primary");
  const std::uint8_t path = style->index_of(FeatureClass::street, "path");
  const std::uint8_t bridge = style->index_of(FeatureClass::street, "primary:bridge");
  ASSERT_GT(motorway, 0);
  ASSERT_GT(primary, 0);
  ASSERT_GT(path, 0);
  ASSERT_GT(bridge, 0);
  EXPECT_NE(bridge, primary);
  // A tunnel keeps its kind's colour; an unknown kind or class keeps the class colour.
  EXPECT_EQ(style->index_of(FeatureClass::street, "primary:tunnel"), primary);
  EXPECT_EQ(style->index_of(FeatureClass::street, "racetrack"), 0);
  EXPECT_EQ(style->index_of(FeatureClass::railway, "rail"), 0);
  EXPECT_GT(style->index_of(FeatureClass::building, "block"), 0);
  EXPECT_EQ(style->index_of(FeatureClass::building, "apartments"), 0);
  // Sequential: the motorway darker (stronger) than a primary, a primary than a path.
  std::vector<glm::vec4> day;
  style->colors_at(0.0, day);
  auto luma = [&](std::uint8_t i) { return day[i].r * 0.3f + day[i].g * 0.59f + day[i].b * 0.11f; };
  EXPECT_LT(luma(motorway), luma(primary));
  EXPECT_LT(luma(primary), luma(path));
  // Night colours differ and the palettes carry them.
  const Palette night = with_map_style(Palette::night(), *style, true);
  const Palette dayp = with_map_style(Palette::day(), *style, false);
  EXPECT_NE(night.style_rgba[primary], dayp.style_rgba[primary]);
  EXPECT_GT(night.edge_strength, dayp.edge_strength);
  EXPECT_GT(dayp.tree_spacing_m, 0.0f);
  EXPECT_GT(dayp.shore_px, 0);
}

TEST(MapStyle, BadFilesNameFileFieldAndReason) {
  const std::pair<const char*, const char*> cases[] = {
      {R"({"classes": {"streets": {}}})", "m.json: classes.streets: unknown feature class"},
      {R"({"classes": {"street": {"kinds": {"primary": {"day": "#ff00", "night": "#000000"}}}}})",
       "m.json: classes.street.kinds.primary.day: colour \"#ff00\" is not #rrggbb"},
      {R"({"classes": {"street": {"kinds": {"primary": {"day": [1.2, 0, 0], "night": "#000000"}}}}})",
       "m.json: classes.street.kinds.primary.day[0]: colour component 1.2 outside [0, 1]"},
      {R"({"classes": {"street": {"kinds": {"primary": {"day": "#000000"}}}}})",
       "m.json: classes.street.kinds.primary.night: missing"},
      {R"({"classes": {"street": {"trees": {"day": "#000000", "night": "#000000"}}}})",
       "m.json: classes.street.trees: only the green class has trees"},
      {R"({"classes": {"street": {"colour": 1}}})",
       "m.json: classes.street.colour: unknown member (expected one of kinds, bridge, shore, "
       "trees, hachures)"},
      {R"({"edges": {"feature": 2}})", "m.json: edges.feature: must be in [0, 1], found 2"},
      {R"({"palette": {}})",
       "m.json: palette: unknown member (expected one of name, description, classes, edges, "
       "symbolic)"},
  };
  for (const auto& [json, message] : cases) {
    auto r = parse_map_style(json, "m.json");
    ASSERT_FALSE(r.ok()) << json;
    EXPECT_EQ(r.error().message, message) << json;
  }
}

}  // namespace
}  // namespace berann
