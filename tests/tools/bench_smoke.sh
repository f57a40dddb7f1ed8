#!/usr/bin/env bash
# berann-bench lists its suites and a quick run of each writes its CSV and chart.
set -euo pipefail
bench=$1 out=$2
rm -rf "$out"
"$bench" --list | grep -q "^render" || { echo "render suite not listed"; exit 1; }
"$bench" --list | grep -q "^pose" || { echo "pose suite not listed"; exit 1; }
"$bench" --quick --out "$out" render pose
for f in render_overhead.csv render_lut.csv render_lut.png render_overhead.png pose_noise.csv pose_outage.csv; do
  [ -s "$out/$f" ] || { echo "missing $out/$f"; exit 1; }
done
[ "$("$bench" nosuch 2>&1 >/dev/null | grep -c 'no suite matches')" -eq 1 ] || { echo "unknown suite not reported"; exit 1; }
echo "bench smoke: ok"
# The view suite, where this berann-bench has it (built with berann_bake): quick = the synthetic
# default city only.
if "$bench" --list | grep -q "^view"; then
  "$bench" --quick --out "$out" view
  for f in view_gain.csv view_gain.png view_speed.csv view_speed.png view_policy.csv view_policy.png; do
    [ -s "$out/$f" ] || { echo "missing $out/$f"; exit 1; }
  done
  "$bench" --list | grep -q "^pacing" || { echo "pacing suite not listed"; exit 1; }
  echo "bench smoke (view): ok"
fi
