#include <berann/render/renderer.hpp>

#include <GLES3/gl3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string_view>

#include <glm/common.hpp>
#include <glm/matrix.hpp>

#include <berann/core/elapsed.hpp>
#include <berann/render/draw_list.hpp>
#include <berann/render/palette.hpp>
#include "render/bend_resources.hpp"
#include "render/composite_pass.hpp"
#include "render/depth_reader.hpp"
#include "render/feature_styles.hpp"
#include "render/gbuffer.hpp"
#include "render/geometry_pass.hpp"
#include "render/gl_program.hpp"
#include "render/gpu_mesh.hpp"
#include "render/imposter_pass.hpp"
#include "render/label_pass.hpp"

namespace berann {
namespace {

using Clock = SteadyClock;
constexpr int kReleased = -2;  // a mesh_layers value: the slot is free

// A rasterizer on the CPU that bins the whole frame before drawing it (Mesa's).
bool software_rasterizer() {
  const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  if (renderer == nullptr) return false;
  const std::string_view name(renderer);
  return name.find("llvmpipe") != std::string_view::npos ||
         name.find("softpipe") != std::string_view::npos;
}

}  // namespace

struct Renderer::Impl {
  RendererOptions options;
  Palette palette = Palette::day();
  GBuffer gbuffer;
  BendResources bend;
  GeometryPass geometry;
  CompositePass composite;
  DepthReader depth_reader;
  LabelPass labels;
  ImposterPass imposters;
  FeatureStyleTextures feature_styles;
  Camera last_camera;
  std::vector<std::uint32_t> id_scratch;  // the id read-back, kept between frames
  int id_read_single = -1;  // 1: ids read as RED_INTEGER, 0: as RGBA_INTEGER, -1: not asked yet
  std::vector<GpuMesh> meshes;
  std::vector<Aabb> mesh_bounds;                     // parallel to meshes, for the draw list
  std::vector<std::vector<Aabb>> mesh_chunk_bounds;  // parallel to meshes: their chunks'
  std::vector<int> mesh_layers;  // parallel to meshes: Renderer::kAlwaysDrawn or a LoA index
  std::vector<std::uint8_t> mesh_ground;  // parallel to meshes: GpuMesh::ground, for the draw list
  std::vector<std::size_t> free_slots;    // released indices, reused by upload
  std::vector<GpuMesh> overlays;
  std::vector<LandmarkScaleTexel> landmark_scales;  // written with each frame's camera
  std::size_t vertices = 0;
  panorama::Deformation deformation{panorama::BendFrame{}};  // rebuilt in place every frame
  const panorama::Deformation* last_bend = &deformation;     // the bend of the last frame
  DrawList draw_list;

  ~Impl() {
    for (GpuMesh& m : meshes) release_gpu_mesh(m);
    for (GpuMesh& m : overlays) release_gpu_mesh(m);
  }
  GLuint read_fbo() const {
    return options.composite ? gbuffer.output_fbo() : gbuffer.gbuffer_fbo();
  }
};

Renderer::Renderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Renderer::~Renderer() = default;

Result<std::unique_ptr<Renderer>> Renderer::create(const RendererOptions& options) {
  if (options.size.x <= 0 || options.size.y <= 0 || options.size.x > 8192 || options.size.y > 8192)
    return Error{"renderer size " + std::to_string(options.size.x) + "x" +
                 std::to_string(options.size.y) + " outside 1..8192"};
  if (!glGetString(GL_VERSION)) return Error{"Renderer::create: no current GL context"};
  // GLES 3.0 promises 2048 texels and viewport pixels a side: a phone's 2340 rows need a GPU
  // that offers more (nearly all do); one that does not is told so, not drawn into black.
  GLint max_texture = 0, max_viewport[2] = {0, 0};
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_texture);
  glGetIntegerv(GL_MAX_VIEWPORT_DIMS, max_viewport);
  const int side = std::max(options.size.x, options.size.y);
  if (side > max_texture || options.size.x > max_viewport[0] || options.size.y > max_viewport[1])
    return Error{"renderer size " + std::to_string(options.size.x) + "x" +
                 std::to_string(options.size.y) + " exceeds this GPU's GL_MAX_TEXTURE_SIZE " +
                 std::to_string(max_texture) + " / GL_MAX_VIEWPORT_DIMS " +
                 std::to_string(max_viewport[0]) + "x" + std::to_string(max_viewport[1]) +
                 " (GLES 3.0 promises 2048)"};
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  if (Status s = impl->geometry.create(impl->palette); !s.ok()) return s.error();
  if (software_rasterizer()) impl->geometry.set_batch_triangles(options.software_batch_triangles);
  if (Status s = impl->composite.create(impl->palette); !s.ok()) return s.error();
  if (Status s = impl->gbuffer.create(options.size); !s.ok()) return s.error();
  if (Status s = impl->depth_reader.create(); !s.ok()) return s.error();
  if (Status s = impl->labels.create(); !s.ok()) return s.error();
  if (Status s = impl->imposters.create(); !s.ok()) return s.error();
  impl->bend.create(options.lut_resolution);
  impl->feature_styles.create();
  if (GLenum e = glGetError(); e != GL_NO_ERROR)
    return Error{"Renderer::create: " + gl_error_name(e)};
  return std::unique_ptr<Renderer>(new Renderer(std::move(impl)));
}

