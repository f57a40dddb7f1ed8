#include "bake/loa/block_cells.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include <clipper.hpp>

#include "bake/geometry/clipper_paths.hpp"
#include "bake/geometry/corridor.hpp"
#include "bake/geometry/polygon_math.hpp"
#include "bake/osm/osm_tags.hpp"
#include "bake/parallel.hpp"

namespace berann::bake {

namespace {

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
                 std::array<std::vector<BorderRun>, 4>& runs) {
  constexpr double kOn = 0.5 / clip::kScale;
  for (std::size_t i = 0, n = ring.size(); i < n; ++i) {
    const glm::dvec2 a = ring[i], b = ring[(i + 1) % n];
    const double side_x[2] = {square.min.x, square.max.x};
    const double side_y[2] = {square.min.y, square.max.y};
    for (int k = 0; k < 2; ++k) {
      if (std::abs(a.x - side_x[k]) < kOn && std::abs(b.x - side_x[k]) < kOn && a.y != b.y)
        runs[k].push_back({std::min(a.y, b.y), std::max(a.y, b.y), piece});
      if (std::abs(a.y - side_y[k]) < kOn && std::abs(b.y - side_y[k]) < kOn && a.x != b.x)
        runs[2 + k].push_back({std::min(a.x, b.x), std::max(a.x, b.x), piece});
    }
  }
}

// Joins the pieces whose runs on the two sides of one border overlap by more than a unit.
void join_across(std::vector<BorderRun> a, std::vector<BorderRun> b, Groups& groups) {
  const auto by_lo = [](const BorderRun& l, const BorderRun& r) { return l.lo < r.lo; };
  std::sort(a.begin(), a.end(), by_lo);
  std::sort(b.begin(), b.end(), by_lo);
  constexpr double kOverlap = 1.0 / clip::kScale;
  std::size_t j0 = 0;
  for (const BorderRun& r : a) {
    while (j0 < b.size() && b[j0].hi <= r.lo + kOverlap) ++j0;
    for (std::size_t j = j0; j < b.size() && b[j].lo < r.hi - kOverlap; ++j) {
      if (std::min(r.hi, b[j].hi) - std::max(r.lo, b[j].lo) > kOverlap)
        groups.join(r.piece, b[j].piece);
    }
  }
}

constexpr double kSeamM = 0.01;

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
StreetRuns street_runs(const std::vector<Street>& streets, bool major_only) {
  constexpr std::size_t kRunSegments = 16;
  StreetRuns runs;
  for (const Street& street : streets) {
    if (street.tunnel || street.street_class == StreetClass::rail ||
        street.street_class == StreetClass::path)
      continue;
    if (major_only && !osm::is_major_street(street.street_class)) continue;
    const auto& line = street.centerline;
    for (std::size_t a = 0; a + 1 < line.size(); a += kRunSegments) {
      const std::size_t b = std::min(line.size() - 1, a + kRunSegments + 1);
      runs.lines.emplace_back(line.begin() + std::ptrdiff_t(a),
                              line.begin() + std::ptrdiff_t(b) + 1);
      runs.half_width.push_back(0.5 * street.width_m + 1.5);
      Bounds2 bounds = ring_bounds(runs.lines.back());
      bounds.min -= glm::dvec2(runs.half_width.back() + 1.0);
      bounds.max += glm::dvec2(runs.half_width.back() + 1.0);
      runs.reach.push_back(bounds);
      if (b == line.size() - 1) break;
    }
  }
  return runs;
}

// The blocks' pieces, square by square: each square less the streets and the water that reach
// into it. A block across squares comes out as pieces (joined again by join_pieces); within a
// square the pieces are what one global difference gives.
std::vector<std::vector<Polygon>> square_pieces(const SquareGrid& grid, const StreetRuns& runs,
                                                const std::vector<Area>& areas, int threads) {
  const int nx = grid.nx, ny = grid.ny;
  std::vector<std::vector<std::size_t>> lines_of(std::size_t(nx) * ny);
  for (std::size_t i = 0; i < runs.lines.size(); ++i) {
    const auto r = grid.range(runs.reach[i]);
    for (int y = r.y0; y <= r.y1; ++y)
      for (int x = r.x0; x <= r.x1; ++x) lines_of[std::size_t(y) * nx + x].push_back(i);
  }
  // The water by square: whole where it lies in one, else cut to the squares it spans (the
  // sea: each vertex clipped a few times, not once per square).
  std::vector<std::vector<Polygon>> water_of(lines_of.size());
  for (const Area& a : areas) {
    if (a.feature_class != FeatureClass::water) continue;
    const auto r = grid.range(ring_bounds(a.polygon.outer));
    if (r.empty()) continue;
    if (r.x0 == r.x1 && r.y0 == r.y1) {
      water_of[std::size_t(r.y0) * nx + r.x0].push_back(a.polygon);
      continue;
    }
    const std::vector<double> sx(grid.xs.begin() + r.x0, grid.xs.begin() + r.x1 + 2);
    const std::vector<double> sy(grid.ys.begin() + r.y0, grid.ys.begin() + r.y1 + 2);
    for (CellPiece& piece : cut_to_cells(a.polygon, sx, sy))
      water_of[std::size_t(r.y0 + piece.j) * nx + r.x0 + piece.i].push_back(
          std::move(piece.polygon));
  }
  std::vector<std::vector<Polygon>> pieces_of(lines_of.size());
  parallel_for(pieces_of.size(), threads, [&](std::size_t t) {
    const Bounds2 q = grid.square(static_cast<int>(t % nx), static_cast<int>(t / nx));
    // The streets cut to the square grown by their buffer and a metre, then buffered: within
    // the square the same as the whole street buffered, at the cost of its part here.
    std::vector<std::vector<glm::dvec2>> lines;
    std::vector<double> widths;
    for (const std::size_t i : lines_of[t]) {
      const double reach = runs.half_width[i] + 1.0;
      const Corridor near(Bounds2{q.min - glm::dvec2(reach), q.max + glm::dvec2(reach)});
      for (auto& piece : near.clip_line(runs.lines[i])) {
        lines.push_back(std::move(piece));
        widths.push_back(runs.half_width[i]);
      }
    }
    const ClipperLib::Paths united = clip::buffer_lines(lines, widths);
    const Ring rect{q.min, {q.max.x, q.min.y}, q.max, {q.min.x, q.max.y}};
    ClipperLib::Clipper c;
    c.AddPath(clip::to_path(rect), ClipperLib::ptSubject, true);
    c.AddPaths(united, ClipperLib::ptClip, true);
    for (const Polygon& w : water_of[t]) c.AddPaths(clip::to_paths(w), ClipperLib::ptClip, true);
    ClipperLib::PolyTree tree;
    c.Execute(ClipperLib::ctDifference, tree, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
    pieces_of[t] = clip::to_polygons(tree);
  });
  return pieces_of;
}

// The pieces in one list, and the blocks they make: pieces whose outlines meet along a
// square's border in one group, its first piece the root.
struct Blocks {
  std::vector<Polygon> pieces;
  Groups groups;
};
Blocks join_pieces(const SquareGrid& grid, std::vector<std::vector<Polygon>> pieces_of) {
  const int nx = grid.nx, ny = grid.ny;
  Blocks blocks;
  std::vector<std::array<std::vector<BorderRun>, 4>> runs(pieces_of.size());
  for (std::size_t t = 0; t < pieces_of.size(); ++t) {
    const Bounds2 q = grid.square(static_cast<int>(t % nx), static_cast<int>(t / nx));
    for (Polygon& p : pieces_of[t]) {
      border_runs(p.outer, q, blocks.pieces.size(), runs[t]);
      blocks.pieces.push_back(std::move(p));
    }
  }
  pieces_of.clear();
  blocks.groups.parent.resize(blocks.pieces.size());
  for (std::size_t i = 0; i < blocks.pieces.size(); ++i) blocks.groups.parent[i] = i;
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      const std::size_t t = std::size_t(y) * nx + x;
      if (x + 1 < nx) join_across(runs[t][1], runs[t + 1][0], blocks.groups);  // east | west
      if (y + 1 < ny)
        join_across(runs[t][3], runs[t + std::size_t(nx)][2], blocks.groups);  // north | south
    }
  return blocks;
}

// The extent the squares cover: the (non-landmark) buildings', with a margin.
Bounds2 building_extent(const std::vector<Building>& buildings) {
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

// Each building's footprint grown by kCellReachM (none for landmarks), what its cell may
// cover: the same at every LoA, so computed once for all of them.
std::vector<ClipperLib::Paths> grown_footprints(const std::vector<Building>& buildings,
                                                int threads) {
  std::vector<ClipperLib::Paths> grown(buildings.size());
  parallel_for(buildings.size(), threads, [&](std::size_t k) {
    const Building& b = buildings[k];
    if (b.landmark || b.parts.empty()) return;
    // Mitred, not rounded: a cell is a symbol of its block, and round corners cost it more
    // vertices than the buildings it stands for.
    ClipperLib::ClipperOffset grow(2.0);
    for (const auto& part : b.parts)
      grow.AddPath(clip::to_path(part.footprint.outer), ClipperLib::jtMiter,
                   ClipperLib::etClosedPolygon);
    grow.Execute(grown[k], kCellReachM * clip::kScale);
  });
  return grown;
}

// Each building's piece: the first (in piece order) that holds its centroid; SIZE_MAX: none.
std::vector<std::size_t> piece_of_buildings(const Blocks& blocks, const Bounds2& extent,
                                            const std::vector<Building>& buildings, int threads) {
  const std::vector<Polygon>& pieces = blocks.pieces;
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
  std::vector<std::size_t> piece(buildings.size(), SIZE_MAX);
  parallel_for(buildings.size(), threads, [&](std::size_t k) {
    const Building& b = buildings[k];
    if (b.landmark || b.parts.empty()) return;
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

// The cells: each block that holds buildings, limited to their grown footprints, at their
// footprint-area-weighted height.
std::vector<BlockCell> limit_cells(Blocks& blocks, const std::vector<std::size_t>& piece_of,
                                   const std::vector<Building>& buildings,
                                   const std::vector<ClipperLib::Paths>& grown, int threads) {
  const std::size_t n = blocks.pieces.size();
  std::vector<double> weighted_height(n, 0.0), weight(n, 0.0);
  std::vector<std::vector<std::size_t>> held(n);  // the buildings of each block (its root)
  for (std::size_t k = 0; k < buildings.size(); ++k) {
    if (piece_of[k] == SIZE_MAX) continue;
    const std::size_t g = blocks.groups.find(piece_of[k]);
    double area = 0.0, height = 0.0;  // the building's own sums first, then the block's
    for (const auto& part : buildings[k].parts) {
      const double a = polygon_area(part.footprint);
      area += a;
      height += a * part.height_m;
    }
    weight[g] += area;
    weighted_height[g] += height;
    held[g].push_back(k);
  }
  std::vector<std::vector<std::size_t>> members(n);  // by a block's first piece
  std::vector<std::size_t> roots;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t g = blocks.groups.find(i);
    members[g].push_back(i);
    if (g == i && !held[i].empty() && weight[i] > 0.0) roots.push_back(i);
  }
  std::vector<std::vector<Polygon>> limited_of(roots.size());
  parallel_for(roots.size(), threads, [&](std::size_t r) {
    const std::size_t i = roots[r];
    ClipperLib::Clipper limit;
    if (members[i].size() == 1) {
      limit.AddPaths(clip::to_paths(blocks.pieces[i]), ClipperLib::ptSubject, true);
    } else {
      // The block's pieces together. Their cuts along a border may sit a unit apart (each
      // square rounds the crossing street's edge from its own ends): grown by kSeamM and
      // shrunk back, the seam closes and the outline is where it was.
      ClipperLib::ClipperOffset grow(1e6);
      for (const std::size_t k : members[i])
        grow.AddPaths(clip::to_paths(blocks.pieces[k]), ClipperLib::jtMiter,
                      ClipperLib::etClosedPolygon);
      ClipperLib::Paths grown_seams, whole;
      grow.Execute(grown_seams, kSeamM * clip::kScale);
      ClipperLib::ClipperOffset shrink(1e6);
      shrink.AddPaths(grown_seams, ClipperLib::jtMiter, ClipperLib::etClosedPolygon);
      shrink.Execute(whole, -kSeamM * clip::kScale);
      limit.AddPaths(whole, ClipperLib::ptSubject, true);
    }
    for (const std::size_t k : held[i]) limit.AddPaths(grown[k], ClipperLib::ptClip, true);
    ClipperLib::Paths limited;
    limit.Execute(ClipperLib::ctIntersection, limited, ClipperLib::pftNonZero,
                  ClipperLib::pftNonZero);
    ClipperLib::CleanPolygons(limited, kCellCleanM * clip::kScale);  // near-collinear points
    ClipperLib::Clipper tidy;
    tidy.AddPaths(limited, ClipperLib::ptSubject, true);
    ClipperLib::PolyTree tree_limited;
    tidy.Execute(ClipperLib::ctUnion, tree_limited, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
    limited_of[r] = clip::to_polygons(tree_limited);
  });
  std::vector<BlockCell> cells;
  for (std::size_t r = 0; r < roots.size(); ++r) {
    const std::size_t i = roots[r];
    for (Polygon& p : limited_of[r])
      cells.push_back({std::move(p), weighted_height[i] / weight[i], held[i].size()});
  }
  return cells;
}

// One LoA's cells from the buildings' grown footprints.
std::vector<BlockCell> cells_of_level(const std::vector<Street>& streets,
                                      const std::vector<Building>& buildings,
                                      const std::vector<Area>& areas, bool major_only,
                                      const std::vector<ClipperLib::Paths>& grown, int threads,
                                      double square_m) {
  const Bounds2 extent = building_extent(buildings);
  if (extent.empty()) return {};
  const SquareGrid grid(extent, square_m);
  Blocks blocks =
      join_pieces(grid, square_pieces(grid, street_runs(streets, major_only), areas, threads));
  const std::vector<std::size_t> piece_of = piece_of_buildings(blocks, extent, buildings, threads);
  return limit_cells(blocks, piece_of, buildings, grown, threads);
}

}  // namespace

std::vector<BlockCell> build_block_cells(const std::vector<Street>& streets,
                                         const std::vector<Building>& buildings,
                                         const std::vector<Area>& areas, bool major_only,
                                         int threads, double square_m) {
  return cells_of_level(streets, buildings, areas, major_only, grown_footprints(buildings, threads),
                        threads, square_m);
}

BlockCellSets build_block_cell_sets(const std::vector<Street>& streets,
                                    const std::vector<Building>& buildings,
                                    const std::vector<Area>& areas, int threads, double square_m) {
  const std::vector<ClipperLib::Paths> grown = grown_footprints(buildings, threads);
  return {cells_of_level(streets, buildings, areas, false, grown, threads, square_m),
          cells_of_level(streets, buildings, areas, true, grown, threads, square_m)};
}

}  // namespace berann::bake
