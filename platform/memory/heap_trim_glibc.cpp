// The heap's settings and trim on glibc.
#include <malloc.h>

#include "memory/heap_trim.hpp"

namespace berann {

void keep_freed_heap_for_frames() {
  mallopt(M_TRIM_THRESHOLD, 512 * 1024 * 1024);
  mallopt(M_MMAP_THRESHOLD, 512 * 1024 * 1024);
}

std::size_t heap_size_bytes() {
  const struct mallinfo2 m = mallinfo2();
  return m.arena + m.hblkhd;
}

bool trim_heap() {
  malloc_trim(0);
  return true;
}

}  // namespace berann
