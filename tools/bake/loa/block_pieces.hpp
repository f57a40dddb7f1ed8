// The network's pieces for the block cells (block_cells.hpp): the squares over the extent,
// the streets in runs, each square less its buffered streets and water as pieces, and the
// border runs and union-find that join pieces into blocks across square borders; the bands
// of rows the cells are built in, and what reaches each. Internal to loa/.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <functional>
#include <utility>
#include <vector>

#include "bake/geometry/clipper_paths.hpp"
#include "bake/geometry/corridor.hpp"
#include "bake/geometry/polygon_math.hpp"
#include "bake/loa/block_cells.hpp"
#include "bake/model.hpp"

namespace berann::bake::block_pieces {

// Union-find over the pieces: the blocks are the pieces joined across square borders.
struct Groups {
  std::vector<std::size_t> parent;
  std::size_t find(std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  }
  void join(std::size_t a, std::size_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);  // the first piece stays the root
  }
};

// Where a piece's outline runs along one side of its square: [lo, hi] along that side.
struct BorderRun {
  double lo, hi;
  std::size_t piece;
};

// The runs of `ring` along the square's four sides (x = x0, x = x1, y = y0, y = y1): the
// pieces' vertices there are the cut's, exactly on the side (Clipper cuts an axis-aligned
// edge at its own coordinate).
void border_runs(const Ring& ring, const Bounds2& square, std::size_t piece,
                 std::array<std::vector<BorderRun>, 4>& runs);

// Joins the pieces whose runs on the two sides of one border overlap by more than a unit.
void join_across(std::vector<BorderRun> a, std::vector<BorderRun> b, Groups& groups);

// The squares over the extent: borders on Clipper's grid, each shared by the squares on its
// two sides (so the cuts along a border are the same on both).
struct SquareGrid {
  int nx = 1, ny = 1;
  std::vector<double> xs, ys;  // nx + 1, ny + 1 borders
  SquareGrid(const Bounds2& extent, double square_m)
      : nx(std::max(1, static_cast<int>(std::ceil((extent.max.x - extent.min.x) / square_m)))),
        ny(std::max(1, static_cast<int>(std::ceil((extent.max.y - extent.min.y) / square_m)))) {
    const auto on_grid = [](double v) { return std::round(v * clip::kScale) / clip::kScale; };
    for (int i = 0; i <= nx; ++i)
      xs.push_back(on_grid(i == nx ? extent.max.x : extent.min.x + i * square_m));
    for (int i = 0; i <= ny; ++i)
      ys.push_back(on_grid(i == ny ? extent.max.y : extent.min.y + i * square_m));
  }
  Bounds2 square(int ix, int iy) const {
    Bounds2 q;
    q.min = {xs[ix], ys[iy]};
    q.max = {xs[ix + 1], ys[iy + 1]};
    return q;
  }
  // The squares [x0, x1] x [y0, y1] that `b` reaches into (empty: none).
  struct Range {
    int x0 = 0, x1 = -1, y0 = 0, y1 = -1;
    bool empty() const { return x1 < x0 || y1 < y0; }
  };
  Range range(const Bounds2& b) const {
    if (b.empty() || b.max.x < xs.front() || b.min.x > xs.back() || b.max.y < ys.front() ||
        b.min.y > ys.back())
      return {};
    const auto first = [](const std::vector<double>& v, double at) {
      return std::clamp(int(std::upper_bound(v.begin(), v.end(), at) - v.begin()) - 1, 0,
                        int(v.size()) - 2);
    };
    const auto last = [](const std::vector<double>& v, double at) {
      return std::clamp(int(std::lower_bound(v.begin(), v.end(), at) - v.begin()) - 1, 0,
                        int(v.size()) - 2);
    };
    return {first(xs, b.min.x), last(xs, b.max.x), first(ys, b.min.y), last(ys, b.max.y)};
  }
};

// The streets of the network in runs of at most kRunSegments segments, each overlapping the
// next by one (so every joint is inside a run and buffered round, as along the whole street),
// with their reach: the run's bounds grown by its buffer (a pavement each side) and a metre.
struct StreetRuns {
  std::vector<std::vector<glm::dvec2>> lines;
  std::vector<double> half_width;
  std::vector<Bounds2> reach;
};
bool in_network(const Street& street, bool major_only);
double half_width_of(const Street& street);
// The runs of the streets `which` (in order).
StreetRuns street_runs(const std::vector<const Street*>& which, bool major_only);

// The water of one square: a whole area that lies in it, or its piece of one cut to the
// squares it spans.
struct SquareWater {
  std::size_t square = 0;  // in the band, row by row
  const Polygon* whole = nullptr;
  Polygon piece;
  const Polygon& polygon() const { return whole != nullptr ? *whole : piece; }
};

// The cells are computed band by band, a band being rows [y0, y1) of squares: what reaches
// into each band (indices into the inputs, in their order; the water by square), so that a
// band holds its own share (its pieces, its buildings' grown footprints) and the blocks still
// open across its top border, not the whole extent's.
struct Band {
  int y0 = 0, y1 = 0;
  std::vector<const Street*> streets;
  std::vector<BlockCellBuilding> buildings;
  std::vector<SquareWater> water;  // in the areas' order
};

// The rows of squares a street's runs reach (every run's reach lies inside the street's
// bounds grown as much); empty: none, or not of the network.
SquareGrid::Range street_rows(const SquareGrid& grid, const Street& street);
// The rows whose squares (borders included) hold a building's centroid, those where a piece
// may; {1, 0}: none (a landmark, no parts).
std::pair<int, int> building_rows(const SquareGrid& grid, const Building& b);
// A water area into the squares of rows [y0, y1) it reaches, through `to_square(x, y, whole,
// piece)`: whole where it lies in one square, else cut to the squares it spans (the cut takes
// the same steps whatever the rows).
template <typename ToSquare>
void water_to_squares(const SquareGrid& grid, const Area& a, int y0, int y1, ToSquare&& to_square) {
  const auto r = grid.range(ring_bounds(a.polygon.outer));
  if (r.empty() || r.y1 < y0 || r.y0 >= y1) return;
  if (r.x0 == r.x1 && r.y0 == r.y1) {
    to_square(r.x0, r.y0, &a.polygon, Polygon{});
    return;
  }
  const std::vector<double> sx(grid.xs.begin() + r.x0, grid.xs.begin() + r.x1 + 2);
  const std::vector<double> sy(grid.ys.begin() + r.y0, grid.ys.begin() + r.y1 + 2);
  std::function<bool(int, int)> wanted;
  if (y0 > r.y0 || y1 <= r.y1) wanted = [&](int, int j) { return r.y0 + j >= y0 && r.y0 + j < y1; };
  for (CellPiece& piece : cut_to_cells(a.polygon, sx, sy, wanted))
    to_square(r.x0 + piece.i, r.y0 + piece.j, nullptr, std::move(piece.polygon));
}

// The whole inputs into bands of rows_per_band rows, each input's key its index.
std::vector<Band> bands_of(const SquareGrid& grid, int rows_per_band,
                           const std::vector<Street>& streets, const std::vector<Area>& areas,
                           const std::vector<Building>& buildings);

// The blocks' pieces in a band's squares (row by row, (y - y0) * nx + x): each square less
// the streets and the water that reach into it. A block across squares comes out as pieces
// (joined again by their border runs); within a square the pieces are what one global
// difference gives.
std::vector<std::vector<Polygon>> square_pieces(const SquareGrid& grid, const Band& band,
                                                const StreetRuns& runs, int threads);

}  // namespace berann::bake::block_pieces
