// What the vertex shader needs to bend: the std140 BendBlock (zone, axes, reference plane,
// end tangent, analytic arc pieces) in a uniform buffer at binding 0, and the curve LUT
// texture. Rebuilt from the frame's Deformation (the CPU twin) with no allocation once grown.
// Requires a current context.
#pragma once

#include <GLES3/gl3.h>

#include <vector>

#include <glm/vec4.hpp>

#include <berann/panorama/deformation.hpp>
#include <berann/render/bend_mode.hpp>

namespace berann {

class BendResources {
 public:
  BendResources() = default;
  ~BendResources();
  BendResources(const BendResources&) = delete;
  BendResources& operator=(const BendResources&) = delete;

  void create(int lut_texels);
  void set_lut_resolution(int texels);  // clamped to [2, 4096]
  int lut_texels() const { return lut_texels_; }

  // Uploads the bend of this frame; `mode` off (or a disabled deformation) draws plain.
  void update(const panorama::Deformation& deformation, BendMode mode);
  // Binds the uniform buffer to binding 0 and the LUT to texture unit 0.
  void bind() const;

 private:
  GLuint ubo_ = 0;
  GLuint lut_tex_ = 0;
  int lut_texels_ = 0;
  std::vector<glm::vec4> lut_scratch_;
};

}  // namespace berann
