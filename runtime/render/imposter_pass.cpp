#include "render/imposter_pass.hpp"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/mat3x3.hpp>

#include "render/gbuffer.hpp"

namespace berann {
namespace {

constexpr float kPaddingPx = 2.0f;  // empty border inside each cell

}  // namespace

ImposterPass::~ImposterPass() {
  glDeleteTextures(1, &atlas_);
  if (!queries_.empty()) glDeleteQueries(GLsizei(queries_.size()), queries_.data());
}

Status ImposterPass::create() {
  auto program = build_program("label.vert", "imposter.frag");
  if (!program) return program.error();
  program_ = std::move(program).value();
  u_viewport_ = program_.uniform("u_viewport");
  u_probe_ = program_.uniform("u_probe");
  glUseProgram(program_.id());
  glUniform1i(program_.uniform("u_atlas"), 0);
  auto atlas_program = build_program("imposter_atlas.vert", "imposter_atlas.frag");
  if (!atlas_program) return atlas_program.error();
  atlas_program_ = std::move(atlas_program).value();
  u_basis_ = atlas_program_.uniform("u_basis");
  u_fit_ = atlas_program_.uniform("u_fit");
  u_depth_ = atlas_program_.uniform("u_depth");
  u_rgb_ = atlas_program_.uniform("u_rgb");
  u_sun_ = atlas_program_.uniform("u_sun");
  buffer_.create();
  glGenTextures(1, &atlas_);
  return ok_status();
}

std::vector<ImposterCell> ImposterPass::set_sources(std::span<const ImposterSource> sources) {
  std::vector<ImposterCell> cells(sources.size());
  const int n = int(std::min<std::size_t>(sources.size(), kMaxImposters));
  if (n == 0) return cells;
  const int rows = (n + kAtlasColumns - 1) / kAtlasColumns;
  const glm::ivec2 size{kAtlasColumns * kCellPx.x, rows * kCellPx.y};
  glBindTexture(GL_TEXTURE_2D, atlas_);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, size.x, size.y, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  GLuint fbo = 0, depth = 0, vao = 0, vbo = 0;
  glGenFramebuffers(1, &fbo);
  glGenRenderbuffers(1, &depth);
  glBindRenderbuffer(GL_RENDERBUFFER, depth);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, size.x, size.y);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, atlas_, 0);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
  glViewport(0, 0, size.x, size.y);
  glClearColor(0.0f, 0.0f, 0.0f, 0.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDisable(GL_CULL_FACE);
  glUseProgram(atlas_program_.id());
  const glm::vec3 sun = glm::normalize(glm::vec3(-0.4f, -0.6f, 0.7f));
  glUniform3fv(u_sun_, 1, glm::value_ptr(sun));
  glGenVertexArrays(1, &vao);
  glGenBuffers(1, &vbo);
  glBindVertexArray(vao);
  glBindBuffer(GL_ARRAY_BUFFER, vbo);
  glEnableVertexAttribArray(0);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float),
                        reinterpret_cast<const void*>(3 * sizeof(float)));
  std::vector<float> vertices;
  for (int i = 0; i < n; ++i) {
    const ImposterSource& src = sources[std::size_t(i)];
    if (src.triangles.size() < 3 || !(glm::length(src.view_dir) > 0.0f)) continue;
    // The viewer's frame: forward along view_dir, right level with the ground, up.
    const glm::vec3 f = glm::normalize(src.view_dir);
    glm::vec3 r = glm::cross(f, glm::vec3(0.0f, 0.0f, 1.0f));
    r = glm::length(r) > 1e-4f ? glm::normalize(r) : glm::vec3(1.0f, 0.0f, 0.0f);
    const glm::vec3 u = glm::cross(r, f);
    glm::vec3 lo(1e30f), hi(-1e30f);
    vertices.clear();
    for (std::size_t t = 0; t + 2 < src.triangles.size(); t += 3) {
      const glm::vec3 a = src.triangles[t], b = src.triangles[t + 1], c = src.triangles[t + 2];
      glm::vec3 nrm = glm::cross(b - a, c - a);
      nrm = glm::length(nrm) > 0.0f ? glm::normalize(nrm) : glm::vec3(0.0f, 0.0f, 1.0f);
      for (const glm::vec3& p : {a, b, c}) {
        const glm::vec3 q(glm::dot(p, r), glm::dot(p, u), -glm::dot(p, f));
        lo = glm::min(lo, q);
        hi = glm::max(hi, q);
        vertices.insert(vertices.end(), {p.x, p.y, p.z, nrm.x, nrm.y, nrm.z});
      }
    }
    const glm::vec2 extent(hi.x - lo.x, hi.y - lo.y);
    if (!(extent.x > 0.0f && extent.y > 0.0f)) continue;
    // Fit into the cell, keeping the aspect; standing on the cell's bottom, centred across.
    const glm::vec2 inner = glm::vec2(kCellPx) - 2.0f * kPaddingPx;
    const float px_per_m = std::min(inner.x / extent.x, inner.y / extent.y);
    const glm::vec2 drawn = extent * px_per_m;
    const glm::ivec2 cell{(i % kAtlasColumns) * kCellPx.x, (i / kAtlasColumns) * kCellPx.y};
    const glm::vec2 origin_px(float(cell.x) + 0.5f * (float(kCellPx.x) - drawn.x),
                              float(cell.y) + kPaddingPx);
    glViewport(cell.x, cell.y, kCellPx.x, kCellPx.y);
    // The cell's viewport spans NDC -1..1: metres -> NDC within it.
    const glm::vec2 scale = 2.0f * px_per_m / glm::vec2(kCellPx);
    const glm::vec2 offset = (origin_px - glm::vec2(cell)) / px_per_m - glm::vec2(lo.x, lo.y) -
                             glm::vec2(kCellPx) / (2.0f * px_per_m);
    const glm::mat3 basis = glm::transpose(glm::mat3(r, u, -f));  // rows: r, u, towards viewer
    glUniformMatrix3fv(u_basis_, 1, GL_FALSE, glm::value_ptr(basis));
    glUniform4f(u_fit_, offset.x, offset.y, scale.x, scale.y);
    const float depth_range = std::max(hi.z - lo.z, 1e-3f);
    // Nearer the viewer (larger z towards it) -> smaller NDC depth.
    glUniform2f(u_depth_, -0.5f * (lo.z + hi.z), -1.9f / depth_range);
    glUniform3fv(u_rgb_, 1, glm::value_ptr(src.rgb));
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(vertices.size() * sizeof(float)), vertices.data(),
                 GL_STREAM_DRAW);
    glDrawArrays(GL_TRIANGLES, 0, GLsizei(vertices.size() / 6));
    // The uv box (v down: the texture's row 0 is the cell's bottom row in GL; the label
    // shaders' uv runs with v down from the atlas image's top, so flip).
    ImposterCell& out = cells[std::size_t(i)];
    const glm::vec2 a_px = origin_px, b_px = origin_px + drawn;
    out.uv_min = {a_px.x / float(size.x), b_px.y / float(size.y)};
    out.uv_max = {b_px.x / float(size.x), a_px.y / float(size.y)};
    out.aspect = drawn.x / drawn.y;
    out.ok = true;
  }
  glBindVertexArray(0);
  glDeleteBuffers(1, &vbo);
  glDeleteVertexArrays(1, &vao);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glDeleteRenderbuffers(1, &depth);
  glDeleteFramebuffers(1, &fbo);
  glDisable(GL_DEPTH_TEST);
  return cells;
}

