#!/usr/bin/env bash
# Set-up, build and run every test through ctest. Usage: tools/test.sh [ctest args...]
# tools/test.sh --sanitize [ctest args...]: the cpu-labelled tests built with
# -DBERANN_SANITIZE=ON (AddressSanitizer + UndefinedBehaviorSanitizer at -O1 -g1, undefined behaviour
# aborts) in build-sanitize/ (BERANN_SANITIZE_BUILD_DIR); CI runs both.
# BERANN_DEBUG_INFO=OFF: the build without debug info (-g0), about a third faster to compile;
# what .ci/run does (the sanitizer build keeps its line tables either way).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/tools/setup.sh"
if [ "${1:-}" = "--sanitize" ]; then
  shift
  build="${BERANN_SANITIZE_BUILD_DIR:-$root/build-sanitize}"
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBERANN_SANITIZE=ON \
    >/dev/null
  cmake --build "$build" -j "$(nproc)" --target berann_cpu_tests
  cd "$build"
  # tools.format_check runs clang-format, no Berann code: nothing for the sanitizers to see;
  # the Slurm array runs the bake's tile jobs, which berann_bake_test's BakeJobs tests cover.
  ctest --output-on-failure -j "$(nproc)" -L cpu \
    -E '^tools\.(format_check|bake_slurm_array_equals_single_bake)$' "$@"
  exit
fi
build="${BERANN_BUILD_DIR:-$root/build}"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DBERANN_DEBUG_INFO="${BERANN_DEBUG_INFO:-ON}" >/dev/null
cmake --build "$build" -j "$(nproc)"
cd "$build"
ctest --output-on-failure -j "$(nproc)" "$@"
