#!/usr/bin/env bash
# Runs one libFuzzer campaign. Usage: tools/fuzz.sh TARGET SECONDS [libFuzzer options...]
#   TARGET: nmea candump dbc vehicle_profile preset view_style route scene pack_index cityjson
#           citygml osm
# Builds fuzz_TARGET with clang-14 (-fsanitize=fuzzer,address,undefined, BERANN_FUZZ=ON) in
# build-fuzz/ (BERANN_FUZZ_BUILD_DIR), seeds a temporary corpus from tests/fuzz/regressions/
# TARGET/, the shipped data files and ../shared/data (copied at run time, never committed),
# and runs it at nice 19 (BERANN_FUZZ_NICE; 0: normal priority, so that the 1 s wall-clock
# limit does not time out a process starved by builds beside it) for SECONDS with a 1 s
# per-input limit and a 2 GB memory limit.
# A crash, hang or out-of-memory input is written to build-fuzz/artifacts/TARGET/; put it in
# tests/fuzz/regressions/TARGET/ with the fix (the fuzz_replay.TARGET ctest runs it).
# The last line says: executions, coverage (cov), features (ft), and the artifacts found.
# Needs clang-14 and libclang-rt-14-dev (not installed by tools/setup.sh: CI runs no campaign).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
targets="nmea candump dbc vehicle_profile preset view_style route scene pack_index cityjson citygml osm"
if [ $# -lt 2 ] || ! [[ " $targets " == *" $1 "* ]] || ! [[ "$2" =~ ^[0-9]+$ ]]; then
  echo "usage: tools/fuzz.sh TARGET SECONDS [libFuzzer options...]; TARGET one of: $targets" >&2
  exit 2
fi
target=$1 seconds=$2
shift 2
command -v clang++-14 >/dev/null || {
  echo "fuzz: clang++-14 not found (apt-get install clang-14 libclang-rt-14-dev)" >&2
  exit 2
}
build="${BERANN_FUZZ_BUILD_DIR:-$root/build-fuzz}"
shared="${BERANN_SHARED_DATA:-$root/../shared/data}"
CC=clang-14 CXX=clang++-14 cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DBERANN_FUZZ=ON -DBERANN_WITH_WERROR=OFF >/dev/null
nice -n 19 cmake --build "$build" -j "$(nproc)" --target "fuzz_$target"

work=$(mktemp -d "${TMPDIR:-/tmp}/berann-fuzz-$target.XXXXXX")
trap 'rm -rf "$work"' EXIT
corpus="$work/corpus"
mkdir -p "$corpus" "$work/tmp" "$build/artifacts/$target"
cp "$root/tests/fuzz/regressions/$target/"* "$corpus/" 2>/dev/null || true
seed() {  # seed FILE [prefix]: a copy of FILE (its first 64 KiB), with an optional first byte
  [ -f "$1" ] || return 0
  local out
  out="$corpus/seed_$(basename "$1")${2:+_$2}"
  { [ -z "${2:-}" ] || printf '%s' "$2"; head -c 65536 "$1"; } >"$out"
}
case $target in
  nmea) for f in "$shared"/nmea/*.log; do seed "$f"; done ;;
  candump) for f in "$shared"/can/*.log; do seed "$f"; done ;;
  dbc) for f in "$shared"/dbc/*.dbc; do seed "$f"; done ;;
  preset) for f in "$root"/routes/presets/{degressive,progressive,view_angle_table}.json; do seed "$f"; done ;;
  view_style)
    seed "$root/routes/presets/view_policy.json" 0
    seed "$root/routes/styles/relevance.json" 1
    seed "$root/routes/styles/map.json" 2
    seed "$root/routes/styles/labels.json" 3
    ;;
  route) for f in "$shared"/gpx/*.gpx; do seed "$f"; done ;;
  cityjson) seed "$shared/citymodel/delft.city.json" ;;
  pack_index) seed "$root/out/default/pack/index.bin" ;;  # the default scene's, once baked
esac
echo "fuzz: $target for $seconds s from $(ls "$corpus" | wc -l) seeds"
log="$build/artifacts/$target/last_run.log"
TMPDIR="$work/tmp" nice -n "${BERANN_FUZZ_NICE:-19}" "$build/tests/fuzz_$target" "$corpus" -max_total_time="$seconds" \
  -timeout=1 -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
  -artifact_prefix="$build/artifacts/$target/" "$@" >"$log" 2>&1 || true
execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
cov=$(grep -o 'cov: [0-9]* ft: [0-9]*' "$log" | tail -1 || true)
found=$(find "$build/artifacts/$target" -maxdepth 1 -type f \( -name 'crash-*' -o -name 'timeout-*' \
  -o -name 'oom-*' -o -name 'leak-*' \) | wc -l)
echo "fuzz: $target: ${execs:-0} executions, ${cov:-no coverage line}, $found artifacts ($log)"
