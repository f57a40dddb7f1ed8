// The GLES 3.0 renderer: uploads meshes, draws one bent geometry pass into a G-buffer
// (colour RGBA8, feature id R32UI, depth 32F), near to far after culling with *bent* bounds,
// then one composite pass (sky, edge enhancement) into the output colour. Reads back colour
// and feature ids. Requires the GpuDevice's context to be current on the calling thread.
// Does not own windows or EGL (platform/egl), nor decide the camera (the caller does).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <glm/vec2.hpp>

#include "core/result.hpp"
#include "panorama/preset.hpp"
#include "render/camera.hpp"
#include "render/gl_layout.hpp"
#include "render/gpu_device.hpp"
#include "render/image.hpp"
#include "scene/mesh.hpp"

namespace berann {

struct RendererOptions {
  glm::ivec2 size{1280, 720};
  int lut_resolution = 256;  // texels of the curve LUT (>= 2)
  bool composite = true;     // false: output the G-buffer colour as is
};

struct FrameParams {
  Camera camera;
  panorama::PanoramaConfig config;                      // the interpolated preset for this frame
  gl_layout::BendMode mode = gl_layout::BendMode::lut;  // off = plain perspective
  double ground_z_m = 0.0;                              // reference plane R
  bool cull = true;
};

struct FrameStats {
  double cpu_ms = 0.0;  // culling, uniforms, LUT, command submission
  double gpu_ms = 0.0;  // submit to finish (glFinish)
  std::size_t meshes_drawn = 0;
  std::size_t meshes_culled = 0;
  std::size_t triangles_drawn = 0;
};

class Renderer {
 public:
  static Result<std::unique_ptr<Renderer>> create(const RendererOptions& options);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Returns the mesh's index; empty meshes are accepted and never drawn.
  std::size_t upload(const Mesh& mesh);
  void clear_meshes();
  std::size_t mesh_count() const;
  std::size_t vertex_count() const;
  void set_lut_resolution(int texels);

  Result<FrameStats> draw(const FrameParams& frame);

  glm::ivec2 size() const;
  Image read_color() const;
  std::vector<std::uint32_t> read_feature_ids() const;  // row 0 at the top
  std::uint32_t feature_id_at(int x, int y) const;      // pixel coordinates, top-left origin
  // Copies the output to the device's default framebuffer and presents it.
  Status present(GpuDevice& device) const;

 private:
  struct Impl;
  explicit Renderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace berann
