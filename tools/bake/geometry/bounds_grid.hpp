// Boxes found by point: a grid of square cells, each listing the boxes that reach it in index
// order. A box over more than max_cells cells a side is listed apart and tried for every
// point, so one huge box cannot fill the grid. Empty boxes are never found.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "bake/geometry/polygon_math.hpp"

namespace berann::bake {

class BoundsGrid {
 public:
  BoundsGrid(const std::vector<Bounds2>& boxes, double cell_m, std::int64_t max_cells = 64)
      : cell_(cell_m) {
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      const Bounds2& b = boxes[i];
      if (b.empty()) continue;
      const std::int64_t x0 = cell(b.min.x), x1 = cell(b.max.x);
      const std::int64_t y0 = cell(b.min.y), y1 = cell(b.max.y);
      if (x1 - x0 >= max_cells || y1 - y0 >= max_cells) {
        large_.push_back(i);
        continue;
      }
      for (std::int64_t y = y0; y <= y1; ++y)
        for (std::int64_t x = x0; x <= x1; ++x) cells_[key(x, y)].push_back(i);
    }
  }

  // visit(i) for each box that may hold `p` (its cell's and the large ones), in index order,
  // until visit returns true.
  template <typename Visit>
  void visit(const glm::dvec2& p, Visit&& visit) const {
    static const std::vector<std::size_t> kNone;
    const auto it = cells_.find(key(cell(p.x), cell(p.y)));
    const std::vector<std::size_t>& near = it == cells_.end() ? kNone : it->second;
    for (std::size_t a = 0, b = 0; a < near.size() || b < large_.size();) {
      const bool from_near = b == large_.size() || (a < near.size() && near[a] < large_[b]);
      if (visit(from_near ? near[a++] : large_[b++])) return;
    }
  }

 private:
  std::int64_t cell(double v) const { return static_cast<std::int64_t>(std::floor(v / cell_)); }
  static std::uint64_t key(std::int64_t x, std::int64_t y) {
    return (static_cast<std::uint64_t>(x) << 32) ^ static_cast<std::uint32_t>(y);
  }
  double cell_;
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> cells_;
  std::vector<std::size_t> large_;  // in index order
};

}  // namespace berann::bake
