#include "render/renderer.hpp"

#include <GLES3/gl3.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include <glm/gtc/type_ptr.hpp>

#include "core/log.hpp"
#include "panorama/deformation.hpp"
#include "render/gl_program.hpp"

namespace berann {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// Class colours (linear-ish RGB), indexed by FeatureClass.
glm::vec4 class_color(int c) {
  switch (static_cast<FeatureClass>(c)) {
    case FeatureClass::ground:
      return {0.86f, 0.84f, 0.78f, 1.0f};
    case FeatureClass::building:
      return {0.93f, 0.88f, 0.80f, 1.0f};
    case FeatureClass::street:
      return {0.99f, 0.96f, 0.86f, 1.0f};
    case FeatureClass::water:
      return {0.56f, 0.74f, 0.90f, 1.0f};
    case FeatureClass::green:
      return {0.64f, 0.80f, 0.55f, 1.0f};
    case FeatureClass::terrain:
      return {0.80f, 0.78f, 0.68f, 1.0f};
    case FeatureClass::landmark:
      return {0.95f, 0.62f, 0.40f, 1.0f};
    case FeatureClass::railway:
      return {0.55f, 0.52f, 0.55f, 1.0f};
    case FeatureClass::route:
      return {0.15f, 0.45f, 0.95f, 1.0f};
    case FeatureClass::marker:
      return {1.0f, 0.0f, 1.0f, 1.0f};
    default:
      return {0.7f, 0.7f, 0.7f, 1.0f};
  }
}

struct GpuMesh {
  GLuint vao = 0, vbo = 0, ibo = 0;
  GLsizei index_count = 0;
  glm::dvec3 origin{0.0};
  Aabb bounds;
};

bool outside_frustum(const glm::dmat4& vp, const glm::dvec3& cam, const Aabb& box) {
  // All 8 corners beyond one clip plane.
  int out[6] = {0, 0, 0, 0, 0, 0};
  for (int i = 0; i < 8; ++i) {
    const glm::dvec3 p((i & 1) ? box.max.x : box.min.x, (i & 2) ? box.max.y : box.min.y,
                       (i & 4) ? box.max.z : box.min.z);
    const glm::dvec4 c = vp * glm::dvec4(p - cam, 1.0);
    out[0] += c.x<-c.w, out[1] += c.x> c.w, out[2] += c.y < -c.w;
    out[3] += c.y > c.w, out[4] += c.z<-c.w, out[5] += c.z> c.w;
  }
  for (int k : out)
    if (k == 8) return true;
  return false;
}

}  // namespace

struct Renderer::Impl {
  RendererOptions options;
  GlProgram geometry;
  GlProgram composite;
  GLint u_view_projection = -1, u_mesh_offset = -1, u_light_dir = -1, u_class_colors = -1;
  GLint u_color = -1, u_feature_id = -1, u_sky_top = -1, u_sky_horizon = -1, u_edge = -1;
  GLuint gbuffer = 0, color_tex = 0, id_tex = 0, depth_rb = 0;
  GLuint output_fbo = 0, output_tex = 0;
  GLuint lut_tex = 0, bend_ubo = 0, empty_vao = 0;
  int lut_texels = 0;
  std::vector<GpuMesh> meshes;
  std::size_t vertices = 0;
  std::vector<glm::vec4> lut_scratch;
  panorama::Deformation deformation{panorama::BendFrame{}};  // rebuilt in place every frame
  std::vector<std::pair<double, std::size_t>> order_scratch;

  ~Impl() {
    for (GpuMesh& m : meshes) release(m);
    glDeleteFramebuffers(1, &gbuffer);
    glDeleteFramebuffers(1, &output_fbo);
    GLuint textures[] = {color_tex, id_tex, output_tex, lut_tex};
    glDeleteTextures(4, textures);
    glDeleteRenderbuffers(1, &depth_rb);
    glDeleteBuffers(1, &bend_ubo);
    glDeleteVertexArrays(1, &empty_vao);
  }
  static void release(GpuMesh& m) {
    glDeleteVertexArrays(1, &m.vao);
    glDeleteBuffers(1, &m.vbo);
    glDeleteBuffers(1, &m.ibo);
  }
  GLuint read_fbo() const { return options.composite ? output_fbo : gbuffer; }
};

Renderer::Renderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Renderer::~Renderer() = default;

