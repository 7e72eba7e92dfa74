#!/usr/bin/env bash
# A convergence sweep as a Slurm job array (docs/slurm.md):
#   submit-converge.sh SCENE --ref REF.exr (--time S | --spp N) --config '...' [--config ...]
#                      -o PREFIX [--paprsek BIN] [--flags 'settings flags for all']
#                      [--wait] [sbatch options...]
# submits one task per configuration (paprsek converge ... --only I, writing PREFIX.slurm/
# parts/converge.part-I.json) and a job that runs when all succeeded (--dependency=afterok) and
# combines them (paprsek converge --combine) into what one-machine converge writes: PREFIX.csv,
# PREFIX.md, PREFIX.gp and PREFIX.png. Logs: PREFIX.slurm/logs/. Prints the two job ids; --wait
# blocks until the combine job is done and exits with its status. Other options go to sbatch.
set -euo pipefail
prog=submit-converge
here=$(cd "$(dirname "$0")" && pwd)
# shellcheck source=common.sh
source "$here/common.sh"

usage="usage: $0 SCENE --ref REF.exr (--time S | --spp N) --config '...' [--config ...] -o PREFIX [--paprsek BIN] [--flags '...'] [--wait] [sbatch options...]"
(($#)) || die "$usage"
[[ $1 != -* ]] || die "the first argument is the scene file. $usage"
scene=$(absolute "$1")
shift
ref="" time="" spp="" prefix="" bin="" flags="" wait=0 configs=() sbatch_opts=()
while (($#)); do
  case $1 in
    --ref | --time | --spp | -o | --output | --paprsek | --flags | --config)
      (($# >= 2)) || die "$1 needs a value"
      case $1 in
        --ref) ref=$2 ;;
        --time) time=$2 ;;
        --spp) spp=$2 ;;
        -o | --output) prefix=$2 ;;
        --paprsek) bin=$2 ;;
        --flags) flags=$2 ;;
        --config) configs+=("$2") ;;
      esac
      shift 2 ;;
    --wait) wait=1; shift ;;
    *) sbatch_opts+=("$1"); shift ;;
  esac
done
[[ -n $ref ]] || die "--ref REF.exr is missing. $usage"
[[ -n $time || -n $spp ]] || die "--time S or --spp N is missing (per configuration). $usage"
[[ -n $prefix ]] || die "-o PREFIX is missing. $usage"
((${#configs[@]})) || die "no --config: give one per configuration. $usage"
if [[ -n $spp ]]; then need_count --spp "$spp" 1; fi
if [[ -n $time ]]; then
  [[ $time =~ ^[0-9]*\.?[0-9]+$ ]] || die "--time: '$time' is not a number of seconds"
fi
check_sbatch_options "${sbatch_opts[@]}"
[[ -f $scene ]] || die "scene $scene does not exist (it must be on a filesystem every node sees)"
ref=$(absolute "$ref")
[[ -f $ref ]] || die "--ref $ref does not exist"
bin=$(find_binary "$bin")
prefix=$(absolute "$prefix")
[[ -d $(dirname "$prefix") ]] || die "-o $prefix: folder $(dirname "$prefix") does not exist"
read -r -a flag_words <<<"$flags"
# paprsek itself checks the scene, the flags and every configuration (as settings flags:
# 'direct=mis' is --direct mis) before anything is queued.
for c in "${configs[@]}"; do
  words=()
  for kv in $c; do words+=("--${kv%%=*}" "${kv#*=}"); done
  "$bin" reference "$scene" --spp 1 "${flag_words[@]}" "${words[@]}" --print-range >/dev/null ||
    die "--config '$c': paprsek refused it or the scene or the flags (above)"
done
args=(${time:+--time "$time"} ${spp:+--spp "$spp"} "${flag_words[@]}")
for c in "${configs[@]}"; do args+=(--config "$c"); done

work=$prefix.slurm
claim_work_dir "$work" "converge $scene --ref $ref ${args[*]}" "$prefix"
n=${#configs[@]}
array=$(job_id "$(sbatch --parsable --array=0-$((n - 1)) --requeue --open-mode=append \
  --job-name=paprsek-conv --output="$work/logs/config-%a.log" "${sbatch_opts[@]}" \
  "$here/task.sh" converge-part "$bin" "$work" "$scene" "$ref" "${args[@]}")")
echo "$array" >>"$work/jobs"
combine=$(job_id "$(sbatch --parsable --dependency=afterok:"$array" --kill-on-invalid-dep=yes \
  --job-name=paprsek-combine --output="$work/logs/combine.log" "${sbatch_opts[@]}" \
  "$here/task.sh" converge-combine "$bin" "$work" "$prefix" "$n")")
echo "$combine" >>"$work/jobs"
echo "array job: $array ($n configurations)"
echo "combine job: $combine (writes $prefix.csv, .md, .gp, .png)"
echo "logs: $work/logs/   watch: squeue -j $array,$combine"
rmdir "$lock_dir"
trap - EXIT
if ((wait)); then wait_for "$combine" "$work/final.status" combine "$work/logs/"; fi