void Renderer::set_lut_resolution(int texels) {
  impl_->bend.set_lut_resolution(texels);
}

std::size_t Renderer::upload(const Mesh& mesh, int layer) {
  Impl& m = *impl_;
  std::size_t index = m.meshes.size();
  if (!m.free_slots.empty()) {
    index = m.free_slots.back();
    m.free_slots.pop_back();
  } else {
    m.meshes.emplace_back();
    m.mesh_bounds.emplace_back();
    m.mesh_chunk_bounds.emplace_back();
    m.mesh_layers.emplace_back();
    m.mesh_ground.emplace_back();
  }
  m.meshes[index] = upload_gpu_mesh(mesh);
  m.mesh_bounds[index] = m.meshes[index].bounds;
  m.mesh_chunk_bounds[index] = m.meshes[index].chunk_bounds;
  m.mesh_layers[index] = layer;
  m.mesh_ground[index] = m.meshes[index].ground;
  m.vertices += mesh.vertices.size();
  return index;
}

void Renderer::release(std::size_t index) {
  Impl& m = *impl_;
  BERANN_CHECK(index < m.meshes.size(), "Renderer::release: no such mesh");
  if (m.mesh_layers[index] == kReleased) return;
  m.vertices -= m.meshes[index].vertex_count;
  release_gpu_mesh(m.meshes[index]);
  m.meshes[index] = GpuMesh{};
  m.mesh_bounds[index] = Aabb{glm::dvec3(1.0), glm::dvec3(0.0)};
  m.mesh_chunk_bounds[index].clear();
  m.mesh_layers[index] = kReleased;
  m.free_slots.push_back(index);
}

void Renderer::clear_meshes() {
  for (GpuMesh& m : impl_->meshes) release_gpu_mesh(m);
  impl_->meshes.clear();
  impl_->mesh_bounds.clear();
  impl_->mesh_chunk_bounds.clear();
  impl_->mesh_layers.clear();
  impl_->mesh_ground.clear();
  impl_->free_slots.clear();
  impl_->vertices = 0;
}

std::size_t Renderer::add_overlay() {
  impl_->overlays.emplace_back();
  return impl_->overlays.size() - 1;
}

void Renderer::set_overlay(std::size_t slot, const Mesh& mesh) {
  BERANN_CHECK(slot < impl_->overlays.size(), "Renderer::set_overlay: no such slot");
  update_gpu_mesh(impl_->overlays[slot], mesh);
}

void Renderer::set_feature_bases(std::uint32_t count, std::uint32_t first, std::uint32_t last,
                                 const FeatureBaseWriter& write) {
  impl_->feature_styles.set_bases(count, first, last, write);
}

void Renderer::set_feature_bases(std::span<const float> base_z_m) {
  const auto count = static_cast<std::uint32_t>(base_z_m.size());
  set_feature_bases(count, 0, count == 0 ? 0 : count - 1,
                    [base_z_m](std::uint32_t first, std::span<glm::vec4> bases) {
                      for (std::size_t i = 0; i < bases.size(); ++i)
                        bases[i] = glm::vec4(base_z_m[first + i], 0.0f, 0.0f, -1.0f);
                    });
}

void Renderer::set_feature_styles(std::span<const FeatureStyle> styles) {
  impl_->feature_styles.set_styles(styles);
}

void Renderer::set_landmark_scales(std::span<const LandmarkScaleTexel> scales) {
  impl_->landmark_scales.assign(scales.begin(), scales.end());
}

void Renderer::set_palette(const Palette& palette) {
  impl_->palette = palette;
  impl_->geometry.set_palette(palette);
  impl_->composite.set_palette(palette);
}

const Palette& Renderer::palette() const {
  return impl_->palette;
}

void Renderer::set_text_atlas(const SdfAtlasImage& atlas) {
  impl_->labels.set_atlas(atlas);
}

void Renderer::set_text(std::span<const TextQuad> quads, const TextStyle& style) {
  impl_->labels.set_quads(quads, style);
}