Result<std::unique_ptr<Renderer>> Renderer::create(const RendererOptions& options) {
  if (options.size.x <= 0 || options.size.y <= 0 || options.size.x > 8192 || options.size.y > 8192)
    return Error{"renderer size " + std::to_string(options.size.x) + "x" +
                 std::to_string(options.size.y) + " outside 1..8192"};
  if (!glGetString(GL_VERSION)) return Error{"Renderer::create: no current GL context"};
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  auto geometry = build_program("geometry.vert", "geometry.frag");
  if (!geometry) return geometry.error();
  auto composite = build_program("composite.vert", "composite.frag");
  if (!composite) return composite.error();
  impl->geometry = std::move(geometry).value();
  impl->composite = std::move(composite).value();
  const GLuint g = impl->geometry.id();
  impl->u_view_projection = glGetUniformLocation(g, "u_view_projection");
  impl->u_mesh_offset = glGetUniformLocation(g, "u_mesh_offset");
  impl->u_light_dir = glGetUniformLocation(g, "u_light_dir");
  impl->u_class_colors = glGetUniformLocation(g, "u_class_colors");
  const GLuint block = glGetUniformBlockIndex(g, "BendBlock");
  if (block == GL_INVALID_INDEX) return Error{"geometry program has no BendBlock"};
  GLint block_size = 0;
  glGetActiveUniformBlockiv(g, block, GL_UNIFORM_BLOCK_DATA_SIZE, &block_size);
  if (block_size != static_cast<GLint>(sizeof(gl_layout::BendUniforms)))
    return Error{"BendBlock is " + std::to_string(block_size) + " bytes on the GPU, " +
                 std::to_string(sizeof(gl_layout::BendUniforms)) + " on the CPU"};
  glUniformBlockBinding(g, block, 0);
  glUseProgram(g);
  glUniform1i(glGetUniformLocation(g, "u_bend_lut"), 0);
  glm::vec4 colors[gl_layout::kClassColors];
  for (int i = 0; i < gl_layout::kClassColors; ++i) colors[i] = class_color(i);
  glUniform4fv(impl->u_class_colors, gl_layout::kClassColors, glm::value_ptr(colors[0]));
  const glm::vec3 light = glm::normalize(glm::vec3(0.45f, -0.35f, 0.82f));
  glUniform3fv(impl->u_light_dir, 1, glm::value_ptr(light));

  const GLuint c = impl->composite.id();
  glUseProgram(c);
  glUniform1i(glGetUniformLocation(c, "u_color"), 0);
  glUniform1i(glGetUniformLocation(c, "u_feature_id"), 1);
  glUniform3f(glGetUniformLocation(c, "u_sky_top"), 0.55f, 0.70f, 0.90f);
  glUniform3f(glGetUniformLocation(c, "u_sky_horizon"), 0.88f, 0.92f, 0.96f);
  glUniform1f(glGetUniformLocation(c, "u_edge_strength"), 0.35f);

  const int w = options.size.x, h = options.size.y;
  auto make_tex = [](GLenum internal, GLenum format, GLenum type, int tw, int th) {
    GLuint t = 0;
    glGenTextures(1, &t);
    glBindTexture(GL_TEXTURE_2D, t);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTexImage2D(GL_TEXTURE_2D, 0, internal, tw, th, 0, format, type, nullptr);
    return t;
  };
  impl->color_tex = make_tex(GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE, w, h);
  impl->id_tex = make_tex(GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, w, h);
  impl->output_tex = make_tex(GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE, w, h);
  glGenRenderbuffers(1, &impl->depth_rb);
  glBindRenderbuffer(GL_RENDERBUFFER, impl->depth_rb);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, w, h);

  glGenFramebuffers(1, &impl->gbuffer);
  glBindFramebuffer(GL_FRAMEBUFFER, impl->gbuffer);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, impl->color_tex, 0);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_TEXTURE_2D, impl->id_tex, 0);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, impl->depth_rb);
  const GLenum buffers[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
  glDrawBuffers(2, buffers);
  if (GLenum st = glCheckFramebufferStatus(GL_FRAMEBUFFER); st != GL_FRAMEBUFFER_COMPLETE)
    return Error{"glCheckFramebufferStatus(G-buffer): 0x" + std::to_string(st)};
  glGenFramebuffers(1, &impl->output_fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, impl->output_fbo);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, impl->output_tex, 0);
  if (GLenum st = glCheckFramebufferStatus(GL_FRAMEBUFFER); st != GL_FRAMEBUFFER_COMPLETE)
    return Error{"glCheckFramebufferStatus(output): 0x" + std::to_string(st)};

  glGenBuffers(1, &impl->bend_ubo);
  glBindBuffer(GL_UNIFORM_BUFFER, impl->bend_ubo);
  glBufferData(GL_UNIFORM_BUFFER, sizeof(gl_layout::BendUniforms), nullptr, GL_DYNAMIC_DRAW);
  glGenTextures(1, &impl->lut_tex);
  glGenVertexArrays(1, &impl->empty_vao);
  std::unique_ptr<Renderer> r(new Renderer(std::move(impl)));
  r->set_lut_resolution(options.lut_resolution);
  if (GLenum e = glGetError(); e != GL_NO_ERROR)
    return Error{"Renderer::create: " + gl_error_name(e)};
  return r;
}

