#include "render/geometry_pass.hpp"

#include <algorithm>
#include <cstdio>
#include <string>
#include <utility>

#include <glm/geometric.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "render/feature_styles.hpp"
#include "render/gbuffer.hpp"
#include "render/gl_layout.hpp"

namespace berann {
namespace {

// The pass's batches (GeometryPass::set_batch_triangles): a fence after each `every`
// triangles; the wait is on the fence before it, so the batch just closed is rasterized while
// the next is binned.
class Batches {
 public:
  explicit Batches(std::size_t every) : every_(every) {}
  ~Batches() {
    if (last_ != nullptr) glDeleteSync(last_);
  }
  Batches(const Batches&) = delete;
  Batches& operator=(const Batches&) = delete;

  void drawn(std::size_t triangles) {
    if (every_ == 0 || (open_ += triangles) < every_) return;
    open_ = 0;
    const GLsync closed = glFenceSync(GL_SYNC_GPU_COMMANDS_COMPLETE, 0);
    if (last_ != nullptr) {
      glClientWaitSync(last_, GL_SYNC_FLUSH_COMMANDS_BIT, kWaitNs);
      glDeleteSync(last_);
    }
    last_ = closed;
  }

 private:
  static constexpr GLuint64 kWaitNs = 1'000'000'000;  // a second: a stuck driver, not a batch
  std::size_t every_;
  std::size_t open_ = 0;  // triangles since the last fence
  GLsync last_ = nullptr;
};

}  // namespace

Status GeometryPass::Program::create(const char* fragment_name, const std::string& defines) {
  auto program = build_program("geometry.vert", fragment_name, defines);
  if (!program) return program.error();
  gl = std::move(program).value();
  const GLuint g = gl.id();
  const std::pair<GLint*, const char*> locations[] = {{&u_view_projection, "u_view_projection"},
                                                      {&u_mesh_offset, "u_mesh_offset"},
                                                      {&u_light_dir, "u_light_dir"},
                                                      {&u_class_colors, "u_class_colors"},
                                                      {&u_feature_count, "u_feature_count"},
                                                      {&u_camera_z, "u_camera_z"},
                                                      {&u_camera_xy, "u_camera_xy"},
                                                      {&u_fade_color, "u_fade_color"},
                                                      {&u_mesh_loa, "u_mesh_loa"},
                                                      {&u_zone_count, "u_zone_count"},
                                                      {&u_zone_loa, "u_zone_loa"},
                                                      {&u_zone_edge, "u_zone_edge"},
                                                      {&u_zone_blend, "u_zone_blend"},
                                                      {&u_zone_cull, "u_zone_cull"},
                                                      {&u_style_colors, "u_style_colors"},
                                                      {&u_flatten, "u_flatten"},
                                                      {&u_tree_color, "u_tree_color"},
                                                      {&u_tree_spacing, "u_tree_spacing"},
                                                      {&u_hachure_color, "u_hachure_color"},
                                                      {&u_hachure_spacing, "u_hachure_spacing"}};
  for (const auto& [location, name] : locations) *location = gl.uniform(name);
  const GLuint block = glGetUniformBlockIndex(g, "BendBlock");
  if (block == GL_INVALID_INDEX) return Error{"geometry program has no BendBlock"};
  GLint block_size = 0;
  glGetActiveUniformBlockiv(g, block, GL_UNIFORM_BLOCK_DATA_SIZE, &block_size);
  if (block_size != static_cast<GLint>(sizeof(gl_layout::BendUniforms)))
    return Error{"BendBlock is " + std::to_string(block_size) + " bytes on the GPU, " +
                 std::to_string(sizeof(gl_layout::BendUniforms)) + " on the CPU"};
  glUniformBlockBinding(g, block, 0);
  glUseProgram(g);
  glUniform1i(gl.uniform("u_bend_lut"), 0);
  glUniform1i(gl.uniform("u_feature_style"), 2);
  glUniform1i(gl.uniform("u_feature_base"), 3);
  glUniform1i(gl.uniform("u_landmark_scale"), gl_layout::kLandmarkScaleUnit);
  const glm::vec3 light = glm::normalize(glm::vec3(0.45f, -0.35f, 0.82f));
  glUniform3fv(u_light_dir, 1, glm::value_ptr(light));
  return ok_status();
}

void GeometryPass::Program::use(const glm::mat4& view_projection, std::uint32_t feature_count,
                                const glm::dvec3& camera_enu) const {
  glUseProgram(gl.id());
  glUniformMatrix4fv(u_view_projection, 1, GL_FALSE, glm::value_ptr(view_projection));
  glUniform1ui(u_feature_count, feature_count);
  glUniform1f(u_camera_z, static_cast<float>(camera_enu.z));
  glUniform2f(u_camera_xy, static_cast<float>(camera_enu.x), static_cast<float>(camera_enu.y));
}

// The class codes geometry_main.glsl and composite.frag test.
static_assert(static_cast<int>(FeatureClass::water) == 4 &&
                  static_cast<int>(FeatureClass::green) == 5 &&
                  static_cast<int>(FeatureClass::terrain) == 6 &&
                  static_cast<int>(FeatureClass::route) == 9,
              "shaders/geometry_main.glsl and composite.frag hard-code these class values");
static_assert(Palette::kStyleColors == 64, "BERANN_STYLE_COLORS");

unsigned GeometryPass::features_of(const Palette& palette) {
  return (palette.tree_spacing_m > 0.0f ? kTrees : 0u) |
         (palette.hachure_spacing_m > 0.0f ? kHachures : 0u) |
         (palette.flatten > 0.0f ? kFlatten : 0u) |
         (palette.crease_strength > 0.0f ? kFacets : 0u);  // the composite's creases read them
}

static_assert(std::size(GeometryPass::kDefineNames) == 6, "one define per feature bit");

Status GeometryPass::build_variant(unsigned features) {
  static_assert(std::size_t{1} << std::size(kDefineNames) == kVariants, "a key per feature set");
  const std::string defines = shader_defines(features, kDefineNames);
  auto v = std::make_unique<Variant>();
  if (Status s = v->plain.create("geometry.frag", defines); !s.ok()) return s;
  if (Status s = v->zoned.create("geometry_zoned.frag", defines); !s.ok()) return s;
  glUseProgram(v->zoned.gl.id());
  glUniform1i(v->zoned.u_zone_cull, 1);
  apply_palette(*v);
  variants_[features] = std::move(v);
  return ok_status();
}

bool GeometryPass::ensure(unsigned key) {
  if (variants_[key] != nullptr) return true;
  if (failed_[key]) return false;
  if (Status s = build_variant(key); !s.ok()) {
    failed_.set(key);
    std::fprintf(stderr, "berann: geometry pass: %s; drawing on with the programs it has\n",
                 s.error().message.c_str());
    return false;
  }
  return true;
}

Status GeometryPass::create(const Palette& palette) {
  // The view's programs (styles and landmark scales read): what its first frame draws with.
  palette_ = palette;
  current_ = features_of(palette) | kStyles | kLandmarks;
  if (Status s = build_variant(current_); !s.ok()) return s;
  set_palette(palette);
  return ok_status();
}

void GeometryPass::select(const FeatureStyleTextures& styles) {
  const unsigned want = features_of(palette_) | (styles.count() > 0 ? kStyles : 0u) |
                        (styles.has_landmarks() ? kLandmarks : 0u);
  if (want != current_ && ensure(want)) current_ = want;
}

void GeometryPass::apply_palette(const Variant& v) const {
  static_assert(kFeatureClassCount <= gl_layout::kClassColors, "u_class_colors too small");
  const Palette& palette = palette_;
  for (const Program* p : {&v.plain, &v.zoned}) {
    glUseProgram(p->gl.id());
    glUniform4fv(p->u_class_colors, static_cast<GLsizei>(palette.class_rgba.size()),
                 glm::value_ptr(palette.class_rgba[0]));
    glUniform3fv(p->u_fade_color, 1, glm::value_ptr(palette.fade));
    glUniform4fv(p->u_style_colors, static_cast<GLsizei>(palette.style_rgba.size()),
                 glm::value_ptr(palette.style_rgba[0]));
    glUniform1f(p->u_flatten, palette.flatten);
    glUniform3fv(p->u_tree_color, 1, glm::value_ptr(palette.trees));
    glUniform1f(p->u_tree_spacing, palette.tree_spacing_m);
    glUniform3fv(p->u_hachure_color, 1, glm::value_ptr(palette.hachures));
    glUniform1f(p->u_hachure_spacing, palette.hachure_spacing_m);
  }
}

void GeometryPass::set_palette(const Palette& palette) {
  palette_ = palette;
  clear_color_ = palette.sky_horizon;
  // Every program built has this palette (draw may pick any of them); the one of these
  // features is built now, not in the middle of a frame.
  for (const auto& v : variants_)
    if (v != nullptr) apply_palette(*v);
  const unsigned features = features_of(palette) | (current_ & (kStyles | kLandmarks));
  if (ensure(features)) current_ = features;
}

// The frame's zones into one program (the plain one reads them for the far zones' flattening).
void GeometryPass::set_zones(const Program& p, const panorama::StylizationZones& zones) const {
  glUseProgram(p.gl.id());
  glUniform1i(p.u_zone_count, std::clamp(zones.count, 0, int(panorama::kMaxZones)));
  GLint loa[panorama::kMaxZones];
  GLfloat edge[panorama::kMaxZones - 1], blend[panorama::kMaxZones - 1];
  for (std::size_t k = 0; k < panorama::kMaxZones; ++k) {
    loa[k] = zones.loa[k];
    if (k + 1 == panorama::kMaxZones) continue;
    edge[k] = static_cast<GLfloat>(zones.edge_m[k]);
    blend[k] = static_cast<GLfloat>(zones.half_blend_m[k]);
  }
  glUniform1iv(p.u_zone_loa, GLsizei(panorama::kMaxZones), loa);
  glUniform1fv(p.u_zone_edge, GLsizei(panorama::kMaxZones - 1), edge);
  glUniform1fv(p.u_zone_blend, GLsizei(panorama::kMaxZones - 1), blend);
}

std::size_t GeometryPass::draw_mesh(const Program& p, const GpuMesh& g,
                                    const glm::dvec3& camera_enu, std::uint32_t chunk) const {
  const glm::vec3 offset(g.origin - camera_enu);
  glUniform3fv(p.u_mesh_offset, 1, glm::value_ptr(offset));
  glBindVertexArray(g.vao);
  GLsizei first = 0, count = g.index_count;
  if (chunk != DrawItem::kWhole && chunk + 1 < g.chunk_first.size()) {
    first = static_cast<GLsizei>(g.chunk_first[chunk]);
    count = static_cast<GLsizei>(g.chunk_first[chunk + 1]) - first;
  }
  glDrawElements(GL_TRIANGLES, count, GL_UNSIGNED_INT,
                 reinterpret_cast<const void*>(std::size_t(first) * sizeof(std::uint32_t)));
  return std::size_t(count / 3);
}

void GeometryPass::draw_overlays(const std::vector<GpuMesh>& overlays, const glm::dvec3& camera_enu,
                                 GeometryPassStats* stats) const {
  glEnable(GL_POLYGON_OFFSET_FILL);
  float units = 0.0f;
  for (const GpuMesh& g : overlays) {
    units -= 8.0f;  // each overlay on top of the ones before it
    if (g.index_count == 0) continue;
    glPolygonOffset(-2.0f, units);
    const std::size_t triangles = draw_mesh(plain(), g, camera_enu, DrawItem::kWhole);
    if (stats == nullptr) continue;
    ++stats->meshes_drawn;
    stats->triangles_drawn += triangles;
  }
  glDisable(GL_POLYGON_OFFSET_FILL);
}

GeometryPassStats GeometryPass::draw(const GBuffer& target, const std::vector<GpuMesh>& meshes,
                                     const DrawList& list, const std::vector<GpuMesh>& overlays,
                                     const FeatureStyleTextures& styles,
                                     const glm::dmat4& view_projection,
                                     const glm::dvec3& camera_enu, std::span<const int> layers,
                                     const panorama::StylizationZones& zones) {
  select(styles);
  GeometryPassStats stats;
  const glm::ivec2 size = target.size();
  glBindFramebuffer(GL_FRAMEBUFFER, target.gbuffer_fbo());
  glViewport(0, 0, size.x, size.y);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glEnable(GL_CULL_FACE);
  glCullFace(GL_BACK);
  const GLfloat clear_color[] = {clear_color_.r, clear_color_.g, clear_color_.b, 1.0f};
  const GLuint clear_id[] = {0, 0, 0, 0};
  glClearBufferfv(GL_COLOR, 0, clear_color);
  glClearBufferuiv(GL_COLOR, 1, clear_id);
  glClearBufferfi(GL_DEPTH_STENCIL, 0, 1.0f, 0);
  const glm::mat4 vpf(view_projection);
  styles.bind(GL_TEXTURE2, GL_TEXTURE3);
  // A mesh with neither green nor terrain (a building tile) is drawn without the patterns
  // (tree signatures, hachures) every fragment of the frame's program pays for. A program's
  // view projection and zones are set once a frame, the first time it draws.
  constexpr std::uint32_t kPatterned =
      1u << int(FeatureClass::green) | 1u << int(FeatureClass::terrain);
  ++frame_;
  std::size_t bound = frame_uniforms_.size();  // the program in use: 2 * key + zoned
  auto use = [&](unsigned key, bool zoned) -> const Program& {
    const Program& p = program(key, zoned);
    const std::size_t slot = 2 * key + (zoned ? 1 : 0);
    if (slot == bound) return p;
    bound = slot;
    if (frame_uniforms_[slot] == frame_) {
      glUseProgram(p.gl.id());
    } else {
      p.use(vpf, styles.count(), camera_enu);
      set_zones(p, zones);
      frame_uniforms_[slot] = frame_;
    }
    return p;
  };
  auto program_for = [&](const GpuMesh& g, bool zoned) -> const Program& {
    unsigned key = current_;
    if ((g.classes & kPatterned) == 0) key &= ~(kTrees | kHachures);
    return use(ensure(key) ? key : current_, zoned);
  };
  Batches batches(batch_triangles_);
  for (const bool zoned_pass : {false, true}) {
    if (zoned_pass && list.zoned() == 0) break;
    for (const DrawItem& item : list.items()) {
      if (item.zoned != zoned_pass) continue;
      const GpuMesh& g = meshes[item.mesh];
      const Program& p = program_for(g, item.zoned);
      if (item.zoned) glUniform1i(p.u_mesh_loa, item.mesh < layers.size() ? layers[item.mesh] : -1);
      const std::size_t triangles = draw_mesh(p, g, camera_enu, item.chunk);
      batches.drawn(triangles);
      stats.triangles_drawn += triangles;
      ++stats.meshes_drawn;
      stats.meshes_zoned += item.zoned;
    }
  }
  use(current_, false);  // the overlays and draw_xray: the frame's plain program
  if (!overlays.empty()) {
    // On the street surface: pulled towards the camera in depth, not lifted in space.
    glDisable(GL_CULL_FACE);
    glDepthFunc(GL_LEQUAL);
    draw_overlays(overlays, camera_enu, &stats);
    glDepthFunc(GL_LESS);
  }
  glBindVertexArray(0);
  glDisable(GL_CULL_FACE);
  glDisable(GL_DEPTH_TEST);
  return stats;
}

void GeometryPass::draw_xray(const GBuffer& target, const std::vector<GpuMesh>& overlays,
                             const glm::dvec3& camera_enu, float alpha) const {
  glBindFramebuffer(GL_FRAMEBUFFER, target.output_fbo());
  glViewport(0, 0, target.size().x, target.size().y);
  glUseProgram(plain().gl.id());  // the view projection and styles of this frame's draw()
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_GREATER);
  glDepthMask(GL_FALSE);
  glEnable(GL_BLEND);
  glBlendColor(0.0f, 0.0f, 0.0f, alpha);
  glBlendFunc(GL_CONSTANT_ALPHA, GL_ONE_MINUS_CONSTANT_ALPHA);
  draw_overlays(overlays, camera_enu, nullptr);
  glBindVertexArray(0);
  glDisable(GL_BLEND);
  glDepthMask(GL_TRUE);
  glDepthFunc(GL_LESS);
  glDisable(GL_DEPTH_TEST);
}

}  // namespace berann
