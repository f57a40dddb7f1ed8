#!/usr/bin/env bash
# berann-nav renders the procedural city: PNG frames, frames.csv with one row a frame, summary.
set -euo pipefail
nav=$1 out=$2 src=$3
rm -rf "$out"
summary=$("$nav" --preset "$src/routes/presets/view_angle_table.json" --sweep 10:80 --frames 3 \
  --size 160x90 --out "$out" 2>/dev/null)
echo "$summary"
[[ "$summary" == *"3 frames 160x90 mode=lut: median"*"fps"* ]] || { echo "unexpected summary"; exit 1; }
[ "$(wc -l < "$out/frames.csv")" -eq 4 ] || { echo "frames.csv should have a header and 3 rows"; exit 1; }
for i in 0000 0001 0002; do [ -s "$out/frame_$i.png" ] || { echo "missing frame_$i.png"; exit 1; }; done
# Plain perspective and analytic arcs run too.
"$nav" --mode off --frames 1 --size 160x90 --out "$out/off" --preset "$src/routes/presets/degressive.json" >/dev/null 2>&1
"$nav" --mode arcs --frames 1 --size 160x90 --out "$out/arcs" --preset "$src/routes/presets/progressive.json" >/dev/null 2>&1
echo "nav smoke: ok"