std::vector<ImposterCell> Renderer::set_imposter_sources(std::span<const ImposterSource> sources) {
  return impl_->imposters.set_sources(sources);
}

void Renderer::set_imposters(std::span<const TextQuad> imposters,
                             std::span<const TextQuad> probes) {
  impl_->imposters.set_quads(imposters, probes);
}

ProbeResult Renderer::imposter_probe(std::size_t slot) const {
  return impl_->imposters.probe(slot);
}

std::size_t Renderer::mesh_count() const {
  return impl_->meshes.size();
}
std::size_t Renderer::vertex_count() const {
  return impl_->vertices;
}
glm::ivec2 Renderer::size() const {
  return impl_->options.size;
}
const panorama::Deformation& Renderer::deformation() const {
  return *impl_->last_bend;
}

Result<FrameStats> Renderer::draw(const FrameParams& frame) {
  Impl& m = *impl_;
  FrameStats stats;
  const auto t0 = Clock::now();
  Camera camera = frame.camera;
  camera.viewport = m.options.size;
  m.last_camera = camera;
  const glm::dvec3 cam = camera.position_enu;
  if (frame.deformation != nullptr) {
    m.last_bend = frame.deformation;  // the caller's, used as it is (no copy per frame)
  } else {
    const auto bend_frame =
        panorama::BendFrame::from_compass(cam, camera.compass_rad, frame.ground_z_m);
    if (frame.mode == BendMode::off)
      m.deformation.reset_identity(bend_frame);
    else
      m.deformation.reset(frame.config, bend_frame);
    m.last_bend = &m.deformation;
  }
  const panorama::Deformation& bend = *m.last_bend;
  m.feature_styles.set_landmark_scales(m.landmark_scales, cam);
  m.bend.update(bend, frame.mode);
  m.bend.bind();

  const auto t_list = Clock::now();
  DrawZones zones;
  zones.zones = &frame.zones;
  zones.layers = m.mesh_layers;
  zones.forward = bend.frame().forward;
  m.draw_list.build(m.mesh_bounds, bend, camera, frame.cull, frame.enabled, zones,
                    m.mesh_chunk_bounds, m.mesh_ground);
  stats.draw_list_ms = ms_since(t_list);
  stats.meshes_culled = m.draw_list.culled();
  stats.chunks_culled = m.draw_list.chunks_culled();
  const GeometryPassStats g =
      m.geometry.draw(m.gbuffer, m.meshes, m.draw_list, m.overlays, m.feature_styles,
                      camera.view_projection(), cam, m.mesh_layers, frame.zones);
  stats.meshes_drawn = g.meshes_drawn;
  stats.meshes_zoned = g.meshes_zoned;
  stats.meshes_out_of_zone = m.draw_list.out_of_zone();
  stats.triangles_drawn = g.triangles_drawn;
  if (m.options.composite) {
    m.composite.draw(m.gbuffer);
    if (m.options.overlay_xray_alpha > 0.0f)
      m.geometry.draw_xray(m.gbuffer, m.overlays, cam, m.options.overlay_xray_alpha);
    m.labels.draw(m.gbuffer);
    stats.text_quads = m.labels.quad_count();
    m.imposters.draw(m.gbuffer);
    stats.imposters = m.imposters.imposter_count();
  }
  stats.cpu_ms = ms_since(t0);
  if (m.options.measure_gpu_time) {
    const auto t1 = Clock::now();
    glFinish();
    stats.gpu_ms = ms_since(t1);
  }
  if (GLenum e = glGetError(); e != GL_NO_ERROR)
    return Error{"Renderer::draw: " + gl_error_name(e)};
  return stats;
}

Image Renderer::read_color() const {
  const glm::ivec2 s = impl_->options.size;
  Image img;
  img.width = s.x;
  img.height = s.y;
  img.rgba.resize(std::size_t(s.x) * s.y * 4);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, impl_->read_fbo());
  glReadBuffer(GL_COLOR_ATTACHMENT0);
  glReadPixels(0, 0, s.x, s.y, GL_RGBA, GL_UNSIGNED_BYTE, img.rgba.data());
  // GL rows start at the bottom; images at the top.
  const std::size_t row = std::size_t(s.x) * 4;
  std::vector<std::uint8_t> tmp(row);
  for (int y = 0; y < s.y / 2; ++y) {
    std::uint8_t* a = &img.rgba[std::size_t(y) * row];
    std::uint8_t* b = &img.rgba[std::size_t(s.y - 1 - y) * row];
    std::copy(a, a + row, tmp.begin());
    std::copy(b, b + row, a);
    std::copy(tmp.begin(), tmp.end(), b);
  }
  return img;
}

std::vector<std::uint32_t> Renderer::read_feature_ids() const {
  std::vector<std::uint32_t> ids;
  read_feature_ids(ids);
  return ids;
}

