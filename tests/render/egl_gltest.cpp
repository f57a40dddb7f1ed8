#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include "egl/egl_device.hpp"
#include "egl/egl_fault_seam.hpp"
#include "render/gl_fixture.hpp"

namespace berann::test {
namespace {

struct EglFailure {
  const char* call;
  const char* message;
};

TEST(EglDevice, FailuresNameTheCallAndDecodeTheError) {
  const EglFailure cases[] = {
      {"eglGetPlatformDisplayEXT", "eglGetPlatformDisplayEXT: EGL_BAD_MATCH"},
      {"eglInitialize", "eglInitialize: EGL_BAD_MATCH"},
      {"eglBindAPI", "eglBindAPI: EGL_BAD_MATCH"},
      {"eglChooseConfig", "eglChooseConfig: EGL_BAD_MATCH"},
      {"eglCreateContext", "eglCreateContext: EGL_BAD_MATCH"},
  };
  for (const EglFailure& tc : cases) {
    auto d = create_egl_device_with_faults(EglOptions{}, EglFaults{tc.call});
    ASSERT_FALSE(d.ok()) << tc.call;
    EXPECT_EQ(d.error().message, tc.message);
  }
  EglOptions pbuffer;
  pbuffer.kind = EglSurfaceKind::pbuffer;
  pbuffer.width = 0;
  pbuffer.height = 100;
  auto d = create_egl_device(pbuffer);
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().message, "eglCreatePbufferSurface: size 0x100 must be positive");
  EXPECT_EQ(egl_error_name(0x3009), "EGL_BAD_MATCH");
  EXPECT_EQ(egl_error_name(0x1234), "EGL error 0x1234");
}

TEST(EglDevice, PbufferRendersAndPresents) {
  auto device = create_pbuffer_device(64, 48);
  if (!device) GTEST_SKIP() << "pbuffer not offered here: " << device.error().message;
  EXPECT_EQ((*device)->surface_size(), glm::ivec2(64, 48));
  RendererOptions ro;
  ro.size = {64, 48};
  auto renderer = Renderer::create(ro);
  ASSERT_TRUE(renderer.ok()) << renderer.error().message;
  ASSERT_TRUE((*renderer)->draw(FrameParams{}).ok());
  EXPECT_TRUE((*renderer)->present(**device).ok());
  EXPECT_NE((*device)->description().find("EGL"), std::string::npos);
}

TEST(Renderer, RejectsImpossibleSizes) {
  auto device = create_egl_device(EglOptions{});
  if (!device) GTEST_SKIP() << device.error().message;
  RendererOptions ro;
  ro.size = {0, 720};
  auto r = Renderer::create(ro);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, "renderer size 0x720 outside 1..8192");
}

}  // namespace
}  // namespace berann::test
