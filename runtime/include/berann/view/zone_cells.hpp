/// @file
/// Relevance over the stylization zones (paper §3.3): where relevance is high — the route
/// corridor, the regions of interest — the city stays at G0 whatever zone it lies in. Built
/// once per scene: which cell of each coarser LoA (a G1 block, a G2 coarse cell) covers each
/// original building of the first LoA (its ground centroid inside the cell's roof), and which
/// features each LoA tile holds. Per frame, from the relevance values: a cell is *opened* when
/// its own relevance or that of a building it covers reaches the threshold; every building an
/// open cell covers is then drawn in every zone (ZoneOverride::shown) and the open cell hidden,
/// so no block stands inside its own buildings. A building that no cell of some LoA covers is
/// always shown (it would vanish in that LoA's zone). Landmarks are in every LoA already and
/// are never overridden. Allocates nothing per frame. No GL.
///
/// Built as tiles arrive (a streamed pack decodes its tiles as the view needs them): a
/// building maps to a cell once both its own tile and the coarser tile holding the cell have
/// been added, in either order; until then it counts as uncovered (shown in every zone where
/// its tile is drawn).
#pragma once

#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

#include <berann/render/feature_style.hpp>
#include <berann/scene/scene.hpp>
#include <berann/view/relevance.hpp>

namespace berann {

class ZoneRoofGrid;

class ZoneCells {
 public:
  ZoneCells();
  ~ZoneCells();
  ZoneCells(ZoneCells&&) noexcept;
  ZoneCells& operator=(ZoneCells&&) noexcept;

  /// Forgets every tile of a scene with `loa_count` LoAs.
  void reset(const Scene& scene, int loa_count);
  /// Adds one decoded tile of LoA `loa` (0: the first; < 0: not a LoA, ignored), once (a tile
  /// read again after an eviction changes nothing): the features it holds, and for a coarser
  /// LoA its cells' roofs, which the buildings under them then map to.
  void add_tile(const Scene& scene, std::size_t tile, int loa, const Mesh& mesh);
  /// reset(), then add_tile() for every loaded tile.
  /// tile_loa[i]: the LoA index of scene tile i (0 = the original buildings), or -1 (base
  /// layer, or not drawn). `loa_count`: the pack's LoAs.
  void build(const Scene& scene, std::span<const int> tile_loa, int loa_count);
  /// Sets styles[id].zone for every building and cell (the rest untouched) and forced[i] = 1
  /// for the scene tiles that hold an overridden feature. `appearance` by feature id.
  void apply(std::span<const FeatureAppearance> appearance, float threshold,
             std::span<FeatureStyle> styles, std::span<std::uint8_t> forced) const;
  /// Buildings of the first LoA that no cell of some coarser LoA covers (always shown).
  std::size_t uncovered() const { return uncovered_; }
  /// The cell of LoA `loa` (>= 1) covering building `id`, or 0.
  std::uint32_t cell_of(int loa, std::uint32_t id) const;

 private:
  /// A first-LoA building that can open, and where its cells are in cells_of_.
  struct Building {
    std::uint32_t id = 0, slot = 0;
  };
  std::vector<Building> buildings_;
  std::vector<std::uint32_t> cells_;  ///< features of the coarser LoAs
  /// The cells of the buildings added so far, not of every feature (a pack's buildings far
  /// from the view have none): per building slot, one per coarser LoA (0: none).
  std::size_t coarser_ = 0;
  std::unordered_map<std::uint32_t, std::uint32_t> slot_of_;  ///< building id -> its slot
  std::vector<std::uint32_t> cells_of_;  ///< [slot * coarser_ + loa - 1] -> cell or 0
  std::span<const std::uint32_t> cells_of(const Building& b) const {
    return {cells_of_.data() + b.slot * coarser_, coarser_};
  }
  std::vector<std::vector<std::uint32_t>> tile_ids_;  ///< per scene tile: features it holds
  /// Per feature, one byte of these bits: uncovered somewhere (always shown), opened (per
  /// frame scratch, hence mutable), seen in LoA 0, seen in a coarser LoA.
  static constexpr std::uint8_t kAlwaysShown = 1, kOpen = 2, kInFirst = 4, kIsCell = 8;
  mutable std::vector<std::uint8_t> flags_;
  bool has(std::uint32_t id, std::uint8_t bit) const { return (flags_[id] & bit) != 0; }
  void set(std::uint32_t id, std::uint8_t bit, bool on) const {
    flags_[id] = static_cast<std::uint8_t>(on ? flags_[id] | bit : flags_[id] & ~bit);
  }
  std::vector<std::uint8_t> tile_added_;  ///< per scene tile
  std::vector<ZoneRoofGrid> grids_;       ///< per coarser LoA: its cells' roofs
  std::size_t uncovered_ = 0;
  void cover(const Scene& scene, const Building& b);  ///< the cells of building `b` so far
};

}  // namespace berann
