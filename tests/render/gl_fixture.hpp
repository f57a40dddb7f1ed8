// GL tests run on an EGL surfaceless device (Mesa llvmpipe here and in CI, a real GPU on a
// device machine). Without EGL the tests fail, unless BERANN_SKIP_GL=1 says to skip them.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include <berann/render/gpu_device.hpp>
#include <berann/render/image.hpp>
#include <berann/render/renderer.hpp>

namespace berann::test {

class GlTest : public ::testing::Test {
 protected:
  void SetUp() override;
  std::unique_ptr<Renderer> make_renderer(int width, int height, int lut_texels = 256);
  std::unique_ptr<GpuDevice> device_;
};

// An EGL device with a pbuffer surface of width x height (a window stand-in that presents),
// or the reason there is none.
Result<std::unique_ptr<GpuDevice>> create_pbuffer_device(int width, int height);

// Compares `actual` with the golden image `golden_dir/name.png` (channels within 12, at most
// 0.5 % of the pixels off). On a mismatch it fails and writes `name.actual.png` and
// `name.diff.png` to `out_dir`; BERANN_UPDATE_GOLDEN=1 accepts `actual` as the new golden and
// skips.
void expect_golden(const Image& actual, const std::string& golden_dir, const std::string& out_dir,
                   const std::string& name);

// A flat square marker (two triangles, +Z up) of side `size` centred at `centre`.
void append_marker(Mesh& mesh, const glm::dvec3& centre, double size, std::uint32_t feature_id);

}  // namespace berann::test
