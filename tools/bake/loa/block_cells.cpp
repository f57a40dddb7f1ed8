#include "bake/loa/block_cells.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <utility>
#include <vector>

#include <clipper.hpp>

#include <berann/core/check.hpp>

#include "bake/geometry/clipper_paths.hpp"
#include "bake/geometry/corridor.hpp"
#include "bake/geometry/polygon_math.hpp"
#include "bake/loa/block_pieces.hpp"
#include "bake/parallel.hpp"

namespace berann::bake {

using namespace block_pieces;

namespace {
constexpr double kSeamM = 0.01;
}  // namespace

Bounds2 block_cell_extent(const std::vector<Building>& buildings) {
  Bounds2 extent;
  for (const Building& b : buildings) {
    if (b.landmark) continue;
    for (const auto& part : b.parts) {
      for (const auto& p : part.footprint.outer) extent.add(p);
    }
  }
  if (extent.empty()) return extent;
  extent.min -= glm::dvec2(5.0);
  extent.max += glm::dvec2(5.0);
  return extent;
}

namespace {

// A building's footprint grown by kCellReachM, what its cell may cover: the same at every
// LoA, so computed once for all of them.
using Grown = std::shared_ptr<const ClipperLib::Paths>;
Grown grown_footprint(const Building& b) {
  // Mitred, not rounded: a cell is a symbol of its block, and round corners cost it more
  // vertices than the buildings it stands for.
  ClipperLib::ClipperOffset grow(2.0);
  for (const auto& part : b.parts)
    grow.AddPath(clip::to_path(part.footprint.outer), ClipperLib::jtMiter,
                 ClipperLib::etClosedPolygon);
  auto grown = std::make_shared<ClipperLib::Paths>();
  grow.Execute(*grown, kCellReachM * clip::kScale);
  return grown;
}

// Each of `which`'s buildings' piece among `pieces` (index in it): the first that holds its
// centroid; SIZE_MAX: none.
std::vector<std::size_t> piece_of_buildings(const std::vector<Polygon>& pieces,
                                            const Bounds2& extent,
                                            const std::vector<const Building*>& which,
                                            int threads) {
  std::vector<Bounds2> piece_bounds;
  piece_bounds.reserve(pieces.size());
  for (const Polygon& b : pieces) piece_bounds.push_back(ring_bounds(b.outer));
  // The pieces by the grid squares their bounds touch, in piece order, so that a building
  // tries only the pieces around its centroid (the first that holds it, as over all of them).
  constexpr double kBucketM = 200.0;
  const auto bucket_of = [&extent](glm::dvec2 p) {
    return std::pair<long, long>{static_cast<long>(std::floor((p.x - extent.min.x) / kBucketM)),
                                 static_cast<long>(std::floor((p.y - extent.min.y) / kBucketM))};
  };
  std::map<std::pair<long, long>, std::vector<std::size_t>> buckets;
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    const auto lo = bucket_of(piece_bounds[i].min), hi = bucket_of(piece_bounds[i].max);
    for (long y = lo.second; y <= hi.second; ++y)
      for (long x = lo.first; x <= hi.first; ++x) buckets[{x, y}].push_back(i);
  }
  static const std::vector<std::size_t> kNone;
  std::vector<std::size_t> piece(which.size(), SIZE_MAX);
  parallel_for(which.size(), threads, [&](std::size_t k) {
    const Building& b = *which[k];
    const glm::dvec2 c2 = polygon_centroid(b.parts.front().footprint);
    const auto found = buckets.find(bucket_of(c2));
    for (const std::size_t i : found == buckets.end() ? kNone : found->second) {
      const Bounds2& bb = piece_bounds[i];
      if (c2.x < bb.min.x || c2.x > bb.max.x || c2.y < bb.min.y || c2.y > bb.max.y) continue;
      if (!point_in_polygon(pieces[i], c2)) continue;
      piece[k] = i;
      return;
    }
  });
  return piece;
}

// A building held by a block: its footprint area and area-weighted height summed over its
// parts, its grown footprint.
struct Held {
  Ordinal building;  // its place in the order (the sums follow it)
  std::size_t piece = 0;
  double area = 0.0, height = 0.0;
  Grown grown;
};

// One block's cells: its pieces (in piece order) together, limited to its buildings' grown
// footprints, at their footprint-area-weighted height. None where it holds no area.
std::vector<BlockCell> limit_block(const std::vector<const Polygon*>& pieces,
                                   const std::vector<const Held*>& held) {
  double weighted_height = 0.0, weight = 0.0;  // in the buildings' order
  for (const Held* h : held) {
    weight += h->area;
    weighted_height += h->height;
  }
  if (held.empty() || !(weight > 0.0)) return {};
  ClipperLib::Clipper limit;
  if (pieces.size() == 1) {
    limit.AddPaths(clip::to_paths(*pieces.front()), ClipperLib::ptSubject, true);
  } else {
    // The block's pieces together. Their cuts along a border may sit a unit apart (each
    // square rounds the crossing street's edge from its own ends): grown by kSeamM and
    // shrunk back, the seam closes and the outline is where it was.
    ClipperLib::ClipperOffset grow(1e6);
    for (const Polygon* p : pieces)
      grow.AddPaths(clip::to_paths(*p), ClipperLib::jtMiter, ClipperLib::etClosedPolygon);
    ClipperLib::Paths grown_seams, whole;
    grow.Execute(grown_seams, kSeamM * clip::kScale);
    ClipperLib::ClipperOffset shrink(1e6);
    shrink.AddPaths(grown_seams, ClipperLib::jtMiter, ClipperLib::etClosedPolygon);
    shrink.Execute(whole, -kSeamM * clip::kScale);
    limit.AddPaths(whole, ClipperLib::ptSubject, true);
  }
  for (const Held* h : held) limit.AddPaths(*h->grown, ClipperLib::ptClip, true);
  ClipperLib::Paths limited;
  limit.Execute(ClipperLib::ctIntersection, limited, ClipperLib::pftNonZero,
                ClipperLib::pftNonZero);
  ClipperLib::CleanPolygons(limited, kCellCleanM * clip::kScale);  // near-collinear points
  ClipperLib::Clipper tidy;
  tidy.AddPaths(limited, ClipperLib::ptSubject, true);
  ClipperLib::PolyTree tree_limited;
  tidy.Execute(ClipperLib::ctUnion, tree_limited, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
  std::vector<BlockCell> cells;
  for (Polygon& p : clip::to_polygons(tree_limited))
    cells.push_back({std::move(p), weighted_height / weight, held.size()});
  return cells;
}

// One LoA's cells, built band by band (bottom to top). The pieces are numbered in square
// order over the whole grid, a block's root being its first piece. After each band, the
// blocks with a piece along the band's top border stay open (their pieces and buildings
// kept); the others have all their pieces and are limited. The cells come out band by band,
// each band's by root.
class Level {
 public:
  explicit Level(bool major_only) : major_only_(major_only) {}
  // Whether the last band placed it (a building on the border between two bands comes in
  // both: the first that holds it in a piece has it).
  bool placed(const Ordinal& building) const { return placed_.contains(building); }

  // `grown`: each of the band's buildings' grown footprint (null where every level placed it).
  // The closed blocks' cells that no block to come precedes go to `sink` (as level `level`).
  Status add_band(const SquareGrid& grid, const Bounds2& extent, const Band& band, bool last,
                  const std::vector<Grown>& grown, int threads, std::size_t level,
                  const BlockCellSink& sink) {
    const int nx = grid.nx;
    std::vector<std::vector<Polygon>> pieces_of =
        square_pieces(grid, band, street_runs(band.streets, major_only_), threads);
    // The band's pieces, numbered on from the last band's, with their border runs.
    const std::size_t base = groups_.parent.size();
    std::vector<Polygon> pieces;
    std::vector<std::array<std::vector<BorderRun>, 4>> runs(pieces_of.size());
    for (std::size_t t = 0; t < pieces_of.size(); ++t) {
      const Bounds2 q = grid.square(static_cast<int>(t % nx), band.y0 + static_cast<int>(t / nx));
      for (Polygon& p : pieces_of[t]) {
        border_runs(p.outer, q, base + pieces.size(), runs[t]);
        pieces.push_back(std::move(p));
      }
    }
    pieces_of.clear();
    for (std::size_t i = 0; i < pieces.size(); ++i) groups_.parent.push_back(base + i);
    band_pieces_.emplace_back(base, band.y0);
    const int rows = band.y1 - band.y0;
    for (int y = 0; y < rows; ++y)
      for (int x = 0; x < nx; ++x) {
        const std::size_t t = std::size_t(y) * nx + x;
        if (x + 1 < nx) join_across(runs[t][1], runs[t + 1][0], groups_);  // east | west
        if (y + 1 < rows)
          join_across(runs[t][3], runs[t + std::size_t(nx)][2], groups_);  // north | south
      }
    if (!north_.empty())  // the last band's top row | this band's bottom row
      for (int x = 0; x < nx; ++x)
        join_across(north_[std::size_t(x)], runs[std::size_t(x)][2], groups_);
    // The band's buildings not yet placed, into its pieces.
    std::vector<const BlockCellBuilding*> which;
    std::vector<const Building*> footprints;
    std::vector<const Grown*> grown_of;
    for (std::size_t k = 0; k < band.buildings.size(); ++k)
      if (!placed(band.buildings[k].key)) {
        which.push_back(&band.buildings[k]);
        footprints.push_back(band.buildings[k].building);
        grown_of.push_back(&grown[k]);
      }
    const std::vector<std::size_t> piece_of =
        piece_of_buildings(pieces, extent, footprints, threads);
    std::vector<Held> held = std::move(open_held_);
    std::set<Ordinal> placed_now;
    for (std::size_t k = 0; k < which.size(); ++k) {
      if (piece_of[k] == SIZE_MAX) continue;
      placed_now.insert(which[k]->key);
      Held h{which[k]->key, base + piece_of[k], 0.0, 0.0, *grown_of[k]};
      for (const auto& part : which[k]->building->parts) {  // the building's own sums first
        const double a = polygon_area(part.footprint);
        h.area += a;
        h.height += a * part.height_m;
      }
      held.push_back(std::move(h));
    }
    // The blocks still open: those with a piece along the band's top border.
    std::set<std::size_t> open;
    north_.clear();
    if (!last) {
      for (int x = 0; x < nx; ++x) {
        std::vector<BorderRun>& top = runs[std::size_t(rows - 1) * nx + x][3];
        for (const BorderRun& r : top) open.insert(groups_.find(r.piece));
        north_.push_back(std::move(top));
      }
    }
    // Those open across kBlockMaxSpanM of rows, from the lowest row of the pieces each holds,
    // are closed here all the same: what joins one of them above holds none of its pieces, and
    // its rows count from its own (a block joining an older one takes that one's rows).
    std::map<std::size_t, int> lowest;  // each open block's lowest row
    const auto reach = [&](std::size_t index) {
      const std::size_t root = groups_.find(index);
      if (!open.contains(root)) return;
      const int row = row_of_piece(index);
      if (auto [it, fresh] = lowest.try_emplace(root, row); !fresh)
        it->second = std::min(it->second, row);
    };
    for (const auto& [index, p] : open_pieces_) reach(index);
    for (std::size_t i = 0; i < pieces.size(); ++i) reach(base + i);
    for (const auto& [root, row] : lowest)
      if (grid.ys[std::size_t(band.y1)] - grid.ys[std::size_t(row)] >= kBlockMaxSpanM)
        open.erase(root);
    // The others' pieces and buildings, by root; the open ones' kept for the next band.
    std::map<std::size_t, std::pair<std::vector<const Polygon*>, std::vector<const Held*>>> closed;
    std::map<std::size_t, Polygon> still_open;
    const auto sort_piece = [&](std::size_t index, Polygon& p) {
      const std::size_t root = groups_.find(index);
      if (open.contains(root)) {
        still_open.emplace(index, std::move(p));
      } else {
        closed[root].first.push_back(&p);
      }
    };
    for (auto& [index, p] : open_pieces_) sort_piece(index, p);  // before the band's: in order
    for (std::size_t i = 0; i < pieces.size(); ++i) sort_piece(base + i, pieces[i]);
    std::sort(held.begin(), held.end(),
              [](const Held& a, const Held& b) { return a.building < b.building; });
    std::vector<Held> held_open;
    for (const Held& h : held) {
      const std::size_t root = groups_.find(h.piece);
      if (!open.contains(root)) closed[root].second.push_back(&h);
    }
    std::vector<const std::pair<std::vector<const Polygon*>, std::vector<const Held*>>*> blocks;
    std::vector<std::size_t> roots;
    for (const auto& [root, block] : closed) {
      if (block.second.empty()) continue;
      roots.push_back(root);
      blocks.push_back(&block);
    }
    std::vector<std::vector<BlockCell>> limited(roots.size());
    parallel_for(roots.size(), threads, [&](std::size_t r) {
      limited[r] = limit_block(blocks[r]->first, blocks[r]->second);
    });
    for (Held& h : held)
      if (open.contains(groups_.find(h.piece))) held_open.push_back(std::move(h));
    open_pieces_ = std::move(still_open);
    open_held_ = std::move(held_open);
    placed_ = std::move(placed_now);
    // The band's closed blocks' cells, by root, handed on now: none is held for a block that
    // stays open (one around the whole network's outside, reaching every band, would hold
    // them all).
    for (std::size_t r = 0; r < roots.size(); ++r)
      for (BlockCell& c : limited[r])
        if (Status s = sink(level, std::move(c)); !s.ok()) return s;
    return ok_status();
  }

 private:
  bool major_only_;
  std::set<Ordinal> placed_;                    // the buildings the last band gave a piece
  Groups groups_;                               // over every piece so far
  std::vector<std::vector<BorderRun>> north_;   // the last band's top row: each square's north side
  std::map<std::size_t, Polygon> open_pieces_;  // the open blocks' pieces, by number
  std::vector<Held> open_held_;                 // the open blocks' buildings
  std::vector<std::pair<std::size_t, int>> band_pieces_;  // each band's first piece and row
  int row_of_piece(std::size_t piece) const {
    const auto after = std::upper_bound(band_pieces_.begin(), band_pieces_.end(), piece,
                                        [](std::size_t p, const auto& b) { return p < b.first; });
    return std::prev(after)->second;
  }
};

}  // namespace

struct BlockCellBands::Impl {
  Impl(const Bounds2& e, int t, double square_m, int rows_per_band)
      : grid(e, square_m), extent(e), threads(t), per(std::clamp(rows_per_band, 1, grid.ny)) {}
  SquareGrid grid;
  Bounds2 extent;
  int threads = 1, per = 1;
  std::vector<Level> levels;
  BlockCellSink sink;                        // the caller's, else into `kept`
  std::vector<std::vector<BlockCell>> kept;  // each level's, without a sink
  std::size_t next = 0;                      // the band to come
  std::size_t bands() const { return std::size_t((grid.ny + per - 1) / per); }
  Band empty_band(std::size_t k) const {
    Band band;
    band.y0 = int(k) * per;
    band.y1 = std::min(grid.ny, band.y0 + per);
    return band;
  }
  // The band's buildings' grown footprints (computed once for every level, in the band that
  // places them), then each level's pieces, blocks and cells.
  Status add(const Band& band) {
    std::vector<Grown> grown(band.buildings.size());
    parallel_for(band.buildings.size(), threads, [&](std::size_t i) {
      for (const Level& level : levels)
        if (!level.placed(band.buildings[i].key)) {
          grown[i] = grown_footprint(*band.buildings[i].building);
          return;
        }
    });
    const bool last = next + 1 == bands();
    ++next;  // a band that fails is not given again
    for (std::size_t l = 0; l < levels.size(); ++l)
      if (Status s = levels[l].add_band(grid, extent, band, last, grown, threads, l, sink); !s.ok())
        return s;
    return ok_status();
  }
};

BlockCellBands::BlockCellBands(const Bounds2& extent, int threads, double square_m,
                               int rows_per_band, const std::vector<bool>& major,
                               BlockCellSink sink)
    : impl_(std::make_unique<Impl>(
          extent.empty() ? Bounds2{glm::dvec2(0.0), glm::dvec2(1.0)} : extent, threads, square_m,
          rows_per_band)) {
  if (extent.empty()) impl_->extent = Bounds2{};
  for (const bool m : major) impl_->levels.emplace_back(m);
  impl_->kept.resize(major.size());
  impl_->sink = sink ? std::move(sink) : [kept = &impl_->kept](std::size_t level, BlockCell&& c) {
    (*kept)[level].push_back(std::move(c));
    return ok_status();
  };
}
BlockCellBands::~BlockCellBands() = default;

std::size_t BlockCellBands::bands() const {
  return impl_->extent.empty() ? 0 : impl_->bands();
}

Bounds2 BlockCellBands::rows(std::size_t k) const {
  if (k >= bands()) return Bounds2{};
  const Band band = impl_->empty_band(k);
  return Bounds2{{impl_->grid.xs.front(), impl_->grid.ys[std::size_t(band.y0)]},
                 {impl_->grid.xs.back(), impl_->grid.ys[std::size_t(band.y1)]}};
}

Status BlockCellBands::add(std::size_t k, const std::vector<const Street*>& streets,
                           const std::vector<const Area*>& areas,
                           const std::vector<BlockCellBuilding>& buildings) {
  if (k != impl_->next || k >= bands())
    return Error{"block cells: band " + std::to_string(k) + " given, band " +
                 std::to_string(impl_->next) + " of " + std::to_string(bands()) + " expected"};
  const SquareGrid& grid = impl_->grid;
  Band band = impl_->empty_band(k);
  for (const Street* s : streets)
    if (const auto r = street_rows(grid, *s); !r.empty() && r.y1 >= band.y0 && r.y0 < band.y1)
      band.streets.push_back(s);
  for (const Area* a : areas) {
    if (a->feature_class != FeatureClass::water) continue;
    water_to_squares(
        grid, *a, band.y0, band.y1, [&](int x, int y, const Polygon* whole, Polygon piece) {
          const std::size_t square = std::size_t(y - band.y0) * std::size_t(grid.nx) + x;
          band.water.push_back({square, whole, std::move(piece)});
        });
  }
  for (const BlockCellBuilding& b : buildings)
    if (const auto [lo, hi] = building_rows(grid, *b.building);
        lo <= hi && hi >= band.y0 && lo < band.y1)
      band.buildings.push_back(b);
  return impl_->add(band);
}

std::vector<std::vector<BlockCell>> BlockCellBands::cells() {
  std::vector<std::vector<BlockCell>> out = std::move(impl_->kept);
  out.resize(impl_->levels.size());
  return out;
}

// The cells of the levels `major` (G1: false, G2: true) of the whole inputs, band by band,
// each building's key its index (the inputs' order), the water cut once for every band.
class BlockCellBandsWhole {
 public:
  static std::vector<std::vector<BlockCell>> cells_of_levels(const std::vector<Street>& streets,
                                                             const std::vector<Building>& buildings,
                                                             const std::vector<Area>& areas,
                                                             const std::vector<bool>& major,
                                                             int threads, double square_m,
                                                             int rows_per_band) {
    const Bounds2 extent = block_cell_extent(buildings);
    if (extent.empty()) return std::vector<std::vector<BlockCell>>(major.size());
    BlockCellBands cells(extent, threads, square_m, rows_per_band, major);
    std::vector<Band> bands =
        bands_of(cells.impl_->grid, cells.impl_->per, streets, areas, buildings);
    for (Band& band : bands) {
      const Status kept = cells.impl_->add(band);  // into the cells' own lists
      BERANN_CHECK(kept.ok(), "block cells kept in their lists");
      band = Band{};  // its share of the inputs is spent
    }
    return cells.cells();
  }
};

std::vector<BlockCell> build_block_cells(const std::vector<Street>& streets,
                                         const std::vector<Building>& buildings,
                                         const std::vector<Area>& areas, bool major_only,
                                         int threads, double square_m, int rows_per_band) {
  return std::move(BlockCellBandsWhole::cells_of_levels(streets, buildings, areas, {major_only},
                                                        threads, square_m, rows_per_band)
                       .front());
}

BlockCellSets build_block_cell_sets(const std::vector<Street>& streets,
                                    const std::vector<Building>& buildings,
                                    const std::vector<Area>& areas, int threads, double square_m,
                                    int rows_per_band) {
  auto levels = BlockCellBandsWhole::cells_of_levels(streets, buildings, areas, {false, true},
                                                     threads, square_m, rows_per_band);
  return {std::move(levels[0]), std::move(levels[1])};
}

}  // namespace berann::bake
