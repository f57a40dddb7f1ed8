// berann-bench: runs the benchmark suites (all, or those named) and writes CSV + charts.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include <berann/core/file_io.hpp>
#include "memory/heap_trim.hpp"
#include "suites.hpp"

int main(int argc, char** argv) {
  berann::keep_freed_heap_for_frames();  // the soak's frame loop trims it where it grows

  CLI::App app{"berann-bench: measurements of speed against accuracy, as CSV and charts"};
  berann::bench::BenchContext context;
  std::vector<std::string> suites;
  app.add_option("suites", suites, "suites to run (default: all)");
  app.add_option("--out", context.out_dir, "output folder")->capture_default_str();
  app.add_flag("--quick", context.quick, "fewer frames and repetitions");
  bool list = false;
  app.add_flag("--list", list, "list the suites");
  CLI11_PARSE(app, argc, argv);

  struct Suite {
    const char* name;
    const char* what;
    int (*run)(const berann::bench::BenchContext&);
  };
  const Suite all[] = {
#define BERANN_X(name, text) {#name, text, &berann::bench::bench_##name},
      BERANN_BENCH_SUITES(BERANN_X)
#undef BERANN_X
  };
  if (list) {
    for (const Suite& s : all) std::printf("%-12s %s\n", s.name, s.what);
    return 0;
  }
  if (auto st = berann::make_directories(context.out_dir); !st.ok()) {
    std::fprintf(stderr, "berann-bench: %s\n", st.error().message.c_str());
    return 2;
  }
  int failures = 0;
  bool ran = false;
  for (const Suite& s : all) {
    bool wanted = suites.empty();
    for (const auto& n : suites) wanted = wanted || n == s.name;
    if (!wanted) continue;
    ran = true;
    std::printf("== %s: %s\n", s.name, s.what);
    std::fflush(stdout);
    try {
      if (s.run(context) != 0) ++failures;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "berann-bench: %s: unexpected error: %s\n", s.name, e.what());
      ++failures;
    }
  }
  if (!ran) {
    std::fprintf(stderr, "berann-bench: no suite matches; --list shows them\n");
    return 2;
  }
  return failures == 0 ? 0 : 1;
}
