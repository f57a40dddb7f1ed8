#!/usr/bin/env bash
# The main job on the shipped default scene and drive: set-up, Release build, bake the default
# scene (routes/default), synthesise the default drive along its route, and replay it through
# berann-nav headless into out/demo/ (PNG frames, frames.csv, summary).
# Usage: tools/demo.sh [extra berann-nav args...]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/tools/setup.sh"
build="${BERANN_BUILD_DIR:-$root/build-release}"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DBERANN_WITH_TESTS=OFF >/dev/null
cmake --build "$build" -j "$(nproc)" --target berann-nav berann-bake berann-sim
cd "$root"

default="$root/out/default"
pack=$("$root/routes/default/bake_default_scene.sh" "$build/tools/berann-bake" "$default" | tail -n 1)
# The default drive: 5 Hz GNSS with noise and multipath, a 20 s tunnel, CAN at 50 Hz.
"$build/tools/berann-sim" "$default/sources/route.gpx" --out "$default/drive" --seed 1 \
  --gnss-hz 5 --outage 60:20

out="$root/out/demo"
rm -rf "$out"
"$build/tools/berann-nav" --scene "$pack" --drive "$default/drive" \
  --preset routes/presets/view_angle_table.json --policy routes/presets/view_policy.json \
  --style routes/styles/relevance.json \
  --frames 120 --fps 1 --png-every 10 --size 1280x720 --out "$out" "$@"
echo "demo: frames, frames.csv and the summary are in $out"
