#!/usr/bin/env bash
# Set-up, build and run every test through ctest. Usage: tools/test.sh [ctest args...]
# tools/test.sh --sanitize [ctest args...]: the cpu-labelled tests built with
# -DBERANN_SANITIZE=ON (AddressSanitizer + UndefinedBehaviorSanitizer, undefined behaviour
# aborts) in build-sanitize/ (BERANN_SANITIZE_BUILD_DIR); CI runs both.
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
  ctest --output-on-failure -j "$(nproc)" -L cpu "$@"
  exit
fi
build="${BERANN_BUILD_DIR:-$root/build}"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$build" -j "$(nproc)"
cd "$build"
ctest --output-on-failure -j "$(nproc)" "$@"
