// The imposter pass (render/imposter.hpp): draws each landmark once, orthographically from its
// best-view direction, into a cell of an RGBA atlas (at scene load), then per frame
//   - the occlusion probes: small quads at a landmark's top, depth-tested against the scene in
//     an occlusion query each (no colour, no depth written); their answers are read a frame or
//     more later, never waited for;
//   - the imposter quads over the finished frame (no depth test: they stand in for a landmark
//     that is hidden or too small), alpha-blended.
// Owns its programs, the atlas texture and the queries; requires a current context.
#pragma once

#include <span>
#include <vector>

#include <berann/core/result.hpp>
#include <berann/render/imposter.hpp>
#include <berann/render/text_quad.hpp>
#include "render/gl_program.hpp"
#include "render/label_pass.hpp"

namespace berann {

class GBuffer;

class ImposterPass {
 public:
  // The atlas: cells of kCellPx.x x kCellPx.y, kAtlasColumns a row.
  static constexpr glm::ivec2 kCellPx{64, 96};
  static constexpr int kAtlasColumns = 16;
  static constexpr int kMaxImposters = 256;

  ImposterPass() = default;
  ~ImposterPass();
  ImposterPass(const ImposterPass&) = delete;
  ImposterPass& operator=(const ImposterPass&) = delete;

  Status create();
  // Draws every source into its cell (the atlas is replaced; empty sources: none). Leaves the
  // default framebuffer bound.
  std::vector<ImposterCell> set_sources(std::span<const ImposterSource> sources);
  // The quads of the next frames, and one probe per slot (alpha 0: no probe for that slot).
  void set_quads(std::span<const TextQuad> imposters, std::span<const TextQuad> probes);
  // The latest answer of slot i's probe (unknown until the GPU has given one).
  ProbeResult probe(std::size_t slot) const;
  std::size_t imposter_count() const { return imposters_; }
  // Reads the answers that are ready (no wait), runs this frame's probes, draws the imposters.
  void draw(const GBuffer& target);

 private:
  void read_answers();

  GlProgram program_, atlas_program_;
  QuadBuffer buffer_;
  GLuint atlas_ = 0;
  GLint u_viewport_ = -1, u_probe_ = -1;
  GLint u_basis_ = -1, u_fit_ = -1, u_depth_ = -1, u_rgb_ = -1, u_sun_ = -1;
  std::size_t imposters_ = 0, probes_ = 0;
  std::vector<std::uint8_t> probe_on_;  // slot probed this frame
  std::vector<GLuint> queries_;
  std::vector<std::uint8_t> pending_;  // a query of the slot is in flight
  std::vector<ProbeResult> answers_;
  std::vector<TextQuad> staging_;
};

}  // namespace berann
