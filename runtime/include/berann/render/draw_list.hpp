/// @file
/// The draw list of one frame, on the CPU: which meshes the geometry pass draws and in which
/// order. A mesh is culled when its *bent* bounds (the panorama's CPU twin) lie outside the
/// camera frustum; the rest are sorted near to far (by the distance of their undeformed box
/// centre to the camera) so early depth rejection works. No GL here: tests build draw lists
/// without a context. Does not choose LoAs or read relevance (the view does, before this).
#pragma once

#include <cstddef>
#include <vector>

#include <glm/mat4x4.hpp>

#include <berann/core/aabb.hpp>
#include <berann/panorama/deformation.hpp>
#include <berann/render/camera.hpp>

namespace berann {

struct DrawItem {
  std::size_t mesh = 0;       ///< index into the bounds the list was built from
  double distance2_m2 = 0.0;  ///< squared distance of the box centre to the camera
};

class DrawList {
 public:
  /// bounds[i]: mesh i's undeformed bounds in ENU; empty boxes (nothing to draw) are skipped.
  /// With `bend` false the boxes are tested as they are (plain perspective).
  void build(const std::vector<Aabb>& bounds, const panorama::Deformation& deformation,
             const Camera& camera, bool cull);
  const std::vector<DrawItem>& items() const { return items_; }
  std::size_t culled() const { return culled_; }

 private:
  std::vector<DrawItem> items_;  ///< kept between frames: no allocation once grown
  std::size_t culled_ = 0;
};

/// True when all eight corners of `box` lie beyond one clip plane of `view_projection`
/// (camera-relative: the box is shifted by -camera_enu first).
bool outside_frustum(const glm::dmat4& view_projection, const glm::dvec3& camera_enu,
                     const Aabb& box);

}  // namespace berann
