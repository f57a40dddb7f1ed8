// The heap trimmer's looks and trims (injected time and sizes) and, on glibc, that a trim
// gives freed pages back.
#include "memory/heap_trim.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <vector>

namespace berann {
namespace {

// Under AddressSanitizer malloc is the sanitizer's, and the C library's heap holds nothing.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitizerHeap = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kSanitizerHeap = true;
#else
constexpr bool kSanitizerHeap = false;
#endif
#else
constexpr bool kSanitizerHeap = false;
#endif

std::size_t g_heap_bytes = 0;  // the heap's size as the trimmer under test sees it
std::size_t fake_heap_bytes() {
  return g_heap_bytes;
}

TEST(HeapTrimmer, LooksOncePerIntervalAndTrimsOnlyAfterGrowth) {
  if (!trim_heap()) GTEST_SKIP() << "no malloc_trim in this C library";
  HeapTrimmer t(600.0, 0.02);
  struct Step {
    double now_s;
    std::size_t heap_mb;
    bool trimmed;
  };
  const Step steps[] = {
      {10.0, 400, false},    // the first look: the size to grow from
      {300.0, 500, false},   // grown, but within the interval: not looked at
      {609.0, 500, false},   // still within it
      {610.0, 407, false},   // looked at: +1.75 %, below 2 %
      {900.0, 500, false},   // within the interval from that look
      {1210.0, 409, true},   // +2.25 % since the first look: trimmed
      {1500.0, 600, false},  // within the interval
      {1810.0, 409, false},  // the size after the trim is the new base
      {2410.0, 418, true},
  };
  for (const Step& s : steps) {
    g_heap_bytes = s.heap_mb << 20;
    EXPECT_EQ(t.after_frame(s.now_s, fake_heap_bytes), s.trimmed) << s.now_s;
  }
  EXPECT_EQ(t.counts().trims, 2u);
  EXPECT_LE(t.counts().max_ms, t.counts().total_ms);
}

TEST(HeapTrimmer, TheHeapsSizeIsWhatTheCLibraryHolds) {
  if (kSanitizerHeap) GTEST_SKIP() << "the sanitizer's allocator is not the C library's heap";
  if (!trim_heap()) GTEST_SKIP() << "no malloc_trim in this C library";
  EXPECT_GT(heap_size_bytes(), 0u);
}

double resident_mb() {
  std::ifstream statm("/proc/self/statm");
  double pages = 0.0, resident = 0.0;
  statm >> pages >> resident;
  return resident * double(::sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

// What the frame loop relies on: 32 MB freed in the middle of the heap (the block after them
// still in use, so free() cannot shrink the top) stays resident until the trim.
TEST(HeapTrimmer, ATrimGivesFreedBlocksInTheMiddleOfTheHeapBack) {
  if (kSanitizerHeap) GTEST_SKIP() << "the sanitizer's allocator is not the C library's heap";
  if (!trim_heap()) GTEST_SKIP() << "no malloc_trim in this C library";
  constexpr std::size_t kBlock = 64 * 1024, kBlocks = 512;  // below glibc's mmap threshold
  std::vector<void*> blocks(kBlocks);
  for (void*& b : blocks) {
    b = std::malloc(kBlock);
    ASSERT_NE(b, nullptr);
    std::memset(b, 1, kBlock);
  }
  void* pin = std::malloc(kBlock);
  std::memset(pin, 1, kBlock);
  const double touched_mb = resident_mb();
  for (void* b : blocks) std::free(b);
  const double freed_mb = resident_mb();
  ASSERT_TRUE(trim_heap());
  const double trimmed_mb = resident_mb();
  std::free(pin);
  EXPECT_GT(freed_mb, touched_mb - 8.0) << "free() already gave most of it back";
  EXPECT_LT(trimmed_mb, freed_mb - 24.0) << "touched " << touched_mb << " MB, freed " << freed_mb
                                         << " MB, trimmed " << trimmed_mb << " MB";
}

}  // namespace
}  // namespace berann
