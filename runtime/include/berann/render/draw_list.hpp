/// @file
/// The draw list of one frame, on the CPU: which meshes — and which chunks of them — the
/// geometry pass draws and in which order. A mesh is culled when its *bent* bounds (the
/// panorama's CPU twin) lie outside the camera frustum; so is each chunk of a mesh that stays
/// (its triangles regrouped into compact pieces at upload, chunk_mesh); what remains is sorted
/// near to far (by the distance of its undeformed box centre to the camera) so early depth
/// rejection works. No GL here: tests build draw lists without a context. Does not choose LoAs
/// or read relevance (the view does, before this).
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
#include <berann/scene/mesh.hpp>

namespace berann {

struct DrawItem {
  static constexpr std::uint32_t kWhole = 0xffffffffu;
  std::size_t mesh = 0;          ///< index into the bounds the list was built from
  std::uint32_t chunk = kWhole;  ///< the mesh's chunk, or kWhole: all of it
  double distance2_m2 = 0.0;     ///< squared distance of the box centre to the camera
  bool zoned = false;            ///< drawn with the zones' screen door (geometry_zoned.frag)
  bool ground = false;           ///< a ground mesh: listed after those standing on it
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
  /// chunk_bounds[i]: mesh i's chunks (chunk_mesh); a listed mesh with more than one is listed
  /// chunk by chunk, each culled and sorted on its own (zoned as its mesh); past its end, or
  /// with at most one, the mesh is listed whole.
  /// ground[i] != 0: mesh i lies flat on the ground (streets, water, terrain: nothing that
  /// stands up), and is listed after every mesh that is not, each group near to far: the
  /// buildings are drawn first and early depth rejects the ground they hide, so a software
  /// rasterizer does not shade it (on llvmpipe the ground under the city is most of the
  /// overdraw). Past its end a mesh stands up.
  void build(const std::vector<Aabb>& bounds, const panorama::Deformation& deformation,
             const Camera& camera, bool cull, std::span<const std::uint8_t> enabled = {},
             const DrawZones& zones = {}, std::span<const std::vector<Aabb>> chunk_bounds = {},
             std::span<const std::uint8_t> ground = {});
  const std::vector<DrawItem>& items() const { return items_; }
  std::size_t culled() const { return culled_; }                ///< meshes
  std::size_t chunks_culled() const { return chunks_culled_; }  ///< of meshes listed
  std::size_t zoned() const { return zoned_; }  ///< items drawn with the screen door
  std::size_t out_of_zone() const {
    return out_of_zone_;
  }  ///< LoA meshes no zone of theirs reaches

 private:
  std::vector<DrawItem> items_;  ///< kept between frames: no allocation once grown
  std::size_t culled_ = 0, zoned_ = 0, out_of_zone_ = 0, chunks_culled_ = 0;
};

/// A mesh's triangles regrouped into spatially compact chunks of at most `max_triangles`
/// (median splits of the triangle centroids along the longer horizontal axis), each chunk
/// keeping its triangles' original order: what lets the draw list cull a tile partly in view
/// piece by piece and draw it near to far. A chunk holding a landmark takes the whole mesh's
/// bounds (the view scales landmarks beyond their undeformed box).
struct MeshChunks {
  std::vector<std::uint32_t> indices;  ///< the mesh's triangles, chunk after chunk
  std::vector<std::uint32_t> first;    ///< chunk k is indices [first[k], first[k + 1])
  std::vector<Aabb> bounds;            ///< chunk k's undeformed bounds in ENU
};
MeshChunks chunk_mesh(const Mesh& mesh, std::size_t max_triangles);

/// The range of ground distances ahead (along `forward`, from the camera) that `box` covers:
/// what the stylization zones are measured in.
std::pair<double, double> ahead_range(const Aabb& box, glm::dvec2 camera_xy, glm::dvec2 forward);

/// True when all eight corners of `box` lie beyond one clip plane of `view_projection`
/// (camera-relative: the box is shifted by -camera_enu first).
bool outside_frustum(const glm::dmat4& view_projection, const glm::dvec3& camera_enu,
                     const Aabb& box);

}  // namespace berann
