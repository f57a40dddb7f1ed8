// A C library without glibc's malloc settings: its own defaults, and no trim.
#include "memory/heap_trim.hpp"

namespace berann {

void keep_freed_heap_for_frames() {}

std::size_t heap_size_bytes() {
  return 0;
}

bool trim_heap() {
  return false;
}

}  // namespace berann
