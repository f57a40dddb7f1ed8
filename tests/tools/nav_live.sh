#!/usr/bin/env bash
# berann-nav live: a pty carries the NMEA of a vehicle driving a 200 m circle at 10 m/s (GGA +
# RMC at 5 Hz) and a socketpair its CAN speed and yaw rate (50 Hz, the simulator's DBC and
# profile). berann-nav reads both in real time: the pose reaches tracking, the displayed
# position stays on the fed circle and advances at the fed speed, the camera follows it, the
# counters see the one bad sentence and the one CAN error frame, and when the bus and then
# the receiver vanish it keeps drawing (dead-reckoning) until --duration. Bad live options
# give one clear line.
set -uo pipefail
nav=$1 feeder=$2 out=$3 src=$4
rm -rf "$out"
mkdir -p "$out"
common=(--preset "$src/routes/presets/view_angle_table.json"
        --policy "$src/routes/presets/view_policy.json"
        --style "$src/routes/styles/relevance.json" --labels "$src/routes/styles/labels.json" --map-style "$src/routes/styles/map.json"
        --size 160x90 --png-every 0)
speed=10 radius=200 can_stop=5 gnss_stop=5.5 duration=8.5 fps=20
fail=0
bad() { echo "FAIL: $*"; fail=1; }

summary=$("$feeder" --out "$out" --speed $speed --radius $radius --can-stop $can_stop \
  --gnss-stop $gnss_stop --wait-for "$out/nav/frames.csv" -- \
  "$nav" "${common[@]}" --gnss {gnss} --can-fd {can_fd} --vehicle "$out/vehicle.json" \
  --dbc "$out/vehicle.dbc" --fps $fps --duration $duration --out "$out/nav")
rc=$?
echo "$summary"
[ "$rc" -eq 0 ] || { echo "FAIL: berann-nav live exited $rc"; exit 1; }
csv="$out/nav/frames.csv"

