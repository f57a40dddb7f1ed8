// The render benchmarks' shared set-up: an EGL surfaceless device, a renderer and the
// procedural city uploaded, the shipped view-angle preset table, and the chase camera path.
#pragma once

#include <memory>
#include <string>

#include <berann/core/result.hpp>
#include <berann/panorama/preset.hpp>
#include <berann/render/gpu_device.hpp>
#include <berann/render/renderer.hpp>
#include <berann/view/follow_camera.hpp>

namespace berann::bench {

struct RenderFixture {
  std::unique_ptr<GpuDevice> device;
  std::unique_ptr<Renderer> renderer;
  panorama::PresetSet presets;
  std::size_t vertices = 0;
  // Frame params for step i of the path at view angle alpha.
  FrameParams frame(int i, double alpha_deg, BendMode mode) const;
};

Result<RenderFixture> make_render_fixture(int width, int height, int lut_texels);

}  // namespace berann::bench
