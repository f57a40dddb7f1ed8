#include "memory/huge_pages.hpp"

#include <malloc.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <fstream>

namespace berann {
namespace {

constexpr const char* kTunable = "glibc.malloc.hugetlb";
constexpr const char* kStartVar = "BERANN_START_NS";

using SteadyClock = std::chrono::steady_clock;

}  // namespace

// The first call's time, or the one the program's first start left in BERANN_START_NS.
SteadyClock::time_point program_start_time() {
  static const SteadyClock::time_point t = [] {
    if (const char* s = std::getenv(kStartVar)) {
      char* end = nullptr;
      const long long ns = std::strtoll(s, &end, 10);
      if (end && *end == '\0' && ns > 0)
        return SteadyClock::time_point(std::chrono::nanoseconds(ns));
    }
    return SteadyClock::now();
  }();
  return t;
}

namespace {

bool kernel_offers_thp() {
  std::ifstream f("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string line;
  return std::getline(f, line) && line.find("[never]") == std::string::npos;
}

}  // namespace

std::optional<std::string> tunables_with_huge_pages(const char* current) {
  if (!current || *current == '\0') return std::string(kTunable) + "=1";
  if (std::strstr(current, kTunable)) return std::nullopt;
  return std::string(current) + ":" + kTunable + "=1";
}

bool heap_on_huge_pages() {
  const char* t = std::getenv("GLIBC_TUNABLES");
  return t && std::strstr(t, "glibc.malloc.hugetlb=1") != nullptr;
}

void use_huge_pages_for_the_heap(char** argv) {
  const SteadyClock::time_point start = program_start_time();
#ifdef __GLIBC__
  if (const char* off = std::getenv("BERANN_HEAP_HUGE_PAGES"); off && std::strcmp(off, "0") == 0)
    return;
  if (heap_on_huge_pages()) {
    // glibc puts only the main arena's heap (sbrk) on huge pages, not the heaps it maps for
    // other threads' arenas: every thread allocates from the main arena, so the pack's
    // index read and the tile worker's decoding touch huge pages too (Monaco 2016: the
    // first frame ~100 ms sooner, peak RSS 185 -> 170 MB).
    mallopt(M_ARENA_MAX, 1);
    return;
  }
  const char* current = std::getenv("GLIBC_TUNABLES");
  const std::optional<std::string> tunables = tunables_with_huge_pages(current);
  if (!tunables || !kernel_offers_thp()) return;
  const std::optional<std::string> before =
      current ? std::optional<std::string>(current) : std::nullopt;
  // The executable's own path, not /proc/self/exe: the process keeps its name (ps, top).
  char self[4096];
  const ssize_t len = ::readlink("/proc/self/exe", self, sizeof self - 1);
  if (len <= 0) return;
  self[len] = '\0';
  const long long ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(start.time_since_epoch()).count();
  if (::setenv("GLIBC_TUNABLES", tunables->c_str(), 1) == 0 &&
      ::setenv(kStartVar, std::to_string(ns).c_str(), 1) == 0)
    ::execv(self, argv);
  // Not executed: go on as we are, the environment as it was.
  if (before)
    ::setenv("GLIBC_TUNABLES", before->c_str(), 1);
  else
    ::unsetenv("GLIBC_TUNABLES");
  ::unsetenv(kStartVar);
#else
  (void)argv;
  (void)start;
#endif
}

}  // namespace berann
