// Which tiles of a scene pack the view needs this frame, and at which level of abstraction:
// the policy half of tile streaming (tile_streamer.hpp does the reading, decoding, uploading
// and evicting). Pure CPU, no GL, no files: tests drive it with a Scene index and a camera.
//
// A pack's tiles are per layer ("base", "G0", "G1", ...); TileCells groups the entries of one
// grid cell (the same tile origin) so a cell is chosen once and its layers follow. A cell is
// wanted when
//   - it lies within near_radius_m of the camera target (under and just ahead of the car:
//     these are loaded before the first frame and are never left missing), or
//   - its *bent* bounds, grown by margin_m, meet the camera frustum (what the panorama shows,
//     culled exactly as the draw list culls), or
//   - it lies within margin_m of the look-ahead: the route ahead of the route progress, else
//     the heading, over max(min_lookahead_m, speed * lookahead_s).
// Priority is the ground distance from the target (nearest first), near cells before the rest.
// For each wanted cell the LoaChoice says which building LoAs it needs from its reach (the
// distance range ahead of the camera along the bent sheet, which keeps ground distances); the
// base layer is always wanted: the far ground (kFarBaseLayer, where the pack has one) instead
// of the fine base where the cell begins Scene::far_base_from_m ahead or farther and is not
// near, the fine base elsewhere (far_ground_wanted). The LoaChoice is a replaceable function: the
// stylization zones give their own; the default wants the near LoA (G0) up to a distance and only
// the pack's coarsest LoA beyond it, so far tiles never cost G0 memory.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include <glm/vec2.hpp>

#include <berann/core/aabb.hpp>
#include <berann/geo/route_file.hpp>
#include <berann/panorama/deformation.hpp>
#include <berann/render/camera.hpp>
#include <berann/scene/scene.hpp>

namespace berann {

// A set of building LoAs: bit i is Scene::loas[i].
using LoaSet = std::uint32_t;

// Where a tile lies from the camera, for the LoA choice.
struct TileReach {
  double ahead_min_m = 0.0;   // the tile's distance range ahead of the camera along the bent
  double ahead_max_m = 0.0;   // sheet (ground distance along the heading; negative: behind)
  double distance_m = 0.0;    // nearest ground distance from the camera
  double bend_start_m = 0.0;  // the frame's bend: the transition zone [start, end] ahead
  double bend_end_m = 0.0;
  std::size_t cell = 0;  // TileCells::cells() index
};

// The LoAs a tile at `reach` needs; `loa_count` LoAs in the pack (Scene::loas order, finest
// first). Returns a subset of the low loa_count bits; the base layer is wanted regardless.
using LoaChoice = std::function<LoaSet(const TileReach& reach, std::size_t loa_count)>;

// The default until the stylization zones land: `near_loa` while the tile begins closer than
// `coarse_from_m` ahead (< 0: the bend start), else the coarsest LoA (the last one).
LoaSet default_loa_choice(const TileReach& reach, std::size_t loa_count, std::size_t near_loa,
                          double coarse_from_m);

// Whether a cell at `reach` (near: within near_radius_m of the target) draws the far ground
// rather than the fine base: it begins `far_from_m` ahead or farther (0: no far ground).
bool far_ground_wanted(const TileReach& reach, bool near, double far_from_m);

// Ground distance from p to the box's rectangle (0 inside).
double ground_distance_m(const glm::dvec2& p, const Aabb& box);

struct TileChoiceOptions {
  double near_radius_m = 150.0;  // cells around the target: loaded before a frame draws
  double margin_m = 100.0;       // grows the bent bounds and the look-ahead corridor
  double lookahead_s = 10.0;     // look-ahead along the route or the heading
  double min_lookahead_m = 400.0;
};

// The camera and the car of one frame.
struct TileView {
  Camera camera;
  const panorama::Deformation* deformation = nullptr;  // null: plain perspective
  glm::dvec2 target_enu{0.0};                          // the car / the camera's look-at point
  glm::dvec2 heading_enu{0.0, 1.0};                    // unit, horizontal
  double speed_mps = 0.0;
  const RoutePolyline* route = nullptr;  // null: look ahead along the heading
  double route_s_m = 0.0;
};

// The grid cells of a pack: per cell its layers' tile indices (into Scene::tiles) and the
// union of their bounds.
struct TileCell {
  Aabb bounds_enu;
  std::vector<std::size_t> tiles;  // the cell's tiles, any layer
  int base = -1;                   // the base layer's tile, -1 none
  int far_base = -1;               // the far ground's tile (kFarBaseLayer), -1 none
  std::vector<int> loa_tiles;      // per Scene::loas index: the tile, -1 none
};

class TileCells {
 public:
  explicit TileCells(const Scene& scene);
  const std::vector<TileCell>& cells() const { return cells_; }
  std::size_t cell_of(std::size_t tile) const { return cell_of_[tile]; }
  // The grid's spacing: the smallest distance between two cell origins along an axis (500 m
  // where the pack has a single cell).
  double cell_size_m() const { return cell_size_m_; }
  // Scene::far_base_from_m (0: the pack has no far ground).
  double far_base_from_m() const { return far_base_from_m_; }
  // The tile of the cell's other base variant (fine <-> far), -1 none.
  int other_base(std::size_t tile) const;

 private:
  std::vector<TileCell> cells_;
  double cell_size_m_ = 500.0;
  double far_base_from_m_ = 0.0;
  std::vector<std::size_t> cell_of_;  // per Scene::tiles index
};

struct TileWant {
  std::size_t tile = 0;     // Scene::tiles index
  double priority_m = 0.0;  // lower first: the cell's ground distance from the target
  bool near = false;        // within near_radius_m: never left missing
};

// One frame's choice; kept between frames so choosing allocates nothing once grown.
struct TileChoice {
  std::vector<TileWant> wants;        // nearest first
  std::vector<glm::dvec2> lookahead;  // the look-ahead points used
};

// Where a cell lies from the camera of `view`.
TileReach tile_reach(const Aabb& box, const TileView& view);

// This frame's wanted tiles, nearest first, into `out`. `loa_choice` empty:
// default_loa_choice(reach, n, 0, -1).
void choose_tiles(const TileCells& cells, const TileView& view, const TileChoiceOptions& options,
                  const LoaChoice& loa_choice, TileChoice& out);

}  // namespace berann
