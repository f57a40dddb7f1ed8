// A uniform grid of item ids over an ENU rectangle, for the relevance model (route segments,
// occluding features): built once from item boxes, each item listed in every cell its box
// overlaps (compressed rows: one offset per cell, one id array), queried by box. A query
// visits the cells the box overlaps, so an item can come back more than once. Not a general
// spatial index: no updates, no nearest-neighbour search.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec2.hpp>

namespace berann::relevance {

struct Box {
  glm::dvec2 lo{0.0};
  glm::dvec2 hi{0.0};
  static Box around(glm::dvec2 c, double r) { return {c - glm::dvec2(r), c + glm::dvec2(r)}; }
  bool finite() const {
    return std::isfinite(lo.x) && std::isfinite(lo.y) && std::isfinite(hi.x) && std::isfinite(hi.y);
  }
};

class UniformGrid {
 public:
  // Covers the union of the finite boxes with cells of cell_m, grown so that there are at
  // most max_cells. Boxes that are not finite are left out; a union too large for a double
  // gives an empty grid (callers keep their coordinates within 10,000 km).
  void build(std::span<const Box> items, double cell_m, std::size_t max_cells = 1u << 20) {
    start_.clear();
    ids_.clear();
    nx_ = ny_ = 0;
    Box extent{glm::dvec2(HUGE_VAL), glm::dvec2(-HUGE_VAL)};
    for (const Box& b : items) {
      if (!b.finite()) continue;
      extent.lo = glm::min(extent.lo, b.lo);
      extent.hi = glm::max(extent.hi, b.hi);
    }
    const glm::dvec2 size = extent.hi - extent.lo;
    if (!(size.x >= 0.0 && size.y >= 0.0 && size.x + size.y < HUGE_VAL)) return;  // nothing
    double cell = std::max(cell_m, 1e-3);
    while ((size.x / cell + 1.0) * (size.y / cell + 1.0) > static_cast<double>(max_cells))
      cell *= 2.0;
    origin_ = extent.lo;
    inv_cell_ = 1.0 / cell;
    nx_ = static_cast<int>(size.x * inv_cell_) + 1;
    ny_ = static_cast<int>(size.y * inv_cell_) + 1;
    start_.assign(static_cast<std::size_t>(nx_) * ny_ + 1, 0);
    for (int pass = 0; pass < 2; ++pass) {
      for (std::size_t i = 0; i < items.size(); ++i) {
        int x0, x1, y0, y1;
        if (!items[i].finite() || !cells(items[i], x0, x1, y0, y1)) continue;
        for (int y = y0; y <= y1; ++y) {
          for (int x = x0; x <= x1; ++x) {
            const std::size_t c = static_cast<std::size_t>(y) * nx_ + x;
            if (pass == 0) {
              ++start_[c + 1];
            } else {
              ids_[fill_[c]++] = static_cast<std::uint32_t>(i);
            }
          }
        }
      }
      if (pass == 0) {
        for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
        ids_.resize(start_.back());
        fill_.assign(start_.begin(), start_.end() - 1);
      }
    }
    fill_.clear();
    fill_.shrink_to_fit();
  }

  bool empty() const { return ids_.empty(); }

  // Calls f(id) for every id listed in the cells that `query` overlaps.
  template <typename F>
  void for_each(const Box& query, F&& f) const {
    int x0, x1, y0, y1;
    if (ids_.empty() || !cells(query, x0, x1, y0, y1)) return;
    for (int y = y0; y <= y1; ++y) {
      const std::size_t row = static_cast<std::size_t>(y) * nx_;
      for (std::size_t c = row + x0; c <= row + x1; ++c) {
        for (std::uint32_t k = start_[c]; k < start_[c + 1]; ++k) f(ids_[k]);
      }
    }
  }

 private:
  // The cell range a box overlaps; false when it misses the grid (or is not a number).
  bool cells(const Box& b, int& x0, int& x1, int& y0, int& y1) const {
    const glm::dvec2 lo = (b.lo - origin_) * inv_cell_;
    const glm::dvec2 hi = (b.hi - origin_) * inv_cell_;
    if (!(hi.x >= 0.0 && hi.y >= 0.0 && lo.x < nx_ && lo.y < ny_ && lo.x <= hi.x && lo.y <= hi.y))
      return false;
    x0 = static_cast<int>(std::max(lo.x, 0.0));
    y0 = static_cast<int>(std::max(lo.y, 0.0));
    x1 = static_cast<int>(std::min(hi.x, nx_ - 1.0));
    y1 = static_cast<int>(std::min(hi.y, ny_ - 1.0));
    return true;
  }

  glm::dvec2 origin_{0.0};
  double inv_cell_ = 1.0;
  int nx_ = 0, ny_ = 0;
  std::vector<std::uint32_t> start_;  // nx * ny + 1 offsets into ids_
  std::vector<std::uint32_t> ids_;
  std::vector<std::uint32_t> fill_;  // build scratch
};

}  // namespace berann::relevance
