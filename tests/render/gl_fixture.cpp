#include "render/gl_fixture.hpp"

#include <cstdlib>
#include <string>

#include <berann/scene/procedural_city.hpp>
#include "egl/egl_device.hpp"

namespace berann::test {

void GlTest::SetUp() {
  auto device = create_egl_device(EglOptions{});
  if (!device) {
    const char* skip = std::getenv("BERANN_SKIP_GL");
    if (skip && std::string(skip) == "1")
      GTEST_SKIP() << "no EGL device (BERANN_SKIP_GL=1): " << device.error().message;
    FAIL() << "no EGL device: " << device.error().message
           << " (set BERANN_SKIP_GL=1 to skip GL tests)";
  }
  device_ = std::move(device).value();
}

std::unique_ptr<Renderer> GlTest::make_renderer(int width, int height, int lut_texels) {
  RendererOptions o;
  o.size = {width, height};
  o.lut_resolution = lut_texels;
  auto r = Renderer::create(o);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
  return r.ok() ? std::move(r).value() : nullptr;
}

Result<std::unique_ptr<GpuDevice>> create_pbuffer_device(int width, int height) {
  EglOptions o;
  o.kind = EglSurfaceKind::pbuffer;
  o.width = width;
  o.height = height;
  return create_egl_device(o);
}

void append_marker(Mesh& mesh, const glm::dvec3& centre, double size, std::uint32_t feature_id) {
  const glm::vec3 corner(centre - mesh.origin_enu - glm::dvec3(0.5 * size, 0.5 * size, 0.0));
  const float s = static_cast<float>(size);
  append_quad_grid(mesh, corner, glm::vec3(s, 0, 0), glm::vec3(0, s, 0), 1, 1, feature_id,
                   FeatureClass::marker);
}

}  // namespace berann::test
