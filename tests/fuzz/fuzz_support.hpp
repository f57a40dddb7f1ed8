// What the fuzz harnesses share. Each harness is one entry point: built with clang and
// -fsanitize=fuzzer by tools/fuzz.sh (BERANN_FUZZ=ON), and with any compiler into
// berann_fuzz_replay, which ctest runs on the committed regressions/<target>/ inputs.
// A harness never judges the parser's answer (an error is a fine answer); the sanitizers, the
// per-input time limit and the memory limit judge the run.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>

// The harness's entry point: LLVMFuzzerTestOneInput for libFuzzer; the replay binary, which
// links every harness, names each one berann_fuzz_<target> (tests/fuzz/tests.cmake).
#ifndef BERANN_FUZZ_NAME
#define BERANN_FUZZ_NAME LLVMFuzzerTestOneInput
#endif
#define BERANN_FUZZ_ENTRY(data, size) \
  extern "C" int BERANN_FUZZ_NAME(const std::uint8_t* data, std::size_t size)

namespace berann::fuzz {

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// A folder of this process's own for the inputs that go through a file path.
inline const std::string& scratch_dir() {
  static const std::string dir = [] {
    const auto d =
        std::filesystem::temp_directory_path() / ("berann-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d.string();
  }();
  return dir;
}

// Writes `bytes` to `name` in the scratch folder and returns its path.
inline std::string scratch_file(const std::string& name, std::string_view bytes) {
  const std::string path = scratch_dir() + "/" + name;
  if (std::FILE* f = std::fopen(path.c_str(), "wb")) {
    std::fwrite(bytes.data(), 1, bytes.size(), f);
    std::fclose(f);
  }
  return path;
}

}  // namespace berann::fuzz
