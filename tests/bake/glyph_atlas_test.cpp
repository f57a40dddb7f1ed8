#include <gtest/gtest.h>

#include <filesystem>

#include "bake/labels/glyph_atlas.hpp"
#include "bake_test_support.hpp"

namespace berann::bake {
namespace {

TEST(GlyphAtlas, DecodeUtf8) {
  EXPECT_EQ(decode_utf8("Ab"), (std::vector<std::uint32_t>{'A', 'b'}));
  EXPECT_EQ(decode_utf8("\xC3\x89"), (std::vector<std::uint32_t>{0xC9}));        // É
  EXPECT_EQ(decode_utf8("\xE2\x82\xAC"), (std::vector<std::uint32_t>{0x20AC}));  // €
  EXPECT_EQ(decode_utf8("\xFF"
                        "a"),
            (std::vector<std::uint32_t>{0xFFFD, 'a'}));
  EXPECT_EQ(decode_utf8("\xC3"), (std::vector<std::uint32_t>{0xFFFD}));  // truncated
}

TEST(GlyphAtlas, HoldsEveryLabelAndLandmarkNameCodepointAsAnSdf) {
  if (!std::filesystem::exists(kDefaultFontPath))
    GTEST_SKIP() << "no DejaVu font: " << kDefaultFontPath;
  const std::string dir = test::fresh_temp_dir("atlas");
  std::vector<SceneLabel> labels{
      {"Quai de l'\xC3\x89"
       "cluse",
       1,
       {}}};
  auto atlas = write_glyph_atlas(labels, {"Musée Océanographique"}, dir, "glyphs.png");
  ASSERT_TRUE(atlas.ok()) << atlas.error().message;
  EXPECT_TRUE(std::filesystem::file_size(dir + "/glyphs.png") > 1000);
  bool has_e_acute = false, has_landmark_e = false, has_replacement = false;
  for (const GlyphInfo& g : atlas->glyphs) {
    has_landmark_e = has_landmark_e || g.codepoint == 0xE9;  // é of the landmark name
    has_replacement = has_replacement || g.codepoint == 0xFFFD;
    if (g.codepoint == 0xC9) {
      has_e_acute = true;
      EXPECT_GT(g.width, 8);
      EXPECT_GT(g.height, 8);
    }
    EXPECT_LE(g.x + g.width, atlas->width);
    EXPECT_LE(g.y + g.height, atlas->height);
  }
  EXPECT_TRUE(has_e_acute);
  EXPECT_TRUE(has_landmark_e);
  EXPECT_TRUE(has_replacement);
  EXPECT_GE(atlas->glyphs.size(), 95u);
}

TEST(GlyphAtlas, MissingFontIsAnErrorNamingIt) {
  auto atlas =
      write_glyph_atlas({}, {}, test::fresh_temp_dir("atlas_bad"), "g.png", "/no/font.ttf");
  ASSERT_FALSE(atlas.ok());
  EXPECT_NE(atlas.error().message.find("/no/font.ttf"), std::string::npos);
}

}  // namespace
}  // namespace berann::bake
