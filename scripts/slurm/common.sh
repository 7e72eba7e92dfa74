# shellcheck shell=bash
# Shared by submit-reference.sh and submit-converge.sh (sourced, not run): messages, paths,
# the per-output lock and the wait for the final job. Uses sbatch, squeue and (when the cluster
# keeps accounting) sacct; nothing else of Slurm.

die() {
  echo "$prog: $*" >&2
  exit 2
}

# An absolute path (the jobs run elsewhere, from another working directory).
absolute() {
  case $1 in
    /*) printf '%s\n' "$1" ;;
    *) printf '%s\n' "$PWD/$1" ;;
  esac
}

# A whole number >= $3, or die naming the option.
need_count() {
  if ! [[ $2 =~ ^[0-9]{1,9}$ ]] || ((10#$2 < $3)); then die "$1: '$2' is not a whole number >= $3"; fi
}

# The paprsek binary: --paprsek, else $PAPRSEK, else paprsek on PATH; absolute, executable.
find_binary() {
  local bin=${1:-${PAPRSEK:-}}
  if [[ -z $bin ]]; then
    bin=$(command -v paprsek) || die "no paprsek binary: pass --paprsek BIN (on a filesystem every node sees) or put paprsek on PATH"
  fi
  bin=$(absolute "$bin")
  [[ -x $bin ]] || die "--paprsek: $bin is not an executable file"
  printf '%s\n' "$bin"
}

# Refuses sbatch options the script sets itself.
check_sbatch_options() {
  local o
  for o in "$@"; do
    case $o in
      --array* | -a | --dependency* | -d | --output* | -o | --error* | -e | --open-mode* | --wait | -W)
        die "sbatch option $o is set by this script (the job array, its dependency and its logs)" ;;
    esac
  done
}

# Claims WORK (the folder of one output's parts and logs) for this submission. Refuses when
# another submission to the same output is being made right now, or when its jobs are still
# queued or running; a finished earlier submission's parts are kept and resumed, but only by
# the same command (SIGNATURE): a different one would mix renders of different settings.
claim_work_dir() {
  local work=$1 signature=$2 output=$3
  mkdir -p "$(dirname "$work")"
  if ! mkdir "$work.lock" 2>/dev/null; then
    die "another submission is writing $output right now ($work.lock exists; remove it if that submission died)"
  fi
  lock_dir=$work.lock
  trap 'rmdir "$lock_dir" 2>/dev/null || true' EXIT
  mkdir -p "$work/parts" "$work/logs"
  if [[ -f $work/jobs ]]; then
    local ids active
    ids=$(paste -sd, "$work/jobs")
    active=$(squeue -h -j "$ids" -o %i 2>/dev/null | sort -u | paste -sd ' ' || true)
    if [[ -n $active ]]; then
      die "$output is already being written by job(s) $ids (still queued or running: $active); wait for them, scancel them, or choose another -o"
    fi
  fi
  if [[ -f $work/signature ]] && [[ $(cat "$work/signature") != "$signature" ]]; then
    if compgen -G "$work/parts/*" >/dev/null; then
      die "$work holds the parts of a different submission (see $work/signature); remove that folder or choose another -o"
    fi
  fi
  printf '%s\n' "$signature" >"$work/signature"
  rm -f "$work/final.status" "$work/jobs"
}

# The job id from `sbatch --parsable` ("ID" or "ID;CLUSTER").
job_id() { printf '%s\n' "${1%%;*}"; }

# --wait: blocks until job $1 has left the queue; exits with the status its script wrote to
# $2, or 1 when it never ran (cancelled because a task it depends on failed).
wait_for() {
  local job=$1 status_file=$2 what=$3 logs=$4
  while squeue -h -j "$job" -o %i 2>/dev/null | grep -q .; do sleep "${PAPRSEK_SLURM_POLL:-5}"; done
  if [[ -f $status_file ]]; then
    local rc
    rc=$(cat "$status_file")
    echo "$prog: $what job $job finished with status $rc"
    exit "$rc"
  fi
  local state=""
  state=$(sacct -n -X -j "$job" -o State 2>/dev/null | head -1 | tr -d ' ' || true)
  echo "$prog: $what job $job ended without finishing${state:+ ($state)}: a task it waits for failed or was cancelled; see $logs" >&2
  exit 1
}
