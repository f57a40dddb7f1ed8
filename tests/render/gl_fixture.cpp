#include "render/gl_fixture.hpp"

#include <cstdlib>
#include <string>

#include <berann/core/file_io.hpp>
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

void expect_golden(const Image& actual, const std::string& golden_dir, const std::string& out_dir,
                   const std::string& name) {
  const std::string golden_path = golden_dir + "/" + name + ".png";
  const char* update = std::getenv("BERANN_UPDATE_GOLDEN");
  if (update && std::string(update) == "1") {
    EXPECT_TRUE(write_png(golden_path, actual).ok());
    GTEST_SKIP() << "accepted new golden " << golden_path;
  }
  auto golden = read_png(golden_path);
  EXPECT_TRUE(golden.ok()) << (golden.ok() ? "" : golden.error().message)
                           << " (BERANN_UPDATE_GOLDEN=1 accepts the current frame)";
  if (!golden.ok()) return;
  constexpr int kTolerance = 12;
  const ImageDiff diff = compare_images(*golden, actual, kTolerance);
  if (diff.differing_fraction <= 0.005) return;
  (void)make_directories(out_dir);
  (void)write_png(out_dir + "/" + name + ".actual.png", actual);
  (void)write_png(out_dir + "/" + name + ".diff.png", diff.diff);
  ADD_FAILURE() << name << ": " << diff.differing_pixels << " pixels ("
                << 100.0 * diff.differing_fraction << "%) differ by more than " << kTolerance
                << "; see " << out_dir << "/" << name
                << ".{actual,diff}.png; BERANN_UPDATE_GOLDEN=1 accepts";
}

}  // namespace berann::test