void ImposterPass::set_quads(std::span<const TextQuad> imposters,
                             std::span<const TextQuad> probes) {
  if (probes.size() > queries_.size()) {
    const std::size_t old = queries_.size();
    queries_.resize(probes.size(), 0);
    glGenQueries(GLsizei(probes.size() - old), queries_.data() + old);
    pending_.resize(probes.size(), 0);
    answers_.resize(probes.size(), ProbeResult::unknown);
  }
  staging_.assign(imposters.begin(), imposters.end());
  imposters_ = imposters.size();
  probe_on_.assign(probes.size(), 0);
  for (std::size_t i = 0; i < probes.size(); ++i) {
    probe_on_[i] = probes[i].alpha > 0.0f;
    staging_.push_back(probes[i]);
  }
  probes_ = probes.size();
  buffer_.upload(staging_);
}

ProbeResult ImposterPass::probe(std::size_t slot) const {
  return slot < answers_.size() ? answers_[slot] : ProbeResult::unknown;
}

void ImposterPass::read_answers() {
  for (std::size_t i = 0; i < pending_.size(); ++i) {
    if (!pending_[i]) continue;
    GLuint ready = 0;
    glGetQueryObjectuiv(queries_[i], GL_QUERY_RESULT_AVAILABLE, &ready);
    if (!ready) continue;
    GLuint passed = 0;
    glGetQueryObjectuiv(queries_[i], GL_QUERY_RESULT, &passed);
    answers_[i] = passed ? ProbeResult::visible : ProbeResult::hidden;
    pending_[i] = 0;
  }
}

void ImposterPass::draw(const GBuffer& target) {
  read_answers();
  if (imposters_ == 0 && probes_ == 0) return;
  glBindFramebuffer(GL_FRAMEBUFFER, target.output_fbo());
  glViewport(0, 0, target.size().x, target.size().y);
  glUseProgram(program_.id());
  glUniform2f(u_viewport_, float(target.size().x), float(target.size().y));
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, atlas_);
  // Probes: depth test only, one query each (a slot whose last query is unanswered waits).
  glUniform1i(u_probe_, 1);
  glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  glDepthMask(GL_FALSE);
  for (std::size_t i = 0; i < probes_; ++i) {
    if (!probe_on_[i] || pending_[i]) continue;
    glBeginQuery(GL_ANY_SAMPLES_PASSED_CONSERVATIVE, queries_[i]);
    buffer_.draw(imposters_ + i, 1);
    glEndQuery(GL_ANY_SAMPLES_PASSED_CONSERVATIVE);
    pending_[i] = 1;
  }
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glDepthMask(GL_TRUE);
  glDepthFunc(GL_LESS);
  glDisable(GL_DEPTH_TEST);
  // Imposters over everything.
  if (imposters_ > 0) {
    glUniform1i(u_probe_, 0);
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    buffer_.draw(0, imposters_);
    glDisable(GL_BLEND);
  }
}

}  // namespace berann
