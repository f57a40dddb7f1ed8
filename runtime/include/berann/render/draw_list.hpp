/// @file
/// The draw list of one frame, on the CPU: which meshes the geometry pass draws and in which
/// order. A mesh is culled when its *bent* bounds (the panorama's CPU twin) lie outside the
/// camera frustum; the rest are sorted near to far (by the distance of their undeformed box
/// centre to the camera) so early depth rejection works. No GL here: tests build draw lists
/// without a context. Does not choose LoAs or read relevance (the view does, before this).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include <glm/mat4x4.hpp>

#include <berann/core/aabb.hpp>
#include <berann/panorama/deformation.hpp>
#include <berann/panorama/preset.hpp>
#include <berann/render/camera.hpp>

namespace berann {

struct DrawItem {
  std::size_t mesh = 0;       ///< index into the bounds the list was built from
  double distance2_m2 = 0.0;  ///< squared distance of the box centre to the camera
  bool zoned = false;         ///< drawn with the zones' screen door (geometry_zoned.frag)
};

/// The stylization zones of a frame as the draw list sees them: per mesh its LoA (or
/// kAlwaysDrawn), the zones in metres ahead of the camera along the bend frame's forward axis.
/// A LoA mesh is listed where its box's range of distances ahead reaches a zone of its LoA;
/// it is `zoned` unless that range lies inside the core of one such zone (no blend) — then it
/// is drawn whole. enabled[i] == 2 (the mesh holds features the zones override) lists it
/// wherever it is, zoned.
struct DrawZones {
  static constexpr int kAlwaysDrawn = -1;
  const panorama::StylizationZones* zones = nullptr;  ///< null or count 0: no zones
  std::span<const int> layers;                        ///< per mesh; past its end kAlwaysDrawn
  glm::dvec2 forward{0.0, 1.0};
};

class DrawList {
 public:
  /// bounds[i]: mesh i's undeformed bounds in ENU; empty boxes (nothing to draw) are skipped.
  /// With `bend` false the boxes are tested as they are (plain perspective). `enabled[i]` 0
  /// leaves mesh i out (not counted as culled); indices past its end are enabled.
  void build(const std::vector<Aabb>& bounds, const panorama::Deformation& deformation,
             const Camera& camera, bool cull, std::span<const std::uint8_t> enabled = {},
             const DrawZones& zones = {});
  const std::vector<DrawItem>& items() const { return items_; }
  std::size_t culled() const { return culled_; }
  std::size_t zoned() const { return zoned_; }  ///< items drawn with the screen door
  std::size_t out_of_zone() const {
    return out_of_zone_;
  }  ///< LoA meshes no zone of theirs reaches

 private:
  std::vector<DrawItem> items_;  ///< kept between frames: no allocation once grown
  std::size_t culled_ = 0, zoned_ = 0, out_of_zone_ = 0;
};

/// The range of ground distances ahead (along `forward`, from the camera) that `box` covers:
/// what the stylization zones are measured in.
std::pair<double, double> ahead_range(const Aabb& box, glm::dvec2 camera_xy, glm::dvec2 forward);

/// True when all eight corners of `box` lie beyond one clip plane of `view_projection`
/// (camera-relative: the box is shifted by -camera_enu first).
bool outside_frustum(const glm::dmat4& view_projection, const glm::dvec3& camera_enu,
                     const Aabb& box);

}  // namespace berann