void Renderer::set_lut_resolution(int texels) {
  Impl& m = *impl_;
  m.lut_texels = std::clamp(texels, 2, 4096);
  glBindTexture(GL_TEXTURE_2D, m.lut_tex);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, m.lut_texels, 1, 0, GL_RGBA, GL_FLOAT, nullptr);
}

std::size_t Renderer::upload(const Mesh& mesh) {
  GpuMesh g;
  g.origin = mesh.origin_enu;
  g.bounds = mesh.bounds_enu();
  g.index_count = static_cast<GLsizei>(mesh.indices.size());
  if (g.index_count > 0) {
    glGenVertexArrays(1, &g.vao);
    glBindVertexArray(g.vao);
    glGenBuffers(1, &g.vbo);
    glBindBuffer(GL_ARRAY_BUFFER, g.vbo);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(mesh.vertices.size() * sizeof(MeshVertex)),
                 mesh.vertices.data(), GL_STATIC_DRAW);
    glGenBuffers(1, &g.ibo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.ibo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(mesh.indices.size() * sizeof(std::uint32_t)),
                 mesh.indices.data(), GL_STATIC_DRAW);
    const GLsizei stride = sizeof(MeshVertex);
    using namespace gl_layout;
    glEnableVertexAttribArray(kAttrPosition);
    glVertexAttribPointer(kAttrPosition, 3, GL_FLOAT, GL_FALSE, stride,
                          reinterpret_cast<const void*>(offsetof(MeshVertex, position)));
    glEnableVertexAttribArray(kAttrNormal);
    glVertexAttribPointer(kAttrNormal, 3, GL_FLOAT, GL_FALSE, stride,
                          reinterpret_cast<const void*>(offsetof(MeshVertex, normal)));
    glEnableVertexAttribArray(kAttrFeatureId);
    glVertexAttribIPointer(kAttrFeatureId, 1, GL_UNSIGNED_INT, stride,
                           reinterpret_cast<const void*>(offsetof(MeshVertex, feature_id)));
    glEnableVertexAttribArray(kAttrFeatureClass);
    glVertexAttribIPointer(kAttrFeatureClass, 1, GL_UNSIGNED_BYTE, stride,
                           reinterpret_cast<const void*>(offsetof(MeshVertex, feature_class)));
    glBindVertexArray(0);
  }
  impl_->vertices += mesh.vertices.size();
  impl_->meshes.push_back(g);
  return impl_->meshes.size() - 1;
}

