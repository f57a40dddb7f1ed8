// Locating the real data in ../shared/data for tests; tests skip with a clear message where
// it is absent (BERANN_SHARED_DATA may override the folder at run time).
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

namespace berann::test {

inline std::string shared_data_dir() {
  if (const char* env = std::getenv("BERANN_SHARED_DATA")) return env;
  return BERANN_SHARED_DATA;
}

inline std::string shared_data(const std::string& relative) {
  return shared_data_dir() + "/" + relative;
}

inline std::string source_dir() {
  return BERANN_SOURCE_DIR;
}

}  // namespace berann::test

// Skips the current test unless the shared data file exists; binds its path to `var`.
#define BERANN_REQUIRE_DATA(var, relative)                       \
  const std::string var = ::berann::test::shared_data(relative); \
  if (!std::filesystem::exists(var))                             \
  GTEST_SKIP() << "real data absent: " << var << " (see ../shared/data/README.md)"
