/// @file
/// Broken contracts (programmer errors) end the program with a message naming the place.
/// Expected failures (bad files, no display, a garbled sentence) are values: see result.hpp.
#pragma once

#include <cstdio>
#include <cstdlib>

namespace berann::detail {
[[noreturn]] inline void check_failed(const char* expr, const char* msg, const char* file,
                                      int line) {
  std::fprintf(stderr, "berann: contract broken at %s:%d: %s (%s)\n", file, line, msg, expr);
  std::abort();
}
}  // namespace berann::detail

#define BERANN_CHECK(cond, msg)                                                  \
  do {                                                                           \
    if (!(cond)) ::berann::detail::check_failed(#cond, msg, __FILE__, __LINE__); \
  } while (0)
