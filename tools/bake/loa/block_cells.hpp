// Levels of abstraction for buildings (paper §3.3): G1 building-block cells, the blocks the
// street network cuts out of the extent, one prism per block that holds buildings, at the
// footprint-area-weighted mean height of its buildings; G2 the same with the major streets
// only (tertiary and above), so cells are coarse. Landmarks are not merged (they are kept
// as they are in every LoA by the scene builder). Street areas come from Clipper offsets.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include <berann/core/result.hpp>

#include "bake/geometry/polygon_math.hpp"
#include "bake/model.hpp"

namespace berann::bake {

struct BlockCell {
  Polygon polygon;
  double height_m = 0.0;
  std::size_t building_count = 0;
};

// Streets of the network are buffered by their half width (paths and railways excluded;
// major_only keeps tertiary and above) and water areas are cut out too; blocks with no
// building are dropped, and each cell is limited to its buildings' surroundings (footprints
// grown by kCellReachM), so a block that is open to fields or hills does not fill them.
inline constexpr double kCellReachM = 12.0;
inline constexpr double kCellCleanM = 0.75;  // outline points closer than this to a line merge
// The network is united square by square (square_m, on `threads` threads), so the time
// grows with the city's size, not faster: a block across squares is cut into pieces there
// and joined again where the pieces' outlines meet along the border, with the same cell,
// height and count as one united network gives. The squares are taken in bands of
// rows_per_band rows, bottom to top: a band holds its own pieces and its buildings' grown
// footprints, and only the blocks still open across its top border are kept for the next,
// so the memory follows a band (and the largest block), not the extent. A block taller than
// kBlockMaxSpanM (the network's outside, around the whole city, or open country) is closed at
// the top of the band that reaches that span, its part above a block of its own: the largest
// block held is that tall, whatever the extent. The cells are the same whatever the band, bit
// for bit, where no block is cut so; their order is the bands' (each band's closed blocks, by
// their first piece in square order), so it follows rows_per_band.
inline constexpr double kBlockSquareM = 1000.0;
inline constexpr int kBlockBandRows = 1;
inline constexpr double kBlockMaxSpanM = 8000.0;
std::vector<BlockCell> build_block_cells(const std::vector<Street>& streets,
                                         const std::vector<Building>& buildings,
                                         const std::vector<Area>& areas, bool major_only,
                                         int threads = 1, double square_m = kBlockSquareM,
                                         int rows_per_band = kBlockBandRows);

// Both LoAs' cells (G1: every street, G2: the major ones), the buildings' grown footprints
// computed once for both.
struct BlockCellSets {
  std::vector<BlockCell> g1, g2;
};
BlockCellSets build_block_cell_sets(const std::vector<Street>& streets,
                                    const std::vector<Building>& buildings,
                                    const std::vector<Area>& areas, int threads = 1,
                                    double square_m = kBlockSquareM,
                                    int rows_per_band = kBlockBandRows);

// The extent the squares cover: the (non-landmark) buildings' footprints, with a margin.
Bounds2 block_cell_extent(const std::vector<Building>& buildings);

// A building handed to BlockCellBands with its place in the whole input's order (its ordinal,
// model.hpp): the block's heights are summed in that order.
struct BlockCellBuilding {
  Ordinal key;
  const Building* building = nullptr;
};

// A cell of level `level` (its index in BlockCellBands' `major`) handed on as the band that
// closes its block is done; an error ends that band.
using BlockCellSink = std::function<Status(std::size_t level, BlockCell&& cell)>;

// The cells built band by band from what the caller hands over one band at a time (a plan
// importing region by region), the same as build_block_cell_sets over the whole inputs
// gives: the squares over `extent` (block_cell_extent of every building, a first pass's),
// then band after band, bottom to top, whatever reaches its rows (rows(k)): the streets and
// water areas, each list in the inputs' order, and the buildings (their centroid in the rows
// or on their border: a building handed to two bands is placed once; within one band each
// once). More is taken as given and left: a region's import, its halo included, serves as
// it is. The whole-input path (build_block_cell_sets) cuts every water area spanning squares
// once for all the bands, and so holds those pieces together.
// With a `sink`, each level's cells are handed to it in that order as each band closes their
// blocks, so that what is held is the open blocks, not the extent's cells.
class BlockCellBands {
 public:
  BlockCellBands(const Bounds2& extent, int threads = 1, double square_m = kBlockSquareM,
                 int rows_per_band = kBlockBandRows, const std::vector<bool>& major = {false, true},
                 BlockCellSink sink = {});
  ~BlockCellBands();
  std::size_t bands() const;
  Bounds2 rows(std::size_t k) const;  // band k's squares, the whole extent wide (empty: none)
  // Band k (the next; another is an error). Nothing but the lists is read after it returns.
  Status add(std::size_t k, const std::vector<const Street*>& streets,
             const std::vector<const Area*>& areas,
             const std::vector<BlockCellBuilding>& buildings);
  // After the last band: each level's cells (G1, G2), in the bands' order (with a sink: none,
  // every one handed to it).
  std::vector<std::vector<BlockCell>> cells();

 private:
  friend class BlockCellBandsWhole;  // the whole inputs at once (block_cells.cpp)
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace berann::bake
