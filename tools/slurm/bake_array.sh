#!/usr/bin/env bash
# Runs a planned bake's tile jobs as one Slurm job array, then merges their partial packs.
# Usage: tools/slurm/bake_array.sh BAKE PLAN_DIR PACK_OUT [sbatch args...]
#   BAKE      the berann-bake binary (a path every node sees, or a name on the nodes' PATH)
#   PLAN_DIR  written by `BAKE plan --jobs N --plan PLAN_DIR ...`; on a filesystem every node
#             shares: job I writes PLAN_DIR/job_I/, Slurm the log PLAN_DIR/slurm_<job>_<I>.log
#   PACK_OUT  the merged scene pack (`BAKE merge --plan PLAN_DIR --out PACK_OUT`)
#   sbatch args go to sbatch as they are, before --wrap (e.g. --partition=P --time=30 --mem=4G);
#   the array is 0-(N-1), N from PLAN_DIR/plan.json; BAKE_ARRAY_MAX_RUNNING=K runs at most K
#   tasks at once (--array=0-(N-1)%K).
# Submits `sbatch --array=0-(N-1) --wait`, each task running `BAKE job --plan PLAN_DIR --job
# $SLURM_ARRAY_TASK_ID` in the caller's working directory (--chdir), so relative paths in the
# plan resolve as they did for `BAKE plan`. Slurm must be configured for the caller (SLURM_CONF
# or the system's slurm.conf; tools/slurm/single_node.sh starts a private one-machine cluster).
# Exits non-zero naming the failed tasks and their logs if any task failed; the merge is then
# not run.
set -euo pipefail
me="bake_array.sh"
if [ $# -lt 3 ]; then
  echo "usage: $me BAKE PLAN_DIR PACK_OUT [sbatch args...]" >&2
  exit 2
fi
bake=$1 plan_arg=$2 pack=$3
shift 3
command -v sbatch >/dev/null 2>&1 || { echo "$me: sbatch not found (Slurm's client, package slurm-client)" >&2; exit 1; }
# A path to the binary (not a bare name on PATH) is made absolute: the tasks see the same cwd,
# but an absolute path reads plainly in the logs.
if [[ "$bake" == */* ]]; then
  [ -x "$bake" ] || { echo "$me: $bake is not an executable" >&2; exit 1; }
  bake="$(cd "$(dirname "$bake")" && pwd)/$(basename "$bake")"
fi
[ -f "$plan_arg/plan.json" ] || { echo "$me: $plan_arg/plan.json not found (write it with: $bake plan --jobs N --plan $plan_arg ...)" >&2; exit 1; }
plan=$(cd "$plan_arg" && pwd)

# The job count: the first `"jobs": N` line of the pretty-printed plan.
jobs=$(sed -n 's/^[[:space:]]*"jobs"[[:space:]]*:[[:space:]]*\([0-9][0-9]*\)[[:space:]]*,\{0,1\}[[:space:]]*$/\1/p' \
  "$plan/plan.json" | head -n 1)
if [ -z "$jobs" ] || [ "$jobs" -lt 1 ]; then
  echo "$me: $plan/plan.json has no \"jobs\": N line with N >= 1" >&2
  exit 1
fi
last=$((jobs - 1))
array="0-$last"
if [ -n "${BAKE_ARRAY_MAX_RUNNING:-}" ]; then
  [[ "$BAKE_ARRAY_MAX_RUNNING" =~ ^[1-9][0-9]*$ ]] ||
    { echo "$me: BAKE_ARRAY_MAX_RUNNING must be a positive count, not '$BAKE_ARRAY_MAX_RUNNING'" >&2; exit 1; }
  array="$array%$BAKE_ARRAY_MAX_RUNNING"
fi

# A word for sh (the --wrap script's shell): single-quoted, any ' inside closed and escaped.
sh_quote() { printf "'%s'" "${1//\'/\'\\\'\'}"; }
wrap="exec $(sh_quote "$bake") job --plan $(sh_quote "$plan") --job \"\$SLURM_ARRAY_TASK_ID\""

echo "$me: $jobs tasks (array $array), logs $plan/slurm_%A_%a.log" >&2
submitted=$(mktemp)
trap 'rm -f "$submitted"' EXIT
set +e
sbatch --array="$array" --wait --parsable --job-name=berann-bake --chdir="$PWD" \
  --output="$plan/slurm_%A_%a.log" "$@" --wrap="$wrap" >"$submitted"
sbatch_rc=$?
set -e
# --parsable prints "ID" or "ID;cluster".
array_id=$(sed -n '1{s/[;[:space:]].*//;p;}' "$submitted")
if ! [[ "$array_id" =~ ^[0-9]+$ ]]; then
  echo "$me: sbatch failed (exit $sbatch_rc) before it submitted the array" >&2
  exit 1
fi

# Which tasks failed: Slurm's own record of each task where it still has it (scontrol, for
# MinJobAge seconds after the end), and in any case each job's manifest, written last.
declare -A state=()
while read -r line; do
  [[ "$line" =~ ArrayTaskId=([0-9]+) ]] || continue
  id=${BASH_REMATCH[1]}
  [[ "$line" =~ JobState=([A-Z_]+) ]] && state[$id]=${BASH_REMATCH[1]}
  [[ "$line" =~ " ExitCode="([0-9:]+) ]] && state[$id]="${state[$id]:-?} exit ${BASH_REMATCH[1]}"
done < <(scontrol -o show job "$array_id" 2>/dev/null || true)

failed=()
for ((i = 0; i < jobs; i++)); do
  s=${state[$i]:-}
  log="$plan/slurm_${array_id}_$i.log"
  if [ -n "$s" ] && [[ "$s" != COMPLETED* ]]; then
    failed+=("$i")
    echo "$me: task $i: $s; log $log" >&2
    [ -f "$log" ] && tail -n 5 "$log" | sed "s/^/$me:   task $i: /" >&2
  elif [ ! -f "$plan/job_$i/job.json" ]; then
    failed+=("$i")
    echo "$me: task $i: ${s:-state unknown}, but $plan/job_$i/job.json is missing; log $log" >&2
    [ -f "$log" ] && tail -n 5 "$log" | sed "s/^/$me:   task $i: /" >&2
  fi
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "$me: array job $array_id: task(s) ${failed[*]} of 0-$last failed (logs: $plan/slurm_${array_id}_<task>.log); not merging" >&2
  exit 1
fi
if [ "$sbatch_rc" -ne 0 ]; then
  echo "$me: array job $array_id: every task's manifest is there, but sbatch --wait exited $sbatch_rc; not merging" >&2
  exit 1
fi
echo "$me: array job $array_id: all $jobs tasks done; merging into $pack" >&2
"$bake" merge --plan "$plan" --out "$pack"
