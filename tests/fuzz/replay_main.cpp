// The corpus replay: berann_fuzz_replay TARGET PATH...: runs the harness of TARGET on every file
// of the folders (or the files) given, so every finding stays a regression test under any
// compiler. The harnesses are linked in under their own names (tests/fuzz/tests.cmake writes
// the table, replay_targets.inc).
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#define BERANN_FUZZ_TARGET(name) \
  extern "C" int berann_fuzz_##name(const std::uint8_t*, std::size_t);
#include "replay_targets.inc"
#undef BERANN_FUZZ_TARGET

namespace {

struct Target {
  const char* name;
  int (*run)(const std::uint8_t*, std::size_t);
};

constexpr Target kTargets[] = {
#define BERANN_FUZZ_TARGET(name) {#name, &berann_fuzz_##name},
#include "replay_targets.inc"
#undef BERANN_FUZZ_TARGET
};

}  // namespace

int main(int argc, char** argv) {
  const Target* target = nullptr;
  for (const Target& t : kTargets)
    if (argc > 1 && std::strcmp(argv[1], t.name) == 0) target = &t;
  if (!target) {
    std::fprintf(stderr, "usage: berann_fuzz_replay TARGET PATH...; TARGET one of:");
    for (const Target& t : kTargets) std::fprintf(stderr, " %s", t.name);
    std::fprintf(stderr, "\n");
    return 2;
  }
  std::vector<std::filesystem::path> files;
  for (int i = 2; i < argc; ++i) {
    const std::filesystem::path p(argv[i]);
    if (std::filesystem::is_directory(p)) {
      for (const auto& e : std::filesystem::directory_iterator(p))
        if (e.is_regular_file()) files.push_back(e.path());
    } else {
      files.push_back(p);
    }
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) {
    std::fprintf(stderr, "replay %s: no inputs in the paths given\n", target->name);
    return 1;
  }
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), {});
    target->run(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    std::printf("replay %s: %s (%zu bytes)\n", target->name, f.filename().c_str(), bytes.size());
  }
  std::printf("replay %s: %zu inputs ran\n", target->name, files.size());
  return 0;
}
