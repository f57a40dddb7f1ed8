#include "bake/loa/block_pieces.hpp"

#include <cmath>

#include <clipper.hpp>

#include "bake/geometry/clipper_paths.hpp"
#include "bake/osm/osm_tags.hpp"
#include "bake/parallel.hpp"

namespace berann::bake::block_pieces {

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

bool in_network(const Street& street, bool major_only) {
  if (street.tunnel || street.street_class == StreetClass::rail ||
      street.street_class == StreetClass::path)
    return false;
  return !major_only || osm::is_major_street(street.street_class);
}

double half_width_of(const Street& street) {
  return 0.5 * street.width_m + 1.5;
}

// The runs of the streets `which` (in order).
StreetRuns street_runs(const std::vector<const Street*>& which, bool major_only) {
  constexpr std::size_t kRunSegments = 16;
  StreetRuns runs;
  for (const Street* s : which) {
    const Street& street = *s;
    if (!in_network(street, major_only)) continue;
    const auto& line = street.centerline;
    for (std::size_t a = 0; a + 1 < line.size(); a += kRunSegments) {
      const std::size_t b = std::min(line.size() - 1, a + kRunSegments + 1);
      runs.lines.emplace_back(line.begin() + std::ptrdiff_t(a),
                              line.begin() + std::ptrdiff_t(b) + 1);
      runs.half_width.push_back(half_width_of(street));
      Bounds2 bounds = ring_bounds(runs.lines.back());
      bounds.min -= glm::dvec2(runs.half_width.back() + 1.0);
      bounds.max += glm::dvec2(runs.half_width.back() + 1.0);
      runs.reach.push_back(bounds);
      if (b == line.size() - 1) break;
    }
  }
  return runs;
}

// The rows of squares a street's runs reach (every run's reach lies inside the street's
// bounds grown as much); empty: none, or not of the network.
SquareGrid::Range street_rows(const SquareGrid& grid, const Street& street) {
  if (!in_network(street, false)) return {};
  Bounds2 reach = ring_bounds(street.centerline);
  reach.min -= glm::dvec2(half_width_of(street) + 1.0);
  reach.max += glm::dvec2(half_width_of(street) + 1.0);
  return grid.range(reach);
}

// The rows whose squares (borders included) hold a building's centroid, those where a piece
// may; {1, 0}: none (a landmark, no parts).
std::pair<int, int> building_rows(const SquareGrid& grid, const Building& b) {
  if (b.landmark || b.parts.empty()) return {1, 0};
  const double y = polygon_centroid(b.parts.front().footprint).y;
  const auto row = [&](auto bound) {
    return std::clamp(int(bound(grid.ys.begin(), grid.ys.end(), y) - grid.ys.begin()) - 1, 0,
                      grid.ny - 1);
  };
  return {row([](auto f, auto l, double v) { return std::lower_bound(f, l, v); }),
          row([](auto f, auto l, double v) { return std::upper_bound(f, l, v); })};
}

// The whole inputs into bands of rows_per_band rows, each input's key its index.
std::vector<Band> bands_of(const SquareGrid& grid, int rows_per_band,
                           const std::vector<Street>& streets, const std::vector<Area>& areas,
                           const std::vector<Building>& buildings) {
  const int per = std::clamp(rows_per_band, 1, grid.ny);
  std::vector<Band> bands(std::size_t((grid.ny + per - 1) / per));
  for (std::size_t k = 0; k < bands.size(); ++k) {
    bands[k].y0 = int(k) * per;
    bands[k].y1 = std::min(grid.ny, bands[k].y0 + per);
  }
  for (const Street& street : streets)
    if (const auto r = street_rows(grid, street); !r.empty())
      for (int b = r.y0 / per; b <= r.y1 / per; ++b)
        bands[std::size_t(b)].streets.push_back(&street);
  // The water by square: cut once for every band and level (the sea: each vertex clipped a
  // few times, not once per square).
  for (const Area& a : areas) {
    if (a.feature_class != FeatureClass::water) continue;
    water_to_squares(grid, a, 0, grid.ny, [&](int x, int y, const Polygon* whole, Polygon piece) {
      Band& band = bands[std::size_t(y / per)];
      const std::size_t square = std::size_t(y - band.y0) * std::size_t(grid.nx) + x;
      band.water.push_back({square, whole, std::move(piece)});
    });
  }
  for (std::size_t i = 0; i < buildings.size(); ++i) {
    const auto [lo, hi] = building_rows(grid, buildings[i]);
    for (int b = lo / per; lo <= hi && b <= hi / per; ++b)
      bands[std::size_t(b)].buildings.push_back({Ordinal{i}, &buildings[i]});
  }
  return bands;
}

// The blocks' pieces in a band's squares (row by row, (y - y0) * nx + x): each square less
// the streets and the water that reach into it. A block across squares comes out as pieces
// (joined again by their border runs); within a square the pieces are what one global
// difference gives.
std::vector<std::vector<Polygon>> square_pieces(const SquareGrid& grid, const Band& band,
                                                const StreetRuns& runs, int threads) {
  const int nx = grid.nx, y0 = band.y0, y1 = band.y1;
  const std::size_t squares = std::size_t(nx) * std::size_t(y1 - y0);
  const auto at = [&](int x, int y) { return std::size_t(y - y0) * std::size_t(nx) + x; };
  std::vector<std::vector<std::size_t>> lines_of(squares);
  for (std::size_t i = 0; i < runs.lines.size(); ++i) {
    const auto r = grid.range(runs.reach[i]);
    for (int y = std::max(r.y0, y0); y <= std::min(r.y1, y1 - 1); ++y)
      for (int x = r.x0; x <= r.x1; ++x) lines_of[at(x, y)].push_back(i);
  }
  std::vector<std::vector<const Polygon*>> water_of(squares);
  for (const SquareWater& w : band.water) water_of[w.square].push_back(&w.polygon());
  std::vector<std::vector<Polygon>> pieces_of(squares);
  parallel_for(squares, threads, [&](std::size_t t) {
    const Bounds2 q = grid.square(static_cast<int>(t % nx), y0 + static_cast<int>(t / nx));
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
    for (const Polygon* w : water_of[t]) c.AddPaths(clip::to_paths(*w), ClipperLib::ptClip, true);
    ClipperLib::PolyTree tree;
    c.Execute(ClipperLib::ctDifference, tree, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
    pieces_of[t] = clip::to_polygons(tree);
  });
  return pieces_of;
}

}  // namespace berann::bake::block_pieces
