#!/usr/bin/env bash
# Bad input gives one line naming what and where, and a non-zero exit; never a crash.
set -uo pipefail
nav=$1 out=$2 src=$3
mkdir -p "$out"
fail=0
expect() {  # expect EXIT_CODE MESSAGE_SUBSTRING ARGS...
  local code=$1 msg=$2; shift 2
  local err rc
  err=$("$nav" "$@" 2>&1 >/dev/null); rc=$?
  if [ "$rc" -ne "$code" ] || [[ "$err" != *"$msg"* ]]; then
    echo "FAIL: berann-nav $*: exit $rc (want $code), stderr: $err (want: $msg)"; fail=1
  else
    echo "ok: $msg"
  fi
}
echo '{"presets": [{"view_angle_deg": 10, "start_m": 60, "end_m": 40, "curve": [[0,0],[1,0]]}]}' > "$out/bad.json"
pol="$src/routes/presets/view_policy.json"
sty="$src/routes/styles/relevance.json"
lab="$src/routes/styles/labels.json"
echo '{"auto": {"open_road_deg": "low"}}' > "$out/bad_policy.json"
expect 2 "bad_policy.json: auto.open_road_deg: expected a number, found a string" --policy "$out/bad_policy.json" --preset "$src/routes/presets/degressive.json" --out "$out/o"
echo '{"classes": {"building": [{"property": "height", "input": "relevance", "trapezoid": [0,0,1,1], "low": 0, "high": 1}]}}' > "$out/bad_style.json"
expect 2 "bad_style.json: classes.building[0].property" --style "$out/bad_style.json" --policy "$pol" --preset "$src/routes/presets/degressive.json" --out "$out/o"
echo '{"streets": {"min_px": 30, "max_px": 10}}' > "$out/bad_labels.json"
expect 2 "bad_labels.json: streets.max_px: must be at least min_px (10 < 30)" --labels "$out/bad_labels.json" --map-style "$src/routes/styles/map.json" --style "$sty" --policy "$pol" --preset "$src/routes/presets/degressive.json" --out "$out/o"
expect 2 "bad.json: presets[0].end_m: must be greater than start_m (40 <= 60)" --preset "$out/bad.json" --policy "$pol" --style "$sty" --labels "$lab" --map-style "$src/routes/styles/map.json" --out "$out/o"
expect 2 "cannot open /nonexistent/p.json" --preset /nonexistent/p.json --policy "$pol" --style "$sty" --labels "$lab" --map-style "$src/routes/styles/map.json"  --out "$out/o"
expect 2 "--size 12: expected WxH" --size 12 --policy "$pol" --style "$sty" --labels "$lab" --map-style "$src/routes/styles/map.json" --preset "$src/routes/presets/degressive.json" --out "$out/o"
expect 2 "--mode fancy: expected lut, arcs or off" --mode fancy --policy "$pol" --style "$sty" --labels "$lab" --map-style "$src/routes/styles/map.json" --preset "$src/routes/presets/degressive.json" --out "$out/o"
expect 2 "scene.json" --scene /nonexistent/pack --policy "$pol" --style "$sty" --labels "$lab" --map-style "$src/routes/styles/map.json" --preset "$src/routes/presets/degressive.json" --out "$out/o"
expect 2 "drive.nmea" --drive /nonexistent/drive --policy "$pol" --style "$sty" --labels "$lab" --map-style "$src/routes/styles/map.json" --size 64x36 --preset "$src/routes/presets/degressive.json" --out "$out/o"
# --window kms where no DRM device can be driven: one line naming the device, exit 3.
kms=(--policy "$pol" --style "$sty" --labels "$lab" --map-style "$src/routes/styles/map.json" --preset "$src/routes/presets/degressive.json" --out "$out/o")
expect 3 "berann-nav: kms: open(/nonexistent/card0): No such file or directory" "${kms[@]}" --window kms --drm-device /nonexistent/card0
expect 3 "berann-nav: kms: drmModeGetResources(/dev/null): Inappropriate ioctl for device (not a KMS device)" "${kms[@]}" --window kms --drm-device /dev/null
expect 2 "berann-nav: --window vnc: expected none, wayland or kms" "${kms[@]}" --window vnc
expect 2 "berann-nav: --profile tablet: expected car or phone" "${kms[@]}" --profile tablet
expect 2 "berann-nav: --profile phone: 2340x1080 is not portrait" "${kms[@]}" --profile phone --size 2340x1080
exit $fail
