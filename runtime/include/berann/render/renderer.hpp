/// @file
/// The GLES 3.0 renderer: holds the uploaded meshes and sequences the passes of a frame —
/// bend resources from the CPU twin, the draw list (culled with *bent* bounds, near to far),
/// the geometry pass into a G-buffer (colour RGBA8, feature id R32UI, depth 32F), the
/// composite pass (sky, edges) into the output colour. Each pass is its own small file under
/// runtime/render/. Reads back colour and feature ids. Requires the GpuDevice's context to be
/// current on the calling thread. Does not own windows or EGL (platform/egl), nor decide the
/// camera, the route or what matters (the navigation view does).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <berann/core/result.hpp>
#include <berann/panorama/deformation.hpp>
#include <berann/panorama/preset.hpp>
#include <berann/render/bend_mode.hpp>
#include <berann/render/camera.hpp>
#include <berann/render/feature_style.hpp>
#include <berann/render/gpu_device.hpp>
#include <berann/render/image.hpp>
#include <berann/render/imposter.hpp>
#include <berann/render/palette.hpp>
#include <berann/render/text_quad.hpp>
#include <berann/scene/mesh.hpp>

namespace berann {

struct RendererOptions {
  glm::ivec2 size{1280, 720};
  int lut_resolution = 256;  ///< texels of the curve LUT (>= 2)
  bool composite = true;     ///< false: output the G-buffer colour as is
  /// Wait for the GPU at the end of each frame to measure FrameStats::gpu_ms (benchmarks and
  /// frame logs). Off: no glFinish on the frame path, gpu_ms stays 0.
  bool measure_gpu_time = false;
  /// Overlays hidden by the scene show through it at this opacity (0: not at all).
  float overlay_xray_alpha = 0.45f;
  /// On a software rasterizer that bins whole frames (GL_RENDERER names llvmpipe or
  /// softpipe): the scene's draws go in batches of about this many triangles, the pass waiting
  /// for the batch before last, so that its binned memory (~0.5 KB a triangle, kept until the
  /// scene is reused) is bounded instead of growing with the heaviest frame drawn so far
  /// (docs/stability.md, the soak). 0: never. Ignored on other GPUs, whose drivers pace
  /// themselves.
  std::size_t software_batch_triangles = 50'000;
};

struct FrameParams {
  Camera camera;
  panorama::PanoramaConfig config;  ///< the interpolated preset for this frame
  BendMode mode = BendMode::lut;    ///< off = plain perspective
  double ground_z_m = 0.0;          ///< reference plane R
  bool cull = true;
  /// The frame's bend, already built by the caller from `config` and the camera (the view
  /// builds it once for its overlay and culling), used in place: it must outlive the frame
  /// and any later deformation() call. Null: the renderer builds its own.
  const panorama::Deformation* deformation = nullptr;
  /// Which uploaded meshes may be drawn this frame, by index (the view's per-tile choice of
  /// LoA and what is resident); empty: all. Shorter than mesh_count(): the rest are drawn.
  std::span<const std::uint8_t> enabled;
  /// The stylization zones (PanoramaConfig::zones, LoA indices as the meshes' layers): each
  /// LoA mesh is drawn only where a zone of its LoA covers it, blended by a screen door across
  /// zone borders; count 0: every enabled mesh drawn whole. enabled[i] == 2: mesh i holds
  /// features whose FeatureStyle::zone overrides the zones (drawn wherever it is, zoned).
  panorama::StylizationZones zones;
};

struct FrameStats {
  double cpu_ms = 0.0;        ///< culling, uniforms, LUT, command submission
  double draw_list_ms = 0.0;  ///< of which the draw list (bent-bounds culling, near-to-far sort)
  double gpu_ms = 0.0;  ///< submit to finish (glFinish), with RendererOptions::measure_gpu_time
  std::size_t meshes_drawn = 0;        ///< draws: a mesh's chunks each (DrawList), overlays
  std::size_t meshes_culled = 0;       ///< meshes whose bent bounds lie outside the frustum
  std::size_t chunks_culled = 0;       ///< chunks of the other meshes whose bent bounds do
  std::size_t meshes_zoned = 0;        ///< draws with the zones' screen door
  std::size_t meshes_out_of_zone = 0;  ///< LoA meshes no zone of their LoA reaches
  std::size_t triangles_drawn = 0;
  std::size_t text_quads = 0;  ///< glyphs of labels drawn
  std::size_t imposters = 0;   ///< landmark imposters drawn
};

class Renderer {
 public:
  static Result<std::unique_ptr<Renderer>> create(const RendererOptions& options);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  static constexpr int kAlwaysDrawn = -1;  ///< a mesh of no level of abstraction
  /// Returns the mesh's index (a released slot is reused); empty meshes are accepted and
  /// never drawn. `layer`: kAlwaysDrawn, or the index of the level of abstraction the mesh
  /// belongs to (the stylization zones draw each LoA only where its zone covers it).
  std::size_t upload(const Mesh& mesh, int layer = kAlwaysDrawn);
  /// Frees the mesh's GPU buffers; its index is never drawn again until upload reuses it.
  void release(std::size_t index);
  void clear_meshes();
  /// Overlay meshes (route ribbon, markers): redrawn in place every frame, drawn after the
  /// scene on its surface with a depth offset. Returns the slot.
  std::size_t add_overlay();
  void set_overlay(std::size_t slot, const Mesh& mesh);
  /// Per-feature styles (relevance): the bases of features 0..count-1 once per scene (count
  /// 0: no styling) and again where they change, then their styles whenever they change;
  /// uploaded per id, meshes untouched. A feature's base is (base z, footprint centre x, y,
  /// radius), ENU metres: the z it is lowered towards, and where it stands, so the zones drop
  /// features wholly outside their LoA's zones before rasterising them (base z not finite: 0;
  /// a radius below 0 or not finite: never dropped). `write` fills the bases of ids
  /// [first, first + size) from the caller's tables, which the renderer does not copy: it
  /// asks for the ids [first, last] changed, and those sharing their texture rows (another
  /// count than the last: every id).
  using FeatureBaseWriter = std::function<void(std::uint32_t first, std::span<glm::vec4> bases)>;
  void set_feature_bases(std::uint32_t count, std::uint32_t first, std::uint32_t last,
                         const FeatureBaseWriter& write);
  /// The base z alone (no footprints: never dropped), every id.
  void set_feature_bases(std::span<const float> base_z_m);
  void set_feature_styles(std::span<const FeatureStyle> styles);
  /// Landmarks scaled about their base (adaptive landmark scaling) from the next frame on;
  /// features not listed are drawn as they are.
  void set_landmark_scales(std::span<const LandmarkScaleTexel> scales);
  /// The colours of the next frames (Palette::day() until set): a few uniforms, cheap enough
  /// to set every frame of a day/night fade.
  void set_palette(const Palette& palette);
  const Palette& palette() const;
  /// Text (street labels, landmark names): the SDF glyph atlas once per scene, then the glyph
  /// quads of the next frames, drawn after the composite and tested against the scene's depth.
  void set_text_atlas(const SdfAtlasImage& atlas);
  void set_text(std::span<const TextQuad> quads, const TextStyle& style);
  /// Landmark imposters (imposter.hpp): each source drawn once into the imposter atlas (per
  /// scene; returns where each landed), then per frame the imposter quads, drawn last over
  /// everything, and one occlusion probe per slot (alpha 0: none), depth-tested against the
  /// scene; a probe's answer arrives a frame or more later and is never waited for.
  std::vector<ImposterCell> set_imposter_sources(std::span<const ImposterSource> sources);
  void set_imposters(std::span<const TextQuad> imposters, std::span<const TextQuad> probes);
  ProbeResult imposter_probe(std::size_t slot) const;