# The frame log, by column name: tracking, on the circle, moving at the fed speed.
report=$(awk -F, -v R=$radius -v v=$speed -v can_stop=$can_stop -v gnss_stop=$gnss_stop \
  -v duration=$duration -v fps=$fps '
  function on_circle(e, n) { d = sqrt(e * e + (n - R) * (n - R)) - R; return d < 0 ? -d : d }
  function along(e, n) { return R * atan2(e, R - n) }
  NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
  {
    ++rows; t = $col["t_s"]; st = $col["pose"]; e = $col["pose_e_m"]; n = $col["pose_n_m"]
    last_t = t; last_st = st
    if (e == "") next
    if (!have) { have = 1; e0 = e; n0 = n }
    e1 = e; n1 = n
    if (st ~ /^tracking/ && t_track == "") t_track = t
    s = along(e, n)
    if (t_track != "" && t <= can_stop - 0.3) {  # both sources feeding
      if (on_circle(e, n) > max_off) max_off = on_circle(e, n)
      lag = v * t - s; if (lag < 0) lag = -lag; if (lag > max_lag) max_lag = lag
      if (s_prev != "" && s < s_prev - 0.3) backwards++
      s_fed_end = s
    }
    if (t <= gnss_stop) s_gnss_end = s
    s_prev = s; s_last = s; off_last = on_circle(e, n)
  }
  END {
    printf "rows=%d last_t=%.2f t_track=%s max_off=%.2f max_lag=%.2f backwards=%d ", \
      rows, last_t, t_track, max_off, max_lag, backwards
    printf "s_fed_end=%.1f s_gnss_end=%.1f s_last=%.1f off_last=%.2f last_status=%s ", \
      s_fed_end, s_gnss_end, s_last, off_last, last_st
    printf "travel=%.1f\n", sqrt((e1 - e0) ^ 2 + (n1 - n0) ^ 2)
    ok = 1
    if (rows < 0.4 * duration * fps || rows > duration * fps + 2) { print "frame count not paced at --fps"; ok = 0 }
    if (last_t < duration - 0.5 || last_t > duration + 0.2) { print "did not stop at --duration"; ok = 0 }
    if (t_track == "" || t_track > 2.5) { print "no tracking within 2.5 s"; ok = 0 }
    if (max_off > 1.5) { print "the displayed pose left the fed circle"; ok = 0 }
    if (max_lag > 5.0) { print "the displayed pose is not where the fed vehicle is"; ok = 0 }
    if (backwards > 0) { print "the displayed pose went backwards"; ok = 0 }
    if (s_fed_end < v * (can_stop - 0.3) - 3.0) { print "the displayed pose did not advance at the fed speed"; ok = 0 }
    if (s_last < s_gnss_end + 0.5 * v * (duration - gnss_stop - 0.5)) { print "no dead-reckoning after the devices vanished"; ok = 0 }
    if (off_last > 10.0) { print "dead-reckoning drifted off the circle"; ok = 0 }
    if (last_st !~ /^dead_reckoning/) { print "the pose should be dead_reckoning once GNSS is gone"; ok = 0 }
    exit ok ? 0 : 1
  }' "$csv") || bad "frames.csv: $report"
echo "$report"

# The summary: counters, each vanished device reported, the camera followed the pose.
want() { [[ "$summary" == *"$1"* ]] || bad "summary lacks '$1'"; }
want "bad sentences"
want " 1 bad sentences"
want "frames, 1 errors (stopped: read(can fd "
want "): end of stream)"
want "fixes, 1 bad sentences (stopped: read(/dev/pts/"
want "pose dead_reckoning"
travel=$(sed -n 's/.* travel=\([0-9.]*\)$/\1/p' <<< "$report")
# The camera moved with the vehicle and, at the end, still looks at it from behind (the
# follow placement is 160-420 m from its look-at point, blended by the view angle).
camera=$(sed -n 's/.*camera moved \([0-9.]*\) m since the first fix, the vehicle \([0-9.]*\) m ahead and \([0-9.]*\) deg off its axis.*/\1 \2 \3/p' <<< "$summary")
read -r moved ahead off_axis <<< "$camera"
awk -v m="${moved:-0}" -v a="${ahead:-0}" -v o="${off_axis:-180}" -v tr="${travel:-0}" \
  'BEGIN { exit !(tr > 50 && m > 0.8 * tr && a > 20 && a < 450 && o < 10) }' ||
  bad "the camera did not follow: it moved ${moved:-?} m while the pose moved ${travel:-?} m;" \
      "the vehicle is ${ahead:-?} m ahead, ${off_axis:-?} deg off its axis"

# Bad live options: one line naming what and where, exit 2.
expect() {  # expect MESSAGE_SUBSTRING ARGS...
  local msg=$1 err rc; shift
  err=$("$nav" "${common[@]}" --out "$out/err" "$@" 2>&1 >/dev/null); rc=$?
  if [ "$rc" -ne 2 ] || [[ "$err" != *"$msg"* ]]; then
    bad "berann-nav $*: exit $rc (want 2), stderr: $err (want: $msg)"
  else
    echo "ok: $msg"
  fi
}
veh=(--vehicle "$out/vehicle.json" --dbc "$out/vehicle.dbc")
expect "--drive replays a recording, --gnss/--gpsd/--can/--can-fd read live input: give one" \
  --drive "$out" --gnss /dev/null
expect "open(/nonexistent/ttyGNSS): No such file or directory" --gnss /nonexistent/ttyGNSS
expect "--vehicle and --dbc go together" --gnss /nonexistent/ttyGNSS --vehicle "$out/vehicle.json"
expect "CAN input needs --vehicle and --dbc" --can-fd 3
expect "--can-fd: fcntl(97, F_GETFL): Bad file descriptor" --can-fd 97 "${veh[@]}"
expect "--gpio-lines day_night=x: 'day_night=x': expected day_night=N, reverse=N or view=N" \
  --gnss /nonexistent/ttyGNSS --gpio-lines day_night=x
expect "/nonexistent/gpiochip9" --can-fd 7 "${veh[@]}" --gpio-chip /nonexistent/gpiochip9 \
  --gpio-lines view=1 7</dev/null
expect "nosuchcan0" --can nosuchcan0 "${veh[@]}"
expect "connect(127.0.0.1:1): Connection refused (is gpsd running?)" --gpsd 127.0.0.1:1
expect "--gpsd localhost:gps: expected HOST:PORT, HOST or :PORT" --gpsd localhost:gps
expect "--gnss /dev/null and --gpsd :2947: give one GNSS source" --gnss /dev/null --gpsd :2947
[ "$fail" -eq 0 ] && echo "nav live: ok"
exit $fail
