// HeapTrimmer: gives the malloc heap's free pages back to the system from the frame loop once
// the heap has grown, so that hours of frames cannot ratchet the resident set up. berann-nav
// and the soak (berann-bench) call it after each frame; keep_freed_heap_for_frames() is what
// their main() sets up first.
//
// Why both: the GL driver allocates and frees its per-frame memory in the heap (Mesa llvmpipe:
// some 3,700 blocks of 16-128 KB a frame, up to ~200 MB at its peak). Handing that back to the
// system costs the next frame a page fault for each page it touches again: on the soak's quick
// drive, malloc_trim once a second made the median frame 66 % slower, after every frame 3x,
// and an mmap threshold of 64 KB 7x (docs/stability.md). So the heap keeps what is freed (a
// high M_TRIM_THRESHOLD and M_MMAP_THRESHOLD), and the resident set is the heap's high-water
// mark; that mark can rise where blocks that live long sit between the driver's holes. So
// the trimmer looks at the heap's size (arena plus mmapped) once per `interval_s` and trims
// only where it has grown by more than `growth` since the last trim (or the first look): a
// steady loop never pays for it, a creeping one pays one slow frame (the trim, 15-80 ms, and
// the faults after it) per interval at most, and its resident set is brought back to what
// the frames use.
// Does not: free, move or compact anything in use. Without glibc (heap_trim_none.cpp): nothing.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>

namespace berann {

/// The malloc settings of a process that draws frames: freed memory is kept in the heap
/// (glibc: M_TRIM_THRESHOLD, M_MMAP_THRESHOLD at 512 MB), not handed back on each free.
void keep_freed_heap_for_frames();

/// The heap's size in bytes: what the C library holds from the system, in use or free
/// (glibc: mallinfo2's arena + hblkhd); 0 where it cannot say.
std::size_t heap_size_bytes();

/// Hands the heap's free pages back to the system now (glibc: malloc_trim(0)); false where
/// the C library has no such call.
bool trim_heap();

struct HeapTrimCounts {
  std::uint64_t trims = 0;
  double total_ms = 0.0;  ///< wall time in trim_heap
  double max_ms = 0.0;
};

class HeapTrimmer {
 public:
  static constexpr double kDefaultIntervalS = 600.0;
  static constexpr double kDefaultGrowth = 0.02;

  explicit HeapTrimmer(double interval_s = kDefaultIntervalS, double growth = kDefaultGrowth)
      : interval_s_(interval_s), growth_(growth) {}

  /// After a frame, at `now_s` on the host's steady clock: the first call and then one call
  /// per `interval_s` look at the heap (`heap_bytes`: its size then) and trim where it has
  /// grown by more than `growth` since the last trim or the first look. True where it trimmed.
  bool after_frame(double now_s, std::size_t (*heap_bytes)() = heap_size_bytes);
  const HeapTrimCounts& counts() const { return counts_; }

 private:
  double interval_s_;
  double growth_;
  std::optional<double> looked_s_;
  std::size_t base_bytes_ = 0;
  HeapTrimCounts counts_;
};

}  // namespace berann
