// The label pass: screen-space glyph quads (street labels, landmark names) from the SDF glyph
// atlas, drawn into the output colour after the composite, depth-tested against the
// G-buffer's depth (so what stands in front of a street hides its name) without writing
// depth or feature ids. Placement is the caller's (view/street_labels). Owns the program, the
// atlas texture and a dynamic vertex buffer; requires a current context.
#pragma once

#include <span>
#include <vector>

#include <berann/core/result.hpp>
#include <berann/render/text_quad.hpp>
#include "render/gl_program.hpp"

namespace berann {

class GBuffer;

// Screen quads (TextQuad: pixel corners, uv, depth, alpha) in a dynamic vertex buffer with the
// label shaders' attribute layout: the glyphs of the label pass, the imposters and probes.
class QuadBuffer {
 public:
  QuadBuffer() = default;
  ~QuadBuffer();
  QuadBuffer(const QuadBuffer&) = delete;
  QuadBuffer& operator=(const QuadBuffer&) = delete;
  void create();
  // Copies the quads into the buffer (grown when needed); returns their count.
  std::size_t upload(std::span<const TextQuad> quads);
  // Draws quads [first, first + count) of the last upload with the bound program.
  void draw(std::size_t first, std::size_t count) const;

 private:
  GLuint vao_ = 0, vbo_ = 0;
  std::size_t capacity_ = 0;
  std::vector<float> scratch_;
};

class LabelPass {
 public:
  LabelPass() = default;
  ~LabelPass();
  LabelPass(const LabelPass&) = delete;
  LabelPass& operator=(const LabelPass&) = delete;

  Status create();
  // The atlas (R8, linear filtering); an empty image draws nothing.
  void set_atlas(const SdfAtlasImage& atlas);
  bool has_atlas() const { return atlas_size_.x > 0; }
  // The quads of the next frames (copied into the vertex buffer now).
  void set_quads(std::span<const TextQuad> quads, const TextStyle& style);
  std::size_t quad_count() const { return quads_; }
  void draw(const GBuffer& target) const;

 private:
  GlProgram program_;
  QuadBuffer buffer_;
  GLuint atlas_ = 0;
  GLint u_viewport_ = -1, u_text_rgb_ = -1, u_halo_rgb_ = -1, u_halo_ = -1;
  glm::ivec2 atlas_size_{0, 0};
  std::size_t quads_ = 0;
  TextStyle style_;
};

}  // namespace berann
