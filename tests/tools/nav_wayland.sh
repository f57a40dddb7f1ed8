#!/usr/bin/env bash
# berann-nav --window wayland on a real compositor: weston 10's headless backend (pixman
# renderer, desktop shell; the toplevel asks for fullscreen) on its own socket in its own
# XDG_RUNTIME_DIR. The window must be paced by frame callbacks, a screenshot of the output
# (weston-screenshooter, weston --debug) must equal the offscreen frame of the same view, and
# a compositor that goes away must end the run with one line and exit code 4. Exit 77 (ctest:
# skipped) where weston is not installed.
set -euo pipefail
nav=$1 out=$2 src=$3
command -v weston >/dev/null && command -v weston-screenshooter >/dev/null ||
  { echo "SKIP: weston not installed (Debian weston; tools/setup.sh)"; exit 77; }
rm -rf "$out"
mkdir -p "$out"
runtime=$(mktemp -d /tmp/berann-wayland.XXXXXX)
chmod 700 "$runtime"
weston_pid=""
nav_pid=""
cleanup() {
  [ -n "$nav_pid" ] && kill "$nav_pid" 2>/dev/null || true
  [ -n "$weston_pid" ] && kill "$weston_pid" 2>/dev/null || true
  wait 2>/dev/null || true
  rm -rf "$runtime"
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; exit 1; }

export XDG_RUNTIME_DIR=$runtime WAYLAND_DISPLAY=berann-test
start_weston() {
  weston --backend=headless-backend.so --use-pixman --debug --idle-time=0 \
    --socket=$WAYLAND_DISPLAY --width=320 --height=180 >"$out/weston.log" 2>&1 &
  weston_pid=$!
  for _ in $(seq 100); do [ -S "$runtime/$WAYLAND_DISPLAY" ] && return 0; sleep 0.05; done
  cat "$out/weston.log"; fail "weston did not open its socket"
}

# A still view: the straight path at 0 m/s, a fixed view angle, and 5 frames a second of the
# simulated clock so that the view angle's easing is over within a few frames: from then on
# every frame is the same.
args=(--fps 5 --preset "$src/routes/presets/view_angle_table.json" --policy "$src/routes/presets/view_policy.json"
      --style "$src/routes/styles/relevance.json" --labels "$src/routes/styles/labels.json"
      --map-style "$src/routes/styles/map.json" --no-metrics --speed 0 --view-angle 30 --size 320x180)
"$nav" "${args[@]}" --window none --frames 25 --png-every 1 --out "$out/offscreen" >/dev/null 2>&1 ||
  fail "the offscreen render"

start_weston
"$nav" "${args[@]}" --window wayland --fullscreen --duration 4 --png-every 0 --out "$out/window" \
  >"$out/window.txt" 2>"$out/window.err" &
nav_pid=$!
# Screenshots while it runs (the window maps once the scene is built: a second or two here).
for t in 1 2 3; do
  sleep 1
  mkdir -p "$out/shot/$t"
  (cd "$out/shot/$t" && weston-screenshooter) || fail "weston-screenshooter"
done
wait "$nav_pid" || { cat "$out/window.err"; fail "berann-nav --window wayland exited $?"; }
nav_pid=""
cat "$out/window.txt"
summary=$(grep "window:" "$out/window.txt") || fail "no window summary"
[[ "$summary" =~ ([0-9]+)\ frame\ callbacks,\ ([0-9]+)\ presents ]] || fail "summary: $summary"
callbacks=${BASH_REMATCH[1]} presents=${BASH_REMATCH[2]}
# Paced by the compositor: every frame drawn waited for its callback (at most 60 a second;
# fewer where llvmpipe draws slower), each present answered by one.
[ "$callbacks" -ge 10 ] || fail "only $callbacks frame callbacks in 4 s"
[ $((presents - callbacks)) -le 1 ] && [ $((presents - callbacks)) -ge 0 ] ||
  fail "$presents presents for $callbacks callbacks: not paced by the compositor"
frames=$(($(wc -l <"$out/window/frames.csv") - 1))
[ "$frames" -eq "$presents" ] || fail "$frames frames drawn, $presents presented"

# The images as raw RGB; the output's pixels must be the offscreen frame's in a shot taken
# once the window showed (an earlier one may show the empty desktop).
rgb() { ffmpeg -v error -y -i "$1" -f rawvideo -pix_fmt rgb24 "$1.rgb" || fail "decoding $1"; }
rgb "$out/offscreen/frame_0024.png"
rgb "$out/offscreen/frame_0018.png"
shots=()
for f in "$out"/shot/*/*.png; do rgb "$f"; shots+=("$f.rgb"); done
[ "${#shots[@]}" -eq 3 ] || fail "${#shots[@]} screenshots, want 3"
python3 - "$out/offscreen/frame_0024.png.rgb" "$out/offscreen/frame_0018.png.rgb" "${shots[@]}" <<'EOF' ||
import sys
frame, first = (open(p, "rb").read() for p in sys.argv[1:3])
assert frame == first, "the offscreen frames differ: the view is not still"
best = None
for p in sys.argv[3:]:
    shot = open(p, "rb").read()
    assert len(shot) == len(frame) == 320 * 180 * 3, f"sizes {len(shot)} vs {len(frame)}"
    diff = sum(1 for i in range(0, len(shot), 3)
               if max(abs(shot[i + k] - frame[i + k]) for k in range(3)) > 2)
    best = diff if best is None else min(best, diff)
print(f"screenshot vs offscreen frame: {best} of {320 * 180} pixels differ by more than 2")
sys.exit(0 if best <= 320 * 180 // 1000 else 1)
EOF
  fail "no screenshot of the output equals the offscreen frame"

# The compositor goes away mid-run: one line, exit 4, no hang.
"$nav" "${args[@]}" --window wayland --duration 10 --png-every 0 --out "$out/lost" \
  >/dev/null 2>"$out/lost.err" &
nav_pid=$!
sleep 1
kill "$weston_pid"; wait "$weston_pid" 2>/dev/null || true; weston_pid=""
set +e; wait "$nav_pid"; rc=$?; set -e
nav_pid=""
err=$(grep -v "^berann info" "$out/lost.err" || true)
[ "$rc" -eq 4 ] || fail "compositor lost: exit $rc, want 4: $err"
[ "$(wc -l <<<"$err")" -eq 1 ] && [[ "$err" == "berann-nav: wayland berann-test: "*"(the compositor went away)" ]] ||
  fail "compositor lost: $err"
echo "ok: $err"

# No compositor at all: one line, exit 3.
set +e
err=$(WAYLAND_DISPLAY=berann-none "$nav" "${args[@]}" --window wayland --frames 1 --out "$out/none" 2>&1 >/dev/null)
rc=$?
set -e
[ "$rc" -eq 3 ] && [[ "$err" == "berann-nav: wl_display_connect(berann-none): "*"(no Wayland compositor"* ]] ||
  fail "no compositor: exit $rc: $err"
echo "ok: $err"
set +e
err=$("$nav" "${args[@]}" --window x11 --frames 1 --out "$out/none" 2>&1 >/dev/null)
rc=$?
set -e
[ "$rc" -eq 2 ] && [ "$err" = "berann-nav: --window x11: expected none, wayland or kms" ] || fail "--window x11: exit $rc: $err"
echo "ok: $err"
echo "nav wayland: ok"
