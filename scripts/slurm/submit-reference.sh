#!/usr/bin/env bash
# A reference as a Slurm job array (docs/slurm.md):
#   submit-reference.sh SCENE --spp N --jobs K -o REF.exr [--checkpoint C] [--paprsek BIN]
#                       [--flags 'paprsek settings flags'] [--wait] [sbatch options...]
# submits K tasks, task J rendering job J's share of the N samples (paprsek reference --job J
# --jobs K) with a checkpoint every C spp (default: its share / 8) into REF.slurm/parts/
# part-J.exr, requeueable (--requeue; a requeued task resumes from its checkpoint with
# --resume), and a merge job that runs when every task succeeded (--dependency=afterok) and
# writes REF.exr and REF.png, refusing a set that lacks samples. Logs: REF.slurm/logs/. Prints
# the two job ids; --wait then blocks until the merge is done and exits with its status.
# Every other option goes to sbatch unchanged (e.g. --partition p --cpus-per-task 8 --time 4:00:00).
set -euo pipefail
prog=submit-reference
here=$(cd "$(dirname "$0")" && pwd)
# shellcheck source=common.sh
source "$here/common.sh"

usage="usage: $0 SCENE --spp N --jobs K -o REF.exr [--checkpoint C] [--paprsek BIN] [--flags '...'] [--wait] [sbatch options...]"
(($#)) || die "$usage"
[[ $1 != -* ]] || die "the first argument is the scene file. $usage"
scene=$(absolute "$1")
shift
spp="" jobs="" out="" checkpoint="" bin="" flags="" wait=0 sbatch_opts=()
while (($#)); do
  case $1 in
    --spp | --jobs | -o | --output | --checkpoint | --paprsek | --flags)
      (($# >= 2)) || die "$1 needs a value"
      case $1 in
        --spp) spp=$2 ;;
        --jobs) jobs=$2 ;;
        -o | --output) out=$2 ;;
        --checkpoint) checkpoint=$2 ;;
        --paprsek) bin=$2 ;;
        --flags) flags=$2 ;;
      esac
      shift 2 ;;
    --wait) wait=1; shift ;;
    *) sbatch_opts+=("$1"); shift ;;
  esac
done
[[ -n $spp ]] || die "--spp N is missing (the total of all tasks). $usage"
[[ -n $jobs ]] || die "--jobs K is missing. $usage"
[[ -n $out ]] || die "-o REF.exr is missing. $usage"
need_count --spp "$spp" 1
need_count --jobs "$jobs" 1
((jobs <= spp)) || die "--jobs $jobs is more than --spp $spp: some tasks would have no samples"
if [[ -n $checkpoint ]]; then need_count --checkpoint "$checkpoint" 1; fi
checkpoint=${checkpoint:-$(((spp / jobs + 7) / 8))}
[[ $out == *.exr ]] || die "-o $out: the output must end in .exr"
check_sbatch_options "${sbatch_opts[@]}"
[[ -f $scene ]] || die "scene $scene does not exist (it must be on a filesystem every node sees)"
bin=$(find_binary "$bin")
out=$(absolute "$out")
[[ -d $(dirname "$out") ]] || die "-o $out: folder $(dirname "$out") does not exist"
read -r -a flag_words <<<"$flags"

# The whole range of samples, from paprsek itself (it checks the flags and the scene before
# anything is queued); the merge refuses a set of parts that lacks some of them.
range=$("$bin" reference "$scene" --spp "$spp" "${flag_words[@]}" --print-range) ||
  die "paprsek refused the scene or the flags (above)"

work=${out%.exr}.slurm
claim_work_dir "$work" "reference $scene --spp $spp --jobs $jobs --checkpoint $checkpoint $flags" "$out"
printf '%s\n' "$range" >"$work/range"

array=$(job_id "$(sbatch --parsable --array=0-$((jobs - 1)) --requeue --open-mode=append \
  --job-name=paprsek-ref --output="$work/logs/part-%a.log" "${sbatch_opts[@]}" \
  "$here/task.sh" reference-part "$bin" "$work" "$scene" "$spp" "$jobs" "$checkpoint" \
  "${flag_words[@]}")")
echo "$array" >>"$work/jobs"
merge=$(job_id "$(sbatch --parsable --dependency=afterok:"$array" --kill-on-invalid-dep=yes \
  --job-name=paprsek-merge --output="$work/logs/merge.log" "${sbatch_opts[@]}" \
  "$here/task.sh" reference-merge "$bin" "$work" "$out" "$jobs" "$range")")
echo "$merge" >>"$work/jobs"
echo "array job: $array ($jobs tasks, samples $range, checkpoint every $checkpoint spp)"
echo "merge job: $merge (writes $out)"
echo "logs: $work/logs/   watch: squeue -j $array,$merge"
rmdir "$lock_dir"
trap - EXIT
if ((wait)); then wait_for "$merge" "$work/final.status" merge "$work/logs/"; fi
