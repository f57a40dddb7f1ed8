// GL tests run on an EGL surfaceless device (Mesa llvmpipe here and in CI, a real GPU on a
// device machine). Without EGL the tests fail, unless BERANN_SKIP_GL=1 says to skip them.
#pragma once

#include <gtest/gtest.h>

#include <memory>

#include <berann/render/gpu_device.hpp>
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

// A flat square marker (two triangles, +Z up) of side `size` centred at `centre`.
void append_marker(Mesh& mesh, const glm::dvec3& centre, double size, std::uint32_t feature_id);

}  // namespace berann::test
