// The composite pass: one full-screen triangle over the G-buffer into the output colour —
// the sky gradient where no feature was drawn, edge enhancement at feature-id
// discontinuities. Later styles (zone blends, relevance tints) join this one pass, not
// another. Owns the program; requires a current context.
#pragma once

#include <berann/core/result.hpp>
#include <berann/render/palette.hpp>
#include "render/gl_program.hpp"

namespace berann {

class GBuffer;

class CompositePass {
 public:
  CompositePass() = default;
  ~CompositePass();
  CompositePass(const CompositePass&) = delete;
  CompositePass& operator=(const CompositePass&) = delete;

  Status create(const Palette& palette);
  void set_palette(const Palette& palette);
  void draw(const GBuffer& source) const;

 private:
  GlProgram program_;
  GLuint empty_vao_ = 0;
};

}  // namespace berann
