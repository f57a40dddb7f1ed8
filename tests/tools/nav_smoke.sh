#!/usr/bin/env bash
# berann-nav renders the procedural city: PNG frames, frames.csv with one row a frame, summary.
set -euo pipefail
nav=$1 out=$2 src=$3
rm -rf "$out"
pol="$src/routes/presets/view_policy.json"
sty="$src/routes/styles/relevance.json"
lab="$src/routes/styles/labels.json"
summary=$("$nav" --preset "$src/routes/presets/view_angle_table.json" --policy "$pol" --style "$sty" --labels "$lab" --map-style "$src/routes/styles/map.json" --sweep 10:80 \
  --frames 3 --size 160x90 --out "$out" 2>/dev/null)
echo "$summary"
[[ "$summary" == *"3 frames 160x90 mode=lut: median"*"fps"* ]] || { echo "unexpected summary"; exit 1; }
[ "$(wc -l < "$out/frames.csv")" -eq 4 ] || { echo "frames.csv should have a header and 3 rows"; exit 1; }
head -1 "$out/frames.csv" | grep -q "view_angle_deg,view_mode,pose,.*route_visible_px,sky_share" ||
  { echo "frames.csv lacks the view columns"; exit 1; }
# The swept view angle is logged per frame: 10, 45, 80.
[ "$(cut -d, -f3 "$out/frames.csv" | tail -n 3 | tr '\n' ' ')" = "10 45 80 " ] ||
  { echo "frames.csv view angles: $(cut -d, -f3 "$out/frames.csv" | tr '\n' ' ')"; exit 1; }
for i in 0000 0001 0002; do [ -s "$out/frame_$i.png" ] || { echo "missing frame_$i.png"; exit 1; }; done
# The heap on huge pages (huge_pages.hpp): berann-nav executes itself once with glibc's
# tunable where the kernel offers THP; the user's own choice of the tunable, or
# BERANN_HEAP_HUGE_PAGES=0, keeps 4 KiB pages.
heap_pages() {  # env assignments...
  env "$@" "$nav" --frames 1 --size 160x90 --png-every 0 --out "$out/heap" --policy "$pol" --style "$sty" \
    --labels "$lab" --map-style "$src/routes/styles/map.json" --preset "$src/routes/presets/view_angle_table.json" 2>/dev/null |
    sed -n 's/.*; heap on \(.*\) pages$/\1/p'
}
thp=$(cat /sys/kernel/mm/transparent_hugepage/enabled 2>/dev/null || echo "[never]")
want=huge
[[ "$thp" == *"[never]"* ]] && want="4 KiB"
[ "$(heap_pages -u GLIBC_TUNABLES)" = "$want" ] || { echo "heap pages: want $want (THP: $thp)"; exit 1; }
[ "$(heap_pages GLIBC_TUNABLES=glibc.malloc.hugetlb=0)" = "4 KiB" ] || { echo "the user's hugetlb=0 was overridden"; exit 1; }
[ "$(heap_pages -u GLIBC_TUNABLES BERANN_HEAP_HUGE_PAGES=0)" = "4 KiB" ] || { echo "BERANN_HEAP_HUGE_PAGES=0 was ignored"; exit 1; }
# Plain perspective and analytic arcs run too.
"$nav" --mode off --frames 1 --size 160x90 --out "$out/off" --policy "$pol" --style "$sty" --labels "$lab" --map-style "$src/routes/styles/map.json" --preset "$src/routes/presets/degressive.json" >/dev/null 2>&1
"$nav" --mode arcs --frames 1 --size 160x90 --out "$out/arcs" --policy "$pol" --style "$sty" --labels "$lab" --map-style "$src/routes/styles/map.json" --preset "$src/routes/presets/progressive.json" >/dev/null 2>&1
# The phone profile: a vehicle standing still (--speed 0) draws its first frames, then skips.
phone=$("$nav" --profile phone --size 180x390 --speed 0 --frames 40 --png-every 0 --out "$out/phone" --policy "$pol" --style "$sty" --labels "$lab" --map-style "$src/routes/styles/map.json" --preset "$src/routes/presets/view_angle_table.json" 2>/dev/null)
echo "$phone"
[[ "$phone" =~ "profile phone (67 dpi, pick radius 19 px): "([0-9]+)" frames drawn, "([0-9]+)" skipped" ]] ||
  { echo "unexpected phone summary"; exit 1; }
[ "${BASH_REMATCH[1]}" -ge 1 ] && [ "${BASH_REMATCH[2]}" -ge 20 ] || { echo "parked frames were not skipped"; exit 1; }
# The drawn column by its name (more columns follow it).
[ "$(awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) if ($i == "drawn") c = i } NR > 1 && $c == 0' \
      "$out/phone/frames.csv" | wc -l)" -eq "${BASH_REMATCH[2]}" ] ||
  { echo "frames.csv's drawn column disagrees with the summary"; exit 1; }
echo "nav smoke: ok"
