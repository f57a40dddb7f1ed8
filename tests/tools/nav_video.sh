#!/usr/bin/env bash
# berann-nav --video: the frames land in an H.264 MP4 at the replay's frame times (ffprobe:
# frame count, duration = frames / fps whatever the render rate, size); bad input is one line
# and exit code 2 before anything renders.
set -euo pipefail
nav=$1 out=$2 src=$3
rm -rf "$out"
mkdir -p "$out"
command -v ffprobe >/dev/null || { echo "SKIP: ffprobe not installed (Debian ffmpeg)"; exit 77; }
args=(--preset "$src/routes/presets/view_angle_table.json" --policy "$src/routes/presets/view_policy.json"
      --style "$src/routes/styles/relevance.json" --labels "$src/routes/styles/labels.json"
      --map-style "$src/routes/styles/map.json" --no-metrics --png-every 0)
probe() {
  ffprobe -v error -count_frames -select_streams v:0 \
    -show_entries stream=codec_name,width,height,nb_read_frames:format=duration -of default=nw=1 "$1"
}
check() {  # fps frames expected_duration
  local file=$out/fps$1.mp4
  summary=$("$nav" "${args[@]}" --size 320x180 --fps "$1" --frames "$2" --out "$out/fps$1" --video "$file" 2>/dev/null)
  echo "$summary" | tail -1
  [[ "$summary" == *"video $file: $2 frames (0 dropped"*"bytes"* ]] || { echo "FAIL: summary: $summary"; exit 1; }
  p=$(probe "$file")
  for want in codec_name=h264 width=320 height=180 "nb_read_frames=$2"; do
    grep -qx "$want" <<<"$p" || { echo "FAIL: ffprobe $file: want $want, got: $(tr '\n' ' ' <<<"$p")"; exit 1; }
  done
  d=$(sed -n 's/^duration=//p' <<<"$p")
  awk -v d="$d" -v e="$3" 'BEGIN { exit !(d > e - 0.02 && d < e + 0.02) }' ||
    { echo "FAIL: $file lasts $d s, want $3 s"; exit 1; }
}
check 10 12 1.2  # 12 frames 0.1 s apart
check 4 6 1.5    # fewer, slower frames: the drive's time, not a fixed video rate

expect_error() {  # exit size pattern args...
  local code=$1 size=$2 pattern=$3
  shift 3
  set +e
  err=$("$nav" "${args[@]}" --size "$size" --frames 1 --out "$out/err" "$@" 2>&1 >/dev/null)
  rc=$?
  set -e
  [ "$rc" -eq "$code" ] || { echo "FAIL: $* exited $rc, want $code: $err"; exit 1; }
  [ "$(wc -l <<<"$err")" -eq 1 ] || { echo "FAIL: $*: more than one line: $err"; exit 1; }
  [[ "$err" == $pattern ]] || { echo "FAIL: $*: message: $err"; exit 1; }
  echo "ok: $err"
}
expect_error 2 320x180 "berann-nav: --video /nonexistent/dir/x.mp4: cannot write: No such file or directory" \
  --video /nonexistent/dir/x.mp4
expect_error 2 320x180 "berann-nav: --video-encoder no_such_codec: no such video encoder in this FFmpeg (Lavc"*")" \
  --video "$out/e.mp4" --video-encoder no_such_codec
expect_error 2 321x180 "berann-nav: --video $out/e.mp4: the frame size 321x180 must be even (4:2:0 video)" \
  --video "$out/e.mp4"
expect_error 2 320x180 "berann-nav: --video $out/e.xyz: no container for this file name (try .mp4 or .mkv)" \
  --video "$out/e.xyz"
# FFmpeg is a module berann-nav loads for --video only (nav_video.hpp): a run without --video
# does not map it, and a berann-nav that cannot find it says where it looked.
"$nav" "${args[@]}" --size 320x180 --frames 100000 --out "$out/nomod" >/dev/null 2>&1 &
pid=$!
sleep 1
maps=$(cat "/proc/$pid/maps" 2>/dev/null || true)
kill "$pid" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
[[ "$maps" == *libEGL* ]] || { echo "FAIL: could not read a running berann-nav's mappings"; exit 1; }
mapped=$(grep -c "libavcodec\|berann-nav-video" <<<"$maps" || true)
[ "$mapped" -eq 0 ] || { echo "FAIL: berann-nav without --video mapped FFmpeg ($mapped mappings)"; exit 1; }
echo "ok: no FFmpeg mapped without --video"
mkdir -p "$out/lonely"
cp "$nav" "$out/lonely/berann-nav"
set +e
err=$("$out/lonely/berann-nav" "${args[@]}" --size 320x180 --frames 1 --out "$out/err" --video "$out/m.mp4" 2>&1 >/dev/null)
rc=$?
set -e
if [ "$rc" -eq 0 ]; then
  echo "skip: the FFmpeg module is installed system-wide, so a lone berann-nav finds it"
else
  [ "$rc" -eq 2 ] || { echo "FAIL: without its module: exit $rc, want 2: $err"; exit 1; }
  [[ "$err" == "berann-nav: --video $out/m.mp4: the FFmpeg module berann-nav-video.so is not installed (looked in $out/lonely/berann-nav-video.so, "* ]] ||
    { echo "FAIL: without its module: $err"; exit 1; }
  echo "ok: $err"
fi
echo "nav video: ok"
