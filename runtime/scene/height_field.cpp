#include <berann/scene/height_field.hpp>

#include <algorithm>
#include <cmath>
#include <deque>

#include <glm/common.hpp>

namespace berann {

HeightField HeightField::from_meshes(const std::vector<const Mesh*>& meshes,
                                     FeatureClass feature_class, double cell_m, const Aabb* clip) {
  HeightField f;
  if (!(cell_m > 0.0)) return f;
  const auto wanted = static_cast<std::uint8_t>(feature_class);
  const auto counts = [&](const Mesh& m, const MeshVertex& v) {
    if (v.feature_class != wanted) return false;
    if (clip == nullptr) return true;
    const glm::dvec2 p = glm::dvec2(m.origin_enu) + glm::dvec2(v.position);
    return p.x >= clip->min.x && p.x <= clip->max.x && p.y >= clip->min.y && p.y <= clip->max.y;
  };
  glm::dvec2 lo(1e300), hi(-1e300);
  for (const Mesh* m : meshes)
    for (const MeshVertex& v : m->vertices)
      if (counts(*m, v)) {
        const glm::dvec2 p = glm::dvec2(m->origin_enu) + glm::dvec2(v.position);
        lo = glm::min(lo, p), hi = glm::max(hi, p);
      }
  if (lo.x > hi.x) return f;
  f.origin_ = lo;
  f.cell_m_ = cell_m;
  f.columns_ = std::max(1, static_cast<int>(std::ceil((hi.x - lo.x) / cell_m)) + 1);
  f.rows_ = std::max(1, static_cast<int>(std::ceil((hi.y - lo.y) / cell_m)) + 1);
  const std::size_t n = std::size_t(f.columns_) * std::size_t(f.rows_);
  std::vector<double> sum(n, 0.0);
  std::vector<int> count(n, 0);
  for (const Mesh* m : meshes)
    for (const MeshVertex& v : m->vertices)
      if (counts(*m, v)) {
        const glm::dvec3 p = m->origin_enu + glm::dvec3(v.position);
        const int i =
            std::clamp(static_cast<int>(std::lround((p.x - lo.x) / cell_m)), 0, f.columns_ - 1);
        const int j =
            std::clamp(static_cast<int>(std::lround((p.y - lo.y) / cell_m)), 0, f.rows_ - 1);
        sum[std::size_t(j) * f.columns_ + i] += p.z;
        ++count[std::size_t(j) * f.columns_ + i];
      }
  // Breadth-first fill of empty cells from their filled neighbours.
  f.heights_.assign(n, 0.0);
  std::deque<std::size_t> queue;
  for (std::size_t k = 0; k < n; ++k)
    if (count[k] > 0) {
      f.heights_[k] = sum[k] / count[k];
      queue.push_back(k);
    }
  while (!queue.empty()) {
    const std::size_t k = queue.front();
    queue.pop_front();
    const int i = int(k % f.columns_), j = int(k / f.columns_);
    const int di[] = {1, -1, 0, 0}, dj[] = {0, 0, 1, -1};
    for (int d = 0; d < 4; ++d) {
      const int ni = i + di[d], nj = j + dj[d];
      if (ni < 0 || nj < 0 || ni >= f.columns_ || nj >= f.rows_) continue;
      const std::size_t nk = std::size_t(nj) * f.columns_ + ni;
      if (count[nk] != 0) continue;
      count[nk] = -1;  // filled
      f.heights_[nk] = f.heights_[k];
      queue.push_back(nk);
    }
  }
  return f;
}

bool HeightField::covers(double x_m, double y_m) const {
  const double x = (x_m - origin_.x) / cell_m_, y = (y_m - origin_.y) / cell_m_;
  return !empty() && x >= -0.5 && y >= -0.5 && x <= columns_ - 0.5 && y <= rows_ - 0.5;
}

std::optional<double> HeightField::height_at(double x_m, double y_m) const {
  if (empty() || !std::isfinite(x_m) || !std::isfinite(y_m)) return std::nullopt;
  const double x = std::clamp((x_m - origin_.x) / cell_m_, 0.0, double(columns_ - 1));
  const double y = std::clamp((y_m - origin_.y) / cell_m_, 0.0, double(rows_ - 1));
  const int i = std::min(static_cast<int>(x), std::max(columns_ - 2, 0));
  const int j = std::min(static_cast<int>(y), std::max(rows_ - 2, 0));
  const int i1 = std::min(i + 1, columns_ - 1), j1 = std::min(j + 1, rows_ - 1);
  const double fx = x - i, fy = y - j;
  auto h = [this](int a, int b) { return heights_[std::size_t(b) * columns_ + a]; };
  return (1 - fy) * ((1 - fx) * h(i, j) + fx * h(i1, j)) +
         fy * ((1 - fx) * h(i, j1) + fx * h(i1, j1));
}

}  // namespace berann
