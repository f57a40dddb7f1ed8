#!/usr/bin/env bash
# A bake split into 4 tile jobs run as a real Slurm job array (tools/slurm/single_node.sh: munged,
# slurmctld and slurmd on this machine; tools/slurm/bake_array.sh: the shipped runner) merges
# into the very pack a single-process bake writes, byte for byte. Then the bad inputs: a task
# that fails stops the runner before the merge, naming the task; a job's missing manifest makes
# the merge refuse, naming the job, unless --allow-missing, which lists it missing.
# Usage: tests/tools/bake_slurm.sh BERANN_BAKE OUTDIR SOURCE_DIR
# Exit 77 (skipped) where the Slurm/munge programs are absent or this is not root.
set -euo pipefail
me="bake_slurm.sh"
bake=$1 out=$2 src=$3
bake=$(cd "$(dirname "$bake")" && pwd)/$(basename "$bake")
src=$(cd "$src" && pwd)
mkdir -p "$out"
out=$(cd "$out" && pwd)
node="$src/tools/slurm/single_node.sh"
runner="$src/tools/slurm/bake_array.sh"
fail() { echo "$me: FAIL: $*" >&2; exit 1; }

# A cluster an interrupted run left in OUTDIR goes first (it holds files there).
if [ -d "$out/slurm/run" ]; then "$node" stop "$out/slurm" >/dev/null 2>&1 || true; fi
rm -rf "$out"
mkdir -p "$out"

set +e
exports=$("$node" start "$out/slurm")
rc=$?
set -e
if [ "$rc" -eq 77 ]; then
  echo "$me: skipped: no private Slurm cluster here (see the line above)" >&2
  exit 77
fi
trap '"$node" stop "$out/slurm" >/dev/null 2>&1 || true' EXIT
[ "$rc" -eq 0 ] || fail "single_node.sh start exited $rc"
[[ "$exports" =~ ^export\ SLURM_CONF=(.+)$ ]] || fail "single_node.sh start printed '$exports', not export SLURM_CONF=..."
eval "$exports"
echo "$me: SLURM_CONF=$SLURM_CONF" >&2

# The default city (routes/default/bake_default_scene.sh), baked from the source tree: the
# shipped presets are read relative to it. 3000 buildings give ~440 tiles: ~110 a job.
cd "$src"
"$bake" synth --out "$out/sources" --seed 1 --buildings 3000 >/dev/null
inputs=(--osm "$out/sources/city.osm" --dem "$out/sources/N43E006.hgt"
        --route "$out/sources/route.gpx" --corridor-m 2000)
t0=$SECONDS
"$bake" "${inputs[@]}" --out "$out/single" >"$out/single.log" 2>&1 ||
  { tail -n 5 "$out/single.log" >&2; fail "the single-process bake failed (log $out/single.log)"; }
echo "$me: single-process bake: $((SECONDS - t0)) s" >&2

"$bake" plan --jobs 4 --plan "$out/plan" "${inputs[@]}" >"$out/plan.log" 2>&1 ||
  { tail -n 5 "$out/plan.log" >&2; fail "berann-bake plan --jobs 4 failed (log $out/plan.log)"; }
grep -Eq '^[[:space:]]*"jobs"[[:space:]]*:[[:space:]]*4,?[[:space:]]*$' "$out/plan/plan.json" ||
  fail "$out/plan/plan.json has no \"jobs\": 4 line"

t0=$SECONDS
"$runner" "$bake" "$out/plan" "$out/merged" || fail "bake_array.sh failed"
echo "$me: 4 jobs on Slurm and the merge: $((SECONDS - t0)) s" >&2

# Slurm ran every task (its log per task), and each job baked real tiles, several of them.
for i in 0 1 2 3; do
  compgen -G "$out/plan/slurm_*_$i.log" >/dev/null || fail "no Slurm log of task $i in $out/plan"
  [ -f "$out/plan/job_$i/job.json" ] || fail "job $i wrote no manifest"
  n=$(find "$out/plan/job_$i" -name '*.drc' | wc -l)
  [ "$n" -ge 2 ] || fail "job $i baked $n tiles; the test wants several a job"
done
tiles=$(find "$out/single/tiles" -name '*.drc' | wc -l)
[ "$tiles" -ge 8 ] || fail "the single bake has only $tiles tiles: not a multi-tile city"
diff -r "$out/single" "$out/merged" >"$out/diff.txt" 2>&1 ||
  { head -n 20 "$out/diff.txt" >&2; fail "the merged pack differs from the single-process bake ($out/diff.txt)"; }
echo "$me: the merged pack equals the single-process bake ($tiles tiles, every file)" >&2

# A task that fails: the runner names it, points at its log, and does not merge. (The other
# tasks of this stand-in do nothing: their manifests are there from the run above.)
cat >"$out/failing_bake" <<EOF
#!/bin/sh
# berann-bake, but job 1 fails; the other jobs are already baked.
if [ "\$1" = job ]; then
  if [ "\$5" = 1 ]; then echo "failing_bake: job 1 fails on purpose" >&2; exit 3; fi
  exit 0
fi
exec $(printf '%q' "$bake") "\$@"
EOF
chmod +x "$out/failing_bake"
set +e
"$runner" "$out/failing_bake" "$out/plan" "$out/merged_failing" 2>"$out/failing.err"
rc=$?
set -e
cat "$out/failing.err" >&2
[ "$rc" -ne 0 ] || fail "bake_array.sh succeeded although task 1 failed"
grep -q "task(s) 1 of 0-3 failed" "$out/failing.err" || fail "bake_array.sh did not name task 1 as the failed one"
grep -Eq "task 1: .*log $out/plan/slurm_[0-9]+_1\.log" "$out/failing.err" || fail "bake_array.sh did not point at task 1's log"
grep -q "job 1 fails on purpose" "$out/failing.err" || fail "bake_array.sh did not show the end of task 1's log"
[ ! -e "$out/merged_failing" ] || fail "bake_array.sh merged although task 1 failed"

# A job's manifest missing: the merge refuses, naming the job; --allow-missing lists it missing.
rm "$out/plan/job_2/job.json"
names_job2='jobs?[^0-9a-z]*2([^0-9]|$)'
set +e
"$bake" merge --plan "$out/plan" --out "$out/merged_missing" >"$out/missing.out" 2>&1
rc=$?
set -e
cat "$out/missing.out" >&2
[ "$rc" -eq 1 ] || fail "merge with job 2's manifest missing exited $rc, not 1"
grep -Eiq "$names_job2" "$out/missing.out" || fail "merge's refusal does not name job 2"
set +e
"$bake" merge --plan "$out/plan" --out "$out/merged_partial" --allow-missing >"$out/partial.out" 2>&1
rc=$?
set -e
cat "$out/partial.out" >&2
[ "$rc" -eq 0 ] || fail "merge --allow-missing exited $rc"
# A line that says missing and names job 2, before the word ("job 2 missing") or after it
# ("missing jobs: 2").
if ! grep -i "missing" "$out/partial.out" | grep -Eiq "$names_job2|missing.*[^0-9]2([^0-9]|$)"; then
  fail "merge --allow-missing does not list job 2 missing"
fi
[ -f "$out/merged_partial/scene.json" ] || fail "merge --allow-missing wrote no scene.json"
echo "$me: ok ($SECONDS s)"
