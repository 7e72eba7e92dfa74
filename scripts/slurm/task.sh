#!/usr/bin/env bash
# The batch script of every job submit-reference.sh and submit-converge.sh submit (Slurm runs a
# copy of it on the node; everything it names must be on a filesystem the nodes share).
#   task.sh reference-part  BIN WORK SCENE SPP JOBS CHECKPOINT [paprsek flags...]
#   task.sh reference-merge BIN WORK OUT.exr JOBS RANGE
#   task.sh converge-part   BIN WORK SCENE REF [paprsek converge arguments...]
#   task.sh converge-combine BIN WORK PREFIX CONFIGS
# A part job's index is SLURM_ARRAY_TASK_ID. The final jobs write their exit status to
# WORK/final.status (for --wait). Every line this script prints starts with "[task]".
set -uo pipefail
mode=$1 bin=$2 work=$3
shift 3
node=$(hostname -s 2>/dev/null || hostname)
say() { echo "[task] $*"; }
fail() {
  say "error: $*"
  exit 1
}
need_file() {  # what, path
  [[ -f $2 ]] || fail "$1 $2 is missing on node $node (it must be on a filesystem every node sees)"
}
# Threads: the CPUs Slurm gave the task, unless the flags name them.
threads_for() {
  local a
  for a in "$@"; do [[ $a == --threads ]] && return; done
  echo "--threads ${SLURM_CPUS_PER_TASK:-1}"
}
finish() {  # the final job's status, for submit-*.sh --wait
  echo "$1" >"$work/final.status"
  exit "$1"
}

say "$mode ${SLURM_ARRAY_TASK_ID:+task $SLURM_ARRAY_TASK_ID }job ${SLURM_JOB_ID:-?} on $node," \
  "start $(date -u +%Y-%m-%dT%H:%M:%SZ), restart ${SLURM_RESTART_COUNT:-0}"
[[ -x $bin ]] || fail "paprsek binary $bin is missing or not executable on node $node (it must be on a filesystem every node sees)"

case $mode in
  reference-part)
    scene=$1 spp=$2 jobs=$3 checkpoint=$4
    shift 4
    need_file scene "$scene"
    job=${SLURM_ARRAY_TASK_ID:?not run as a job array task}
    # shellcheck disable=SC2046  # threads_for prints two words
    "$bin" reference "$scene" --spp "$spp" --jobs "$jobs" --job "$job" --checkpoint "$checkpoint" \
      --resume $(threads_for "$@") "$@" -o "$work/parts/part-$job.exr"
    rc=$?
    say "end $(date -u +%Y-%m-%dT%H:%M:%SZ), status $rc"
    exit "$rc"
    ;;
  reference-merge)
    out=$1 jobs=$2 range=$3
    parts=()
    for ((j = 0; j < jobs; ++j)); do
      if [[ -f $work/parts/part-$j.exr ]]; then
        parts+=("$work/parts/part-$j.exr")
      else
        say "no part of job $j ($work/parts/part-$j.exr): see $work/logs/part-$j.log"
      fi
    done
    ((${#parts[@]})) || { say "error: no parts at all"; finish 1; }
    # --expect refuses an incomplete set, naming the missing samples.
    "$bin" merge --expect "$range" "${parts[@]}" -o "$out"
    finish $?
    ;;
  converge-part)
    scene=$1 ref=$2
    shift 2
    need_file scene "$scene"
    need_file reference "$ref"
    index=${SLURM_ARRAY_TASK_ID:?not run as a job array task}
    # shellcheck disable=SC2046
    "$bin" converge "$scene" --ref "$ref" $(threads_for "$@") "$@" --only "$index" \
      -o "$work/parts/converge"
    rc=$?
    say "end $(date -u +%Y-%m-%dT%H:%M:%SZ), status $rc"
    exit "$rc"
    ;;
  converge-combine)
    prefix=$1 configs=$2
    parts=()
    for ((i = 0; i < configs; ++i)); do
      if [[ -f $work/parts/converge.part-$i.json ]]; then
        parts+=("$work/parts/converge.part-$i.json")
      else
        say "no part of configuration $i: see $work/logs/config-$i.log"
      fi
    done
    ((${#parts[@]})) || { say "error: no parts at all"; finish 1; }
    # Names the missing configurations, if any, and writes nothing then.
    "$bin" converge --combine "${parts[@]}" -o "$prefix"
    finish $?
    ;;
  *) fail "unknown mode '$mode'" ;;
esac