  std::size_t mesh_count() const;
  std::size_t vertex_count() const;
  void set_lut_resolution(int texels);

  Result<FrameStats> draw(const FrameParams& frame);
  /// The CPU twin of the last frame's bend (for picking, labels, metrics): the renderer's own,
  /// or the one FrameParams::deformation lent it.
  const panorama::Deformation& deformation() const;

  glm::ivec2 size() const;
  Image read_color() const;
  std::vector<std::uint32_t> read_feature_ids() const;  ///< row 0 at the top
  /// The same into `ids`, reusing its storage and the renderer's (no allocation per frame).
  void read_feature_ids(std::vector<std::uint32_t>& ids) const;
  /// The ids of the rectangle at `min` (top-left origin) of `size` pixels, clipped to the
  /// frame, row by row from the top, into `ids` (its size: the clipped width times height).
  /// A tap's neighbourhood costs this much, not the whole frame.
  void read_feature_ids(glm::ivec2 min, glm::ivec2 size, std::vector<std::uint32_t>& ids) const;
  std::uint32_t feature_id_at(int x, int y) const;  ///< pixel coordinates, top-left origin
  /// The bent world point (ENU) drawn at pixel (x, y) of the last frame, from its depth;
  /// nullopt for the sky or outside the viewport. Deformation::unbend maps it back.
  std::optional<glm::dvec3> bent_point_at(int x, int y) const;
  /// The camera of the last frame (its viewport is the renderer's size).
  const Camera& last_camera() const;
  /// Copies the output to the device's default framebuffer and presents it.
  Status present(GpuDevice& device) const;

 private:
  struct Impl;
  explicit Renderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace berann
