#include "view/view_metrics.hpp"

#include <algorithm>

#include <berann/view/route_overlay.hpp>

namespace berann {

void ViewMetricsCounter::reset(const Scene& scene) {
  landmark_.assign(scene.features.size(), 0);
  for (const SceneFeature& f : scene.features)
    if (f.id < landmark_.size())
      landmark_[f.id] = f.landmark || f.feature_class == FeatureClass::landmark;
  seen_.assign(scene.features.size(), 0);
  frame_ = 0;
}

ViewMetrics ViewMetricsCounter::count(const std::vector<std::uint32_t>& ids) {
  ViewMetrics m;
  if (ids.empty()) return m;
  if (++frame_ == 0) {
    std::fill(seen_.begin(), seen_.end(), std::uint8_t{0});
    frame_ = 1;
  }
  std::size_t sky = 0;
  for (const std::uint32_t id : ids) {
    if (id == 0) {
      ++sky;
    } else if (id == kRouteAheadId) {
      ++m.route_visible_px;
    } else if (id < seen_.size() && seen_[id] != frame_) {
      seen_[id] = frame_;
      ++m.features_visible;
      m.landmarks_visible += landmark_[id];
    }
  }
  m.sky_share = double(sky) / double(ids.size());
  return m;
}

}  // namespace berann
