#!/usr/bin/env bash
# Set-up, Release build, render the default scene headless into out/demo/.
# Usage: tools/demo.sh [extra berann-nav args...]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/tools/setup.sh"
build="${BERANN_BUILD_DIR:-$root/build-release}"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DBERANN_WITH_TESTS=OFF >/dev/null
cmake --build "$build" -j "$(nproc)" --target berann-nav
out="$root/out/demo"
mkdir -p "$out"
cd "$root"
"$build/tools/berann-nav" --preset routes/presets/view_angle_table.json --sweep 5:85 \
  --frames 48 --png-every 4 --size 1280x720 --out "$out" "$@"
echo "demo: frames, frames.csv and the summary are in $out"
