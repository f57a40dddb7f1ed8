// The composite pass: one full-screen triangle over the G-buffer into the output colour —
// the sky gradient where no feature was drawn, edge enhancement at feature-id
// discontinuities. Later styles (zone blends, relevance tints) join this one pass, not
// another. Owns the program; requires a current context.
#pragma once

#include <array>
#include <bitset>

#include <berann/core/result.hpp>
#include <berann/render/palette.hpp>
#include "render/gl_program.hpp"

namespace berann {

class GBuffer;

class CompositePass {
 public:
  // The defines of the variants' features, bit k of a variant's key: names[k].
  static constexpr const char* kDefineNames[] = {"BERANN_CREASES", "BERANN_SHORES"};
  CompositePass() = default;
  ~CompositePass();
  CompositePass(const CompositePass&) = delete;
  CompositePass& operator=(const CompositePass&) = delete;

  Status create(const Palette& palette);
  // A palette that turns creases or shore lines on or off switches to (building once) the
  // program compiled with exactly those; where that fails, the pass warns and keeps its own.
  void set_palette(const Palette& palette);
  void draw(const GBuffer& source) const;

 private:
  static constexpr unsigned kCreases = 1, kShores = 2, kVariants = 4;
  static unsigned features_of(const Palette& palette);
  Status build_variant(unsigned features);
  const GlProgram& program() const { return variants_[current_]; }
  std::array<GlProgram, kVariants> variants_;  // id 0: not built yet
  std::bitset<kVariants> failed_;
  unsigned current_ = 0;
  GLuint empty_vao_ = 0;
};

}  // namespace berann
