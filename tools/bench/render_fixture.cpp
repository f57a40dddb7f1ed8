#include "render_fixture.hpp"

#include <numbers>

#include <berann/scene/procedural_city.hpp>
#include "egl/egl_device.hpp"

namespace berann::bench {

FrameParams RenderFixture::frame(int i, double alpha_deg, BendMode mode) const {
  FrameParams f;
  const glm::dvec3 target(-900.0 + 2.0 * i, -52.0, 0.0);
  f.camera =
      place_follow_camera(target, std::numbers::pi / 2.0, Degrees(alpha_deg), renderer->size());
  f.config = panorama::interpolate(presets, Degrees(alpha_deg));
  f.mode = mode;
  return f;
}

Result<RenderFixture> make_render_fixture(int width, int height, int lut_texels) {
  RenderFixture fx;
  auto presets =
      panorama::load_preset_set(BERANN_SOURCE_DIR "/routes/presets/view_angle_table.json");
  if (!presets) return presets.error();
  fx.presets = std::move(presets).value();
  EglOptions egl;
  auto device = create_egl_device(egl);
  if (!device) return device.error();
  fx.device = std::move(device).value();
  RendererOptions ropt;
  ropt.measure_gpu_time = true;  // frames.csv and the benchmarks report GPU time
  ropt.size = {width, height};
  ropt.lut_resolution = lut_texels;
  auto renderer = Renderer::create(ropt);
  if (!renderer) return renderer.error();
  fx.renderer = std::move(renderer).value();
  const ProceduralCity city = build_procedural_city({});
  for (const Mesh& tile : city.tiles) fx.renderer->upload(tile);
  fx.vertices = fx.renderer->vertex_count();
  return fx;
}

}  // namespace berann::bench
