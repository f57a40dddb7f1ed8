#include <berann/view/zone_cells.hpp>

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include <glm/vec2.hpp>

namespace berann {
namespace {

struct RoofTriangle {
  glm::dvec2 a, b, c;
  std::uint32_t cell = 0;
};

double cross(glm::dvec2 o, glm::dvec2 p, glm::dvec2 q) {
  return (p.x - o.x) * (q.y - o.y) - (p.y - o.y) * (q.x - o.x);
}

bool inside(const RoofTriangle& t, glm::dvec2 p) {
  const double d1 = cross(t.a, t.b, p), d2 = cross(t.b, t.c, p), d3 = cross(t.c, t.a, p);
  const bool neg = d1 < 0.0 || d2 < 0.0 || d3<0.0, pos = d1> 0.0 || d2 > 0.0 || d3 > 0.0;
  return !(neg && pos);
}

bool overridable(const SceneFeature& f) {
  return f.feature_class == FeatureClass::building && !f.landmark;
}

}  // namespace

// Roof triangles of one LoA's cells in a uniform grid over the scene, queried by point.
class ZoneRoofGrid {
 public:
  ZoneRoofGrid(const Aabb& bounds, double cell_m) : min_(bounds.min), cell_(cell_m) {
    // Cells per axis, clamped before the conversion (empty or unbounded scenes: one cell).
    auto cells = [cell_m](double extent) {
      const double n = std::ceil(extent / cell_m);
      return std::isfinite(n) ? int(std::clamp(n, 1.0, 4096.0)) : 1;
    };
    if (!std::isfinite(min_.x) || !std::isfinite(min_.y)) min_ = glm::dvec3(0.0);
    nx_ = cells(bounds.max.x - bounds.min.x);
    ny_ = cells(bounds.max.y - bounds.min.y);
  }
  void add(const RoofTriangle& t) {
    const auto index = static_cast<std::uint32_t>(triangles_.size());
    triangles_.push_back(t);
    const glm::dvec2 lo = glm::min(glm::min(t.a, t.b), t.c), hi = glm::max(glm::max(t.a, t.b), t.c);
    const glm::ivec2 c0 = cell(lo), c1 = cell(hi);
    for (int y = c0.y; y <= c1.y; ++y)
      for (int x = c0.x; x <= c1.x; ++x) buckets_[std::size_t(y) * nx_ + x].push_back(index);
  }
  std::uint32_t find(glm::dvec2 p) const {
    const glm::ivec2 c = cell(p);
    const auto bucket = buckets_.find(std::size_t(c.y) * nx_ + c.x);
    if (bucket == buckets_.end()) return 0;
    for (const std::uint32_t i : bucket->second)
      if (inside(triangles_[i], p)) return triangles_[i].cell;
    return 0;
  }

