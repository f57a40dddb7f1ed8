#include <berann/view/zone_cells.hpp>

#include <algorithm>
#include <cmath>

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

// Roof triangles of one LoA's cells in a uniform grid over the scene, queried by point.
class RoofGrid {
 public:
  RoofGrid(const Aabb& bounds, double cell_m) : min_(bounds.min), cell_(cell_m) {
    // Cells per axis, clamped before the conversion (empty or unbounded scenes: one cell).
    auto cells = [cell_m](double extent) {
      const double n = std::ceil(extent / cell_m);
      return std::isfinite(n) ? int(std::clamp(n, 1.0, 4096.0)) : 1;
    };
    if (!std::isfinite(min_.x) || !std::isfinite(min_.y)) min_ = glm::dvec3(0.0);
    nx_ = cells(bounds.max.x - bounds.min.x);
    ny_ = cells(bounds.max.y - bounds.min.y);
    buckets_.resize(std::size_t(nx_) * ny_);
  }
  void add(const RoofTriangle& t) {
    const std::size_t index = triangles_.size();
    triangles_.push_back(t);
    const glm::dvec2 lo = glm::min(glm::min(t.a, t.b), t.c), hi = glm::max(glm::max(t.a, t.b), t.c);
    const glm::ivec2 c0 = cell(lo), c1 = cell(hi);
    for (int y = c0.y; y <= c1.y; ++y)
      for (int x = c0.x; x <= c1.x; ++x) buckets_[std::size_t(y) * nx_ + x].push_back(index);
  }
  std::uint32_t find(glm::dvec2 p) const {
    const glm::ivec2 c = cell(p);
    for (std::size_t i : buckets_[std::size_t(c.y) * nx_ + c.x])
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
  std::vector<std::vector<std::size_t>> buckets_;
};

bool overridable(const SceneFeature& f) {
  return f.feature_class == FeatureClass::building && !f.landmark;
}

}  // namespace

void ZoneCells::build(const Scene& scene, std::span<const int> tile_loa, int loa_count) {
  const std::size_t n = scene.features.size();
  buildings_.clear();
  cells_.clear();
  cell_of_.assign(std::size_t(std::max(loa_count - 1, 0)), std::vector<std::uint32_t>(n, 0));
  tile_ids_.assign(scene.tiles.size(), {});
  always_shown_.assign(n, 0);
  open_.assign(n, 0);
  uncovered_ = 0;
  std::vector<std::uint8_t> in_first(n, 0), is_cell(n, 0);
  std::vector<RoofGrid> grids;
  for (int l = 1; l < loa_count; ++l) grids.emplace_back(scene.bounds_enu, 64.0);
  for (std::size_t t = 0; t < scene.tiles.size() && t < tile_loa.size(); ++t) {
    const int loa = tile_loa[t];
    const SceneTile& tile = scene.tiles[t];
    if (loa < 0 || !tile.loaded) continue;
    std::vector<std::uint32_t>& ids = tile_ids_[t];
    for (const MeshVertex& v : tile.mesh.vertices)
      if (v.feature_id < n && overridable(scene.features[v.feature_id]))
        ids.push_back(v.feature_id);
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    for (std::uint32_t id : ids) (loa == 0 ? in_first : is_cell)[id] = 1;
    if (loa == 0 || loa >= loa_count) continue;
    const Mesh& m = tile.mesh;
    const glm::dvec2 o(m.origin_enu);
    for (std::size_t i = 0; i + 2 < m.indices.size(); i += 3) {
      const MeshVertex& a = m.vertices[m.indices[i]];
      if (a.normal.z < 0.7f || a.feature_id >= n || !overridable(scene.features[a.feature_id]))
        continue;
      const MeshVertex& b = m.vertices[m.indices[i + 1]];
      const MeshVertex& c = m.vertices[m.indices[i + 2]];
      grids[std::size_t(loa - 1)].add({o + glm::dvec2(a.position), o + glm::dvec2(b.position),
                                       o + glm::dvec2(c.position), a.feature_id});
    }
  }
  for (std::uint32_t id = 0; id < n; ++id) {
    if (is_cell[id] && !in_first[id]) cells_.push_back(id);
    if (!in_first[id] || is_cell[id]) continue;
    buildings_.push_back(id);
    const glm::dvec2 p(scene.features[id].centroid_enu);
    bool covered = true;
    for (std::size_t l = 0; l < grids.size(); ++l) {
      cell_of_[l][id] = grids[l].find(p);
      covered = covered && cell_of_[l][id] != 0;
    }
    if (!covered) {
      always_shown_[id] = 1;
      ++uncovered_;
    }
  }
}

std::uint32_t ZoneCells::cell_of(int loa, std::uint32_t id) const {
  if (loa < 1 || std::size_t(loa) > cell_of_.size() || id >= cell_of_[loa - 1].size()) return 0;
  return cell_of_[std::size_t(loa - 1)][id];
}

void ZoneCells::apply(std::span<const FeatureAppearance> app, float threshold,
                      std::span<FeatureStyle> styles, std::span<std::uint8_t> forced) const {
  auto relevant = [&](std::uint32_t id) {
    return id < app.size() && app[id].relevance >= threshold;
  };
  for (std::uint32_t c : cells_) open_[c] = relevant(c);
  for (std::uint32_t b : buildings_)
    if (relevant(b))
      for (const std::vector<std::uint32_t>& of : cell_of_)
        if (of[b] != 0) open_[of[b]] = 1;
  for (std::uint32_t c : cells_)
    if (c < styles.size()) styles[c].zone = open_[c] ? ZoneOverride::hidden : ZoneOverride::none;
  for (std::uint32_t b : buildings_) {
    bool shown = always_shown_[b] != 0;
    for (const std::vector<std::uint32_t>& of : cell_of_)
      shown = shown || (of[b] != 0 && open_[of[b]]);
    if (b < styles.size()) styles[b].zone = shown ? ZoneOverride::shown : ZoneOverride::none;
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
