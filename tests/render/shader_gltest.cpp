// Every embedded shader compiles and links; the C++ copies of the GPU contracts match.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <bit>
#include <regex>
#include <string>

#include "berann_shaders.hpp"
#include "render/composite_pass.hpp"
#include "render/geometry_pass.hpp"
#include "render/gl_fixture.hpp"
#include "render/gl_layout.hpp"
#include "render/gl_program.hpp"

namespace berann::test {
namespace {

class ShaderGlTest : public GlTest {};

TEST_F(ShaderGlTest, EveryProgramCompilesAndLinks) {
  const std::pair<const char*, const char*> programs[] = {
      {"geometry.vert", "geometry.frag"},
      {"geometry.vert", "geometry_zoned.frag"},
      {"composite.vert", "composite.frag"},
      {"composite.vert", "depth_read.frag"},
      {"label.vert", "label.frag"},
      {"label.vert", "imposter.frag"},
      {"imposter_atlas.vert", "imposter_atlas.frag"}};
  for (const auto& [vs, fs] : programs) {
    auto p = build_program(vs, fs);
    EXPECT_TRUE(p.ok()) << vs << " + " << fs << ": " << (p.ok() ? "" : p.error().message);
  }
  // Every .vert/.frag in the embedded table belongs to a program above.
  int stages = 0;
  for (const auto& s : shaders::kAll)
    stages += s.name.ends_with(".vert") || s.name.ends_with(".frag");
  EXPECT_EQ(stages, 11);
  // Every geometry vertex shader bends.
  EXPECT_NE(embedded_shader("geometry.vert").find("bend_position("), std::string::npos);
}

// The map style's variants (render/geometry_pass.cpp, composite_pass.cpp): every combination
// of the features compiles and links, and each feature's name is one its shaders test.
TEST_F(ShaderGlTest, EveryVariantCompilesAndLinks) {
  const auto& kGeometry = GeometryPass::kDefineNames;
  const auto& kComposite = CompositePass::kDefineNames;
  const std::string geometry =
      std::string(embedded_shader("geometry.vert")) + std::string(embedded_shader("geometry.frag"));
  for (const char* name : kGeometry)
    EXPECT_TRUE(geometry.find(std::string("#ifdef ") + name) != std::string::npos ||
                geometry.find(std::string("defined(") + name + ")") != std::string::npos)
        << name;
  for (const char* name : kComposite)
    EXPECT_NE(embedded_shader("composite.frag").find(std::string("#ifdef ") + name),
              std::string::npos)
        << name;
  for (unsigned mask = 0; mask < (1u << std::size(kGeometry)); ++mask) {
    const std::string defines = shader_defines(mask, kGeometry);
    EXPECT_EQ(std::count(defines.begin(), defines.end(), '\n'), std::popcount(mask));
    for (const char* fs : {"geometry.frag", "geometry_zoned.frag"}) {
      auto p = build_program("geometry.vert", fs, defines);
      EXPECT_TRUE(p.ok()) << fs << " " << defines << (p.ok() ? "" : p.error().message);
    }
  }
  for (unsigned mask = 0; mask < (1u << std::size(kComposite)); ++mask) {
    auto p = build_program("composite.vert", "composite.frag", shader_defines(mask, kComposite));
    EXPECT_TRUE(p.ok()) << mask << (p.ok() ? "" : p.error().message);
  }
  // A driver's log still names the source's own lines under the defines.
  const ShaderSourceOverride broken("composite.frag",
                                    "#version 300 es\nprecision mediump float;\nvoid main() {\n"
                                    "  undefined_thing;\n}\n");
  auto p = build_program("composite.vert", "composite.frag", shader_defines(3, kComposite));
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().message.find("0:4"), std::string::npos) << p.error().message;
}

TEST_F(ShaderGlTest, BrokenShaderReportsNameAndLog) {
  auto p = build_program("missing.vert", "geometry.frag");
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.error().message, "shader missing.vert is not embedded");
}

int glsl_define(const std::string& name) {
  const std::string text(embedded_shader("attributes.glsl"));
  std::smatch m;
  const std::regex re("#define " + name + " ([0-9]+)");
  return std::regex_search(text, m, re) ? std::stoi(m[1]) : -1;
}

TEST_F(ShaderGlTest, AttributeLocationsAndBendBlockMatchTheCpu) {
  EXPECT_EQ(glsl_define("BERANN_ATTR_POSITION"), gl_layout::kAttrPosition);
  EXPECT_EQ(glsl_define("BERANN_ATTR_NORMAL"), gl_layout::kAttrNormal);
  EXPECT_EQ(glsl_define("BERANN_ATTR_FEATURE_ID"), gl_layout::kAttrFeatureId);
  EXPECT_EQ(glsl_define("BERANN_ATTR_FEATURE_CLASS"), gl_layout::kAttrFeatureClass);
  EXPECT_EQ(glsl_define("BERANN_OUT_COLOR"), gl_layout::kOutColor);
  EXPECT_EQ(glsl_define("BERANN_OUT_FEATURE_ID"), gl_layout::kOutFeatureId);
  EXPECT_EQ(glsl_define("BERANN_CLASS_COLORS"), gl_layout::kClassColors);
  EXPECT_EQ(glsl_define("BERANN_FEATURE_STYLE_WIDTH"), gl_layout::kFeatureStyleWidth);
  {
    const std::string bend(embedded_shader("bend.glsl"));
    std::smatch m;
    ASSERT_TRUE(std::regex_search(bend, m, std::regex("#define BERANN_BEND_ARCS ([0-9]+)")));
    EXPECT_EQ(std::stoi(m[1]), panorama::kArcPieces);
  }
  auto p = build_program("geometry.vert", "geometry.frag");
  ASSERT_TRUE(p.ok());
  const GLuint id = p->id();
  EXPECT_EQ(glGetAttribLocation(id, "a_position"), gl_layout::kAttrPosition);
  EXPECT_EQ(glGetAttribLocation(id, "a_normal"), gl_layout::kAttrNormal);
  EXPECT_EQ(glGetAttribLocation(id, "a_feature_id"), gl_layout::kAttrFeatureId);
  EXPECT_EQ(glGetAttribLocation(id, "a_feature_class"), gl_layout::kAttrFeatureClass);
  const GLuint block = glGetUniformBlockIndex(id, "BendBlock");
  ASSERT_NE(block, GL_INVALID_INDEX);
  GLint size = 0;
  glGetActiveUniformBlockiv(id, block, GL_UNIFORM_BLOCK_DATA_SIZE, &size);
  EXPECT_EQ(size, static_cast<GLint>(sizeof(gl_layout::BendUniforms)));
}

}  // namespace
}  // namespace berann::test