 private:
  glm::ivec2 cell(glm::dvec2 p) const {
    auto index = [this](double v, double lo, int n) {
      const double i = std::floor((v - lo) / cell_);
      return std::isfinite(i) ? int(std::clamp(i, 0.0, double(n - 1))) : 0;
    };
    return {index(p.x, min_.x, nx_), index(p.y, min_.y, ny_)};
  }
  glm::dvec3 min_;
  double cell_;
  int nx_ = 1, ny_ = 1;
  std::vector<RoofTriangle> triangles_;
  // Only the cells under roofs that arrived: the grid spans the scene, the tiles the view.
  std::unordered_map<std::size_t, std::vector<std::uint32_t>> buckets_;
};

ZoneCells::ZoneCells() = default;
ZoneCells::~ZoneCells() = default;
ZoneCells::ZoneCells(ZoneCells&&) noexcept = default;
ZoneCells& ZoneCells::operator=(ZoneCells&&) noexcept = default;

void ZoneCells::reset(const Scene& scene, int loa_count) {
  const std::size_t n = scene.features.size();
  buildings_.clear();
  cells_.clear();
  coarser_ = std::size_t(std::max(loa_count - 1, 0));
  slot_of_.clear();
  cells_of_.clear();
  tile_ids_.assign(scene.tiles.size(), {});
  tile_added_.assign(scene.tiles.size(), 0);
  flags_.assign(n, 0);
  grids_.clear();
  for (int l = 1; l < loa_count; ++l) grids_.emplace_back(scene.bounds_enu, 64.0);
  uncovered_ = 0;
}

void ZoneCells::cover(const Scene& scene, const Building& b) {
  const std::uint32_t id = b.id;
  const glm::dvec2 p(scene.features[id].centroid_enu);
  bool covered = true;
  for (std::size_t l = 0; l < grids_.size(); ++l) {
    std::uint32_t& cell = cells_of_[b.slot * coarser_ + l];
    if (cell == 0) cell = grids_[l].find(p);
    covered = covered && cell != 0;
  }
  const bool shown = !covered;
  if (has(id, kAlwaysShown) != shown) uncovered_ += shown ? 1 : std::size_t(-1);
  set(id, kAlwaysShown, shown);
}

void ZoneCells::add_tile(const Scene& scene, std::size_t tile, int loa, const Mesh& mesh) {
  const std::size_t n = scene.features.size();
  if (loa < 0 || tile >= tile_added_.size() || tile_added_[tile] != 0) return;
  tile_added_[tile] = 1;
  std::vector<std::uint32_t>& ids = tile_ids_[tile];
  for (const MeshVertex& v : mesh.vertices)
    if (v.feature_id < n && overridable(scene.features[v.feature_id])) ids.push_back(v.feature_id);
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  for (std::uint32_t id : ids) {
    const std::uint8_t seen = loa == 0 ? kInFirst : kIsCell;
    if (has(id, seen)) continue;
    set(id, seen, true);
    if (has(id, kInFirst) && has(id, kIsCell)) {  // in both: neither a building nor a cell
      std::erase_if(buildings_, [id](const Building& b) { return b.id == id; });
      std::erase(cells_, id);
      if (has(id, kAlwaysShown)) --uncovered_;
      set(id, kAlwaysShown, false);
    } else if (loa == 0) {
      const auto [at, added] =
          slot_of_.try_emplace(id, static_cast<std::uint32_t>(slot_of_.size()));
      if (added) cells_of_.resize(cells_of_.size() + coarser_, 0);
      buildings_.push_back({id, at->second});
      cover(scene, buildings_.back());
    } else {
      cells_.push_back(id);
    }
  }
  if (loa == 0 || std::size_t(loa) > grids_.size()) return;
  const glm::dvec2 o(mesh.origin_enu);
  glm::dvec2 lo(INFINITY), hi(-INFINITY);
  for (std::size_t i = 0; i + 2 < mesh.indices.size(); i += 3) {
    const MeshVertex& a = mesh.vertices[mesh.indices[i]];
    if (a.normal.z < 0.7f || a.feature_id >= n || !overridable(scene.features[a.feature_id]))
      continue;
    const MeshVertex& b = mesh.vertices[mesh.indices[i + 1]];
    const MeshVertex& c = mesh.vertices[mesh.indices[i + 2]];
    const RoofTriangle t{o + glm::dvec2(a.position), o + glm::dvec2(b.position),
                         o + glm::dvec2(c.position), a.feature_id};
    grids_[std::size_t(loa - 1)].add(t);
    lo = glm::min(lo, glm::min(glm::min(t.a, t.b), t.c));
    hi = glm::max(hi, glm::max(glm::max(t.a, t.b), t.c));
  }
  // The buildings under the new roofs (those known so far; later ones look up on arrival).
  for (const Building& b : buildings_) {
    const glm::dvec2 p(scene.features[b.id].centroid_enu);
    if (p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y) cover(scene, b);
  }
}

void ZoneCells::build(const Scene& scene, std::span<const int> tile_loa, int loa_count) {
  reset(scene, loa_count);
  for (std::size_t t = 0; t < scene.tiles.size() && t < tile_loa.size(); ++t)
    if (scene.tiles[t].loaded && tile_loa[t] < loa_count)
      add_tile(scene, t, tile_loa[t], scene.tiles[t].mesh);
}

std::uint32_t ZoneCells::cell_of(int loa, std::uint32_t id) const {
  const auto slot = slot_of_.find(id);
  if (loa < 1 || std::size_t(loa) > coarser_ || slot == slot_of_.end()) return 0;
  return cells_of_[slot->second * coarser_ + std::size_t(loa - 1)];
}

void ZoneCells::apply(std::span<const FeatureAppearance> app, float threshold,
                      std::span<FeatureStyle> styles, std::span<std::uint8_t> forced) const {
  auto relevant = [&](std::uint32_t id) {
    return id < app.size() && app[id].relevance >= threshold;
  };
  for (std::uint32_t c : cells_) set(c, kOpen, relevant(c));
  for (const Building& b : buildings_)
    if (relevant(b.id))
      for (const std::uint32_t cell : cells_of(b))
        if (cell != 0) set(cell, kOpen, true);
  for (std::uint32_t c : cells_)
    if (c < styles.size())
      styles[c].zone = has(c, kOpen) ? ZoneOverride::hidden : ZoneOverride::none;
  for (const Building& b : buildings_) {
    bool shown = has(b.id, kAlwaysShown);
    for (const std::uint32_t cell : cells_of(b)) shown = shown || (cell != 0 && has(cell, kOpen));
    if (b.id < styles.size()) styles[b.id].zone = shown ? ZoneOverride::shown : ZoneOverride::none;
  }
  for (std::size_t t = 0; t < tile_ids_.size() && t < forced.size(); ++t) {
    forced[t] = 0;
    for (std::uint32_t id : tile_ids_[t])
      if (id < styles.size() && styles[id].zone != ZoneOverride::none) {
        forced[t] = 1;
        break;
      }
  }
}

}  // namespace berann
