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
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <berann/render/feature_style.hpp>
#include <berann/scene/scene.hpp>
#include <berann/view/relevance.hpp>

namespace berann {

class ZoneCells {
 public:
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
  std::vector<std::uint32_t> buildings_;              ///< first-LoA buildings that can open
  std::vector<std::uint32_t> cells_;                  ///< features of the coarser LoAs
  std::vector<std::vector<std::uint32_t>> cell_of_;   ///< [loa - 1][building] -> cell or 0
  std::vector<std::vector<std::uint32_t>> tile_ids_;  ///< per scene tile: features it holds
  std::vector<std::uint8_t> always_shown_;            ///< per feature: uncovered somewhere
  mutable std::vector<std::uint8_t> open_;            ///< per feature, per frame scratch
  std::size_t uncovered_ = 0;
};

}  // namespace berann
