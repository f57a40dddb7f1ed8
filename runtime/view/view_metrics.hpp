// Frame metrics of the navigation view, counted from the final G-buffer's feature ids (what
// the driver actually sees): route ribbon pixels of the next 2 km (kRouteAheadId), the sky
// share (id 0), landmarks and features with at least one visible pixel. No allocation per
// frame once sized to the scene.
#pragma once

#include <cstdint>
#include <vector>

#include <berann/scene/scene.hpp>
#include <berann/view/navigation_view.hpp>

namespace berann {

class ViewMetricsCounter {
 public:
  void reset(const Scene& scene);
  ViewMetrics count(const std::vector<std::uint32_t>& ids);

 private:
  std::vector<std::uint8_t> landmark_;  // per feature id
  // Per feature id: the frame it was last seen in, modulo 256 (a byte per feature: all are
  // cleared as the count wraps).
  std::vector<std::uint8_t> seen_;
  std::uint8_t frame_ = 0;
};

}  // namespace berann