void Renderer::clear_meshes() {
  for (GpuMesh& m : impl_->meshes) Impl::release(m);
  impl_->meshes.clear();
  impl_->vertices = 0;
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

Result<FrameStats> Renderer::draw(const FrameParams& frame) {
  Impl& m = *impl_;
  FrameStats stats;
  const auto t0 = Clock::now();
  Camera camera = frame.camera;
  camera.viewport = m.options.size;
  const glm::dvec3 cam = camera.position_enu;
  const auto bend_frame =
      panorama::BendFrame::from_heading(cam, camera.heading_rad, frame.ground_z_m);
  panorama::Deformation& deformation = m.deformation;
  if (frame.mode == gl_layout::BendMode::off)
    deformation.reset_identity(bend_frame);
  else
    deformation.reset(frame.config, bend_frame);
  const bool bend = deformation.enabled();

  gl_layout::BendUniforms u{};
  const glm::dvec2 fwd = bend_frame.forward, right = bend_frame.right();
  const double length = deformation.curve().length();
  u.zone = glm::vec4(glm::dvec4(deformation.start_m(), deformation.end_m(), length,
                                bend ? static_cast<int>(frame.mode) : 0));
  u.axes = glm::vec4(glm::dvec4(fwd.x, fwd.y, right.x, right.y));
  u.ground = glm::vec4(float(frame.ground_z_m - cam.z), float(m.lut_texels), 0.0f, 0.0f);
  if (bend) {
    const glm::dvec2 end_p = deformation.curve().point(length),
                     end_n = deformation.curve().normal(length);
    u.end = glm::vec4(glm::dvec4(end_p.x, end_p.y, end_n.x, end_n.y));
    if (frame.mode == gl_layout::BendMode::arcs) {
      const auto arcs = panorama::build_arc_pieces(deformation.curve());
      std::copy(arcs.begin(), arcs.end(), u.arcs);
    } else {
      panorama::build_curve_lut(deformation.curve(), m.lut_texels, m.lut_scratch);
      glBindTexture(GL_TEXTURE_2D, m.lut_tex);
      glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, m.lut_texels, 1, GL_RGBA, GL_FLOAT,
                      m.lut_scratch.data());
    }
  }
  glBindBuffer(GL_UNIFORM_BUFFER, m.bend_ubo);
  glBufferSubData(GL_UNIFORM_BUFFER, 0, sizeof u, &u);
  glBindBufferBase(GL_UNIFORM_BUFFER, 0, m.bend_ubo);

  // Cull with bent bounds; draw near to far.
  const glm::dmat4 vp = camera.view_projection();
  m.order_scratch.clear();
  for (std::size_t i = 0; i < m.meshes.size(); ++i) {
    const GpuMesh& g = m.meshes[i];
    if (g.index_count == 0) continue;
    const Aabb bounds = bend ? deformation.bent_bounds(g.bounds) : g.bounds;
    if (frame.cull && outside_frustum(vp, cam, bounds)) {
      ++stats.meshes_culled;
      continue;
    }
    const glm::dvec3 centre = 0.5 * (g.bounds.min + g.bounds.max) - cam;
    m.order_scratch.emplace_back(glm::dot(centre, centre), i);
  }
  std::sort(m.order_scratch.begin(), m.order_scratch.end());

  glBindFramebuffer(GL_FRAMEBUFFER, m.gbuffer);
  glViewport(0, 0, m.options.size.x, m.options.size.y);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glEnable(GL_CULL_FACE);
  glCullFace(GL_BACK);
  const GLfloat clear_color[] = {0.88f, 0.92f, 0.96f, 1.0f};
  const GLuint clear_id[] = {0, 0, 0, 0};
  glClearBufferfv(GL_COLOR, 0, clear_color);
  glClearBufferuiv(GL_COLOR, 1, clear_id);
  glClearBufferfi(GL_DEPTH_STENCIL, 0, 1.0f, 0);
  glUseProgram(m.geometry.id());
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, m.lut_tex);
  const glm::mat4 vpf(vp);
  glUniformMatrix4fv(m.u_view_projection, 1, GL_FALSE, glm::value_ptr(vpf));
  for (const auto& [dist2, index] : m.order_scratch) {
    const GpuMesh& g = m.meshes[index];
    const glm::vec3 offset(g.origin - cam);
    glUniform3fv(m.u_mesh_offset, 1, glm::value_ptr(offset));
    glBindVertexArray(g.vao);
    glDrawElements(GL_TRIANGLES, g.index_count, GL_UNSIGNED_INT, nullptr);
    ++stats.meshes_drawn;
    stats.triangles_drawn += std::size_t(g.index_count / 3);
  }
  glBindVertexArray(0);
  glDisable(GL_CULL_FACE);
  glDisable(GL_DEPTH_TEST);

  if (m.options.composite) {
    glBindFramebuffer(GL_FRAMEBUFFER, m.output_fbo);
    glUseProgram(m.composite.id());
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, m.color_tex);
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_2D, m.id_tex);
    glBindVertexArray(m.empty_vao);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glBindVertexArray(0);
    glActiveTexture(GL_TEXTURE0);
  }
  stats.cpu_ms = ms_since(t0);
  const auto t1 = Clock::now();
  glFinish();
  stats.gpu_ms = ms_since(t1);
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
  const glm::ivec2 s = impl_->options.size;
  std::vector<std::uint32_t> raw(std::size_t(s.x) * s.y * 4), ids(std::size_t(s.x) * s.y);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, impl_->gbuffer);
  glReadBuffer(GL_COLOR_ATTACHMENT1);
  glReadPixels(0, 0, s.x, s.y, GL_RGBA_INTEGER, GL_UNSIGNED_INT, raw.data());
  for (int y = 0; y < s.y; ++y)
    for (int x = 0; x < s.x; ++x)
      ids[std::size_t(s.y - 1 - y) * s.x + x] = raw[(std::size_t(y) * s.x + x) * 4];
  return ids;
}

std::uint32_t Renderer::feature_id_at(int x, int y) const {
  const glm::ivec2 s = impl_->options.size;
  if (x < 0 || y < 0 || x >= s.x || y >= s.y) return 0;
  std::uint32_t px[4] = {0, 0, 0, 0};
  glBindFramebuffer(GL_READ_FRAMEBUFFER, impl_->gbuffer);
  glReadBuffer(GL_COLOR_ATTACHMENT1);
  glReadPixels(x, s.y - 1 - y, 1, 1, GL_RGBA_INTEGER, GL_UNSIGNED_INT, px);
  return px[0];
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
