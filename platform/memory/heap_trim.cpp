#include "memory/heap_trim.hpp"

#include <algorithm>

#include <berann/core/elapsed.hpp>

namespace berann {

bool HeapTrimmer::after_frame(double now_s, std::size_t (*heap_bytes)()) {
  if (looked_s_ && now_s - *looked_s_ < interval_s_) return false;
  const std::size_t bytes = heap_bytes();
  const bool first = !looked_s_;
  looked_s_ = now_s;
  if (first) base_bytes_ = bytes;
  if (first || double(bytes) <= double(base_bytes_) * (1.0 + growth_)) return false;
  const SteadyClock::time_point t0 = SteadyClock::now();
  if (!trim_heap()) return false;
  const double ms = ms_since(t0);
  base_bytes_ = heap_bytes();
  ++counts_.trims;
  counts_.total_ms += ms;
  counts_.max_ms = std::max(counts_.max_ms, ms);
  return true;
}

}  // namespace berann