void Renderer::read_feature_ids(std::vector<std::uint32_t>& ids) const {
  const glm::ivec2 s = impl_->options.size;
  read_feature_ids({0, 0}, s, ids);
}

void Renderer::read_feature_ids(glm::ivec2 min, glm::ivec2 size,
                                std::vector<std::uint32_t>& ids) const {
  const glm::ivec2 s = impl_->options.size;
  const glm::ivec2 lo = glm::clamp(min, glm::ivec2(0), s);
  const glm::ivec2 hi = glm::clamp(min + glm::max(size, glm::ivec2(0)), lo, s);
  const int w = hi.x - lo.x, h = hi.y - lo.y;
  ids.resize(std::size_t(w) * h);
  if (w == 0 || h == 0) return;
  glBindFramebuffer(GL_READ_FRAMEBUFFER, impl_->gbuffer.gbuffer_fbo());
  glReadBuffer(GL_COLOR_ATTACHMENT1);
  // GLES 3.0 guarantees RGBA_INTEGER / UNSIGNED_INT for an R32UI attachment; the
  // implementation's own format, when it is RED_INTEGER (Mesa's), reads a quarter of that.
  if (impl_->id_read_single < 0) {
    GLint format = 0, type = 0;
    glGetIntegerv(GL_IMPLEMENTATION_COLOR_READ_FORMAT, &format);
    glGetIntegerv(GL_IMPLEMENTATION_COLOR_READ_TYPE, &type);
    impl_->id_read_single = format == GL_RED_INTEGER && type == GL_UNSIGNED_INT ? 1 : 0;
  }
  const int channels = impl_->id_read_single == 1 ? 1 : 4;
  std::vector<std::uint32_t>& raw = impl_->id_scratch;
  raw.resize(std::size_t(w) * h * channels);
  glReadPixels(lo.x, s.y - hi.y, w, h, channels == 1 ? GL_RED_INTEGER : GL_RGBA_INTEGER,
               GL_UNSIGNED_INT, raw.data());
  for (int y = 0; y < h; ++y)  // GL rows run bottom-up
    for (int x = 0; x < w; ++x)
      ids[std::size_t(h - 1 - y) * w + x] = raw[(std::size_t(y) * w + x) * channels];
}

std::uint32_t Renderer::feature_id_at(int x, int y) const {
  const glm::ivec2 s = impl_->options.size;
  if (x < 0 || y < 0 || x >= s.x || y >= s.y) return 0;
  std::uint32_t px[4] = {0, 0, 0, 0};
  glBindFramebuffer(GL_READ_FRAMEBUFFER, impl_->gbuffer.gbuffer_fbo());
  glReadBuffer(GL_COLOR_ATTACHMENT1);
  glReadPixels(x, s.y - 1 - y, 1, 1, GL_RGBA_INTEGER, GL_UNSIGNED_INT, px);
  return px[0];
}

std::optional<glm::dvec3> Renderer::bent_point_at(int x, int y) const {
  const glm::ivec2 s = impl_->options.size;
  if (x < 0 || y < 0 || x >= s.x || y >= s.y) return std::nullopt;
  const std::optional<float> depth = impl_->depth_reader.depth_at(impl_->gbuffer, x, s.y - 1 - y);
  if (!depth || !(*depth < 1.0f)) return std::nullopt;
  const Camera& cam = impl_->last_camera;
  const glm::dvec4 ndc(2.0 * (x + 0.5) / s.x - 1.0, 1.0 - 2.0 * (y + 0.5) / s.y,
                       2.0 * double(*depth) - 1.0, 1.0);
  const glm::dvec4 rel = glm::inverse(cam.view_projection()) * ndc;
  if (!(std::fabs(rel.w) > 0.0)) return std::nullopt;
  return cam.position_enu + glm::dvec3(rel) / rel.w;
}

const Camera& Renderer::last_camera() const {
  return impl_->last_camera;
}

Status Renderer::present(GpuDevice& device) const {
  const glm::ivec2 surface = device.surface_size();
  if (surface.x == 0 || surface.y == 0) return ok_status();
  const glm::ivec2 s = impl_->options.size;
  glBindFramebuffer(GL_READ_FRAMEBUFFER, impl_->read_fbo());
  glReadBuffer(GL_COLOR_ATTACHMENT0);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
  glBlitFramebuffer(0, 0, s.x, s.y, 0, 0, surface.x, surface.y, GL_COLOR_BUFFER_BIT, GL_LINEAR);
  if (GLenum e = glGetError(); e != GL_NO_ERROR)
    return Error{"glBlitFramebuffer: " + gl_error_name(e)};
  return device.present();
}

}  // namespace berann
