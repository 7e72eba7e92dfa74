#!/usr/bin/env bash
# scripts/slurm/ against a real Slurm: a private single-node cluster (tests/slurm/cluster.sh)
# runs a 4-task reference of the Cornell box, one task of which is requeued while it renders,
# and a 3-configuration convergence sweep; then the faults and bad input of docs/slurm.md.
# Asserts that the requeued task resumed from its last checkpoint, that the merged reference
# equals one process's render of the same samples and holds all of them, and that the sweep
# equals one-machine converge; prints the time, the work lost on the kill and the errors.
# Needs root (the daemons) and munge + slurm-wlm (scripts/install-deps.sh installs them):
# without them it skips (exit 77), except with CI=true, where it fails.
# Usage: slurm_test.sh PAPRSEK SOURCE_DIR
set -euo pipefail
P=$1
src=$2
t_start=$SECONDS
fail() { echo "FAIL: $*" >&2; exit 1; }
missing() {
  if [[ ${CI:-} == true ]]; then fail "$* (CI=true: scripts/install-deps.sh installs it)"; fi
  echo "SKIP: $*"
  exit 77
}
[[ $(id -u) -eq 0 ]] || { echo "SKIP: needs root (it starts munged, slurmctld and slurmd)"; exit 77; }
for tool in munged slurmctld slurmd sbatch squeue scontrol scancel sinfo; do
  command -v "$tool" >/dev/null || missing "no $tool (Debian packages munge, slurm-wlm)"
done
while read -r v; do unset "$v"; done < <(env | sed -n 's/^\(SLURM_[A-Z_]*\)=.*/\1/p')

dir=$(mktemp -d -t paprsek-slurm.XXXXXX)
# shellcheck source=cluster.sh
source "$src/tests/slurm/cluster.sh"
cleanup() {
  local rc=$? t0=$SECONDS
  cluster_stop || rc=1
  echo "cluster stopped in $((SECONDS - t0)) s; whole test $((SECONDS - t_start)) s"
  if ((rc != 0)) && [[ -d $dir/out ]]; then
    echo "---- logs of the failed run" >&2
    tail -n 30 "$dir"/out/*.slurm/logs/*.log "$dir/cluster/log/slurmctld.log" 2>/dev/null >&2 || true
  fi
  rm -rf "$dir"
  [[ ! -e $dir ]] || { echo "FAIL: $dir left behind" >&2; rc=1; }
  exit "$rc"
}
trap cleanup EXIT
cluster_start "$dir/cluster" || fail "could not start the cluster (logs above)"
echo "cluster up in $((SECONDS - t_start)) s: $(sinfo -h -o '%P %D %c %T')"
mkdir "$dir/out"
cd "$dir/out"
S=$src/scripts/slurm
scene=$src/assets/scenes/cornell-box.json
res=(--width 160 --height 120)
export PAPRSEK_SLURM_POLL=0.5
state() { squeue -h -j "$1" -o %T 2>/dev/null | head -1; }

# ---- Bad input: refused before anything is queued.
expect_refusal() {  # message, command...
  local msg=$1
  shift
  if "$@" >err.txt 2>&1; then fail "accepted: $*"; fi
  grep -qF -- "$msg" err.txt || fail "unclear message for $*: $(cat err.txt)"
}
expect_refusal "--jobs: '0' is not a whole number >= 1" \
  "$S/submit-reference.sh" "$scene" --spp 8 --jobs 0 -o bad.exr --paprsek "$P"
expect_refusal "--jobs 9 is more than --spp 8" \
  "$S/submit-reference.sh" "$scene" --spp 8 --jobs 9 -o bad.exr --paprsek "$P"
expect_refusal "scene $dir/out/nothing.json does not exist" \
  "$S/submit-reference.sh" nothing.json --spp 8 --jobs 2 -o bad.exr --paprsek "$P"
expect_refusal "--paprsek: $dir/out/nothing is not an executable file" \
  "$S/submit-reference.sh" "$scene" --spp 8 --jobs 2 -o bad.exr --paprsek nothing
expect_refusal "--direct: " \
  "$S/submit-reference.sh" "$scene" --spp 8 --jobs 2 -o bad.exr --paprsek "$P" --flags "--direct fast"
expect_refusal "sbatch option --array=0-3 is set by this script" \
  "$S/submit-reference.sh" "$scene" --spp 8 --jobs 2 -o bad.exr --paprsek "$P" --array=0-3
expect_refusal "--ref $dir/out/none.exr does not exist" \
  "$S/submit-converge.sh" "$scene" --ref none.exr --spp 4 --config direct=mis -o bad --paprsek "$P"
touch empty.exr
expect_refusal "--config 'direct=fast': paprsek refused it" \
  "$S/submit-converge.sh" "$scene" --ref empty.exr --spp 4 --config direct=fast -o bad --paprsek "$P"
expect_refusal "no --config" \
  "$S/submit-converge.sh" "$scene" --ref empty.exr --spp 4 -o bad --paprsek "$P"
[[ -z $(squeue -h -o %i) ]] || fail "a refused submission queued jobs: $(squeue)"

# ---- The reference: 4 tasks of 256 spp, a checkpoint every 16 spp, 1 CPU (thread) each.
spp=1024 jobs=4 checkpoint=16
t_ref=$SECONDS
"$S/submit-reference.sh" "$scene" --spp $spp --jobs $jobs --checkpoint $checkpoint -o ref.exr \
  --paprsek "$P" --flags "${res[*]}" --wait >submit.txt 2>&1 &
submitter=$!
for ((i = 0; i < 100; ++i)); do
  grep -q '^merge job' submit.txt && break
  sleep 0.1
done
cat submit.txt
array=$(sed -n 's/^array job: \([0-9]*\) .*/\1/p' submit.txt)
merge=$(sed -n 's/^merge job: \([0-9]*\) .*/\1/p' submit.txt)
[[ -n $array && -n $merge ]] || fail "no job ids printed: $(cat submit.txt)"

# A second submission to the same output is refused while the first one's jobs are queued.
expect_refusal "ref.exr is already being written by job(s) $array,$merge" \
  "$S/submit-reference.sh" "$scene" --spp $spp --jobs $jobs -o ref.exr --paprsek "$P" --flags "${res[*]}"

# Task 0: once it has written two checkpoints (and is still rendering), requeue it, as a
# preemption would. The work the kill loses: the time from its last checkpoint to the moment
# its process died (Slurm signals it a little after scontrol returns).
log0=ref.slurm/logs/part-0.log part0=ref.slurm/parts/part-0.exr
mtimes=()
for ((i = 0; i < 600; ++i)); do
  if [[ -f $part0 ]]; then
    m=$(stat -c %.3Y "$part0")
    [[ ${#mtimes[@]} -gt 0 && ${mtimes[-1]} == "$m" ]] || mtimes+=("$m")
  fi
  ((${#mtimes[@]} >= 2)) && break
  sleep 0.02
done
((${#mtimes[@]} >= 2)) || fail "task 0 wrote no checkpoints: $(cat "$log0" 2>/dev/null)"
[[ $(state "${array}_0") == RUNNING ]] || fail "task 0 is not running any more (state $(state "${array}_0")): the render is too short to kill"
# The process that renders task 0 (its command line names its part file; a lookup only).
renderer=$(pgrep -f -- "-o $dir/out/$part0" | head -1 || true)
[[ -n $renderer ]] || fail "no paprsek process of task 0 found"
# Half-way to its next checkpoint, as a preemption at a random moment would on average.
sleep "$(awk -v a="${mtimes[0]}" -v b="${mtimes[1]}" 'BEGIN { printf "%.3f", (b - a) / 2 }')"
echo "task 0 (pid $renderer) has written ${#mtimes[@]} checkpoints at $((SECONDS - t_ref)) s; requeueing it"
scontrol requeue "${array}_0"
# Running until it is gone or a zombie (dead, not yet reaped).
alive() { [[ -r /proc/$1/stat ]] && [[ $(awk '{ print $3 }' "/proc/$1/stat" 2>/dev/null) != Z ]]; }
for ((i = 0; i < 4000; ++i)); do
  alive "$renderer" || break
  sleep 0.01
done
t_dead=$(date +%s.%N)
alive "$renderer" && fail "task 0's paprsek (pid $renderer) outlived the requeue"
last_ckpt=$(grep -c '^checkpoint' "$log0")
last_end=$(grep '^checkpoint' "$log0" | tail -1 | sed -n 's/.*samples [0-9]*\.\.\([0-9]*\) .*/\1/p')
t_last=$(stat -c %.3Y "$part0")
# Slurm holds a requeued job back (BeginTime, two minutes here); the test does not wait.
for ((i = 0; i < 100; ++i)); do
  [[ $(state "${array}_0") == PENDING ]] && scontrol update JobId="${array}_0" StartTime=now 2>/dev/null && break
  sleep 0.1
done
period=$(awk -v a="${mtimes[0]}" -v b="${mtimes[1]}" 'BEGIN { printf "%.3f", b - a }')
lost=$(awk -v k="$t_dead" -v l="$t_last" 'BEGIN { printf "%.3f", k - l }')
echo "requeued task 0; its process died $lost s after its checkpoint $last_ckpt (samples 0..$last_end); checkpoints every $period s ($checkpoint spp)"

rc=0
wait "$submitter" || rc=$?
cat submit.txt
((rc == 0)) || fail "the merge job failed (status $rc)"
t_ref=$((SECONDS - t_ref))
cat "$log0"
grep -q "restart 1" "$log0" || fail "task 0 was not requeued (no restart 1 in its log)"
resumed=$(sed -n 's/^resuming .* at sample \([0-9]*\) of 0\.\.256$/\1/p' "$log0")
[[ -n $resumed ]] || fail "task 0 did not resume from its checkpoint (no 'resuming' line)"
# It resumed from the last checkpoint written before the kill.
((resumed == last_end + 1)) ||
  fail "task 0 resumed at sample $resumed, not after its last checkpoint (sample $last_end)"
# So the samples lost are those after that checkpoint, fewer than one checkpoint's (the next
# one was not written); in time, the wall time from that checkpoint to the process's death
# (which includes Slurm's signalling and, on a loaded machine, a slower interval than the one
# measured: hence the factor 2).
awk -v l="$lost" -v p="$period" 'BEGIN { exit !(l <= 2 * p) }' ||
  fail "the kill lost $lost s of work, more than one checkpoint ($period s)"
grep -q "merged 4 renders: $spp spp (samples 0:0+$spp)" ref.slurm/logs/merge.log ||
  fail "merge: $(cat ref.slurm/logs/merge.log)"
[[ -s ref.exr && -s ref.png ]] || fail "no ref.exr / ref.png"

# The same samples in one process (2 threads): equal to float rounding.
"$P" render "$scene" "${res[@]}" --spp $spp --threads 2 -o single.exr --quiet
cmp_out=$("$P" compare ref.exr single.exr)
mse=$(awk '$1 == "MSE" { print $2 }' <<<"$cmp_out")
relmse=$(awk '$1 == "relMSE" { print $2 }' <<<"$cmp_out")
awk -v m="$relmse" 'BEGIN { exit !(m < 1e-10) }' || fail "merged reference differs: $cmp_out"
echo "merged reference against one process: MSE $mse, relMSE $relmse"

# ---- The sweep: 3 configurations at 32 spp, one per task, against one-machine converge.
configs=(--config 'direct=mis survival=rr-albedo' --config 'direct=bsdf' --config 'direct=light')
t_sweep=$SECONDS
"$S/submit-converge.sh" "$scene" --ref ref.exr --spp 32 "${configs[@]}" -o sweep \
  --paprsek "$P" --flags "${res[*]}" --wait || fail "the sweep failed"
t_sweep=$((SECONDS - t_sweep))
for f in sweep.csv sweep.md sweep.gp sweep.png; do [[ -s $f ]] || fail "the sweep wrote no $f"; done
"$P" converge "$scene" --ref ref.exr --spp 32 "${configs[@]}" "${res[@]}" --threads 1 -o local \
  --quiet >/dev/null
cut -d, -f1,3- sweep.csv >a.txt
cut -d, -f1,3- local.csv >b.txt
cmp -s a.txt b.txt || fail "the sweep's errors differ from one machine's: $(diff a.txt b.txt)"
[[ $(wc -l <a.txt) -eq 19 ]] || fail "expected 3 x 6 points: $(cat a.txt)"
[[ $(head -1 sweep.md) == "$(head -1 local.md)" ]] || fail "table headers differ"
# The table's error columns (configuration, spp, relMSE, MSE, relAE, NaN/Inf, relMSE x spp).
cols() { awk -F '|' '/^\| `/ { print $2 $3 $5 $6 $7 $8 $9 }' "$1" | sort; }
[[ $(cols sweep.md) == "$(cols local.md)" ]] || fail "tables differ: $(cols sweep.md) / $(cols local.md)"
echo "sweep: $(($(wc -l <a.txt) - 1)) points equal to one-machine converge"

# ---- Faults on the node: the scene or the binary gone after submission (held jobs).
cp "$scene" gone.json
cp "$P" paprsek-copy
"$S/submit-reference.sh" gone.json --spp 4 --jobs 2 -o gone.exr --paprsek "$P" \
  --flags "${res[*]}" --hold --wait >gone.txt 2>&1 &
waiter=$!
for ((i = 0; i < 100; ++i)); do
  grep -q '^merge job' gone.txt && break
  sleep 0.1
done
"$S/submit-reference.sh" "$scene" --spp 4 --jobs 1 -o nobin.exr --paprsek "$dir/out/paprsek-copy" \
  --flags "${res[*]}" --hold >/dev/null
rm gone.json paprsek-copy
ids=$(cat gone.slurm/jobs nobin.slurm/jobs | paste -sd,)
scontrol release "$ids"
for ((i = 0; i < 300; ++i)); do
  [[ -z $(squeue -h -j "$ids" -o %i 2>/dev/null) ]] && break
  sleep 0.1
done
[[ -z $(squeue -h -j "$ids" -o %i 2>/dev/null) ]] || fail "jobs left: $(squeue)"
rc=0
wait "$waiter" || rc=$?
((rc == 1)) || fail "--wait exited with $rc after the tasks failed: $(cat gone.txt)"
grep -q "merge job [0-9]* ended without finishing: a task it waits for failed" gone.txt ||
  fail "--wait: $(cat gone.txt)"
grep -q "error: scene $dir/out/gone.json is missing on node" gone.slurm/logs/part-0.log ||
  fail "task log: $(cat gone.slurm/logs/part-0.log)"
grep -q "error: paprsek binary $dir/out/paprsek-copy is missing or not executable on node" \
  nobin.slurm/logs/part-0.log || fail "task log: $(cat nobin.slurm/logs/part-0.log)"
[[ ! -e gone.exr && ! -e nobin.exr && ! -e gone.slurm/final.status ]] ||
  fail "a merge ran over failed tasks"
# The merge, run by hand over what there is, names the missing samples.
if "$P" merge --expect "$(cat ref.slurm/range)" "$part0" -o x.exr 2>err.txt; then fail "merged"; fi
grep -q "samples 0:256+768 are missing" err.txt || fail "merge message: $(cat err.txt)"

t_total=$((SECONDS - t_start))
echo "slurm test: reference $t_ref s, sweep $t_sweep s, whole test $t_total s"
echo "work lost on the kill: $lost s after the last checkpoint, resumed at sample $resumed (< $checkpoint spp lost of task 0's 256; a checkpoint every $period s)"
((t_total < 180)) || fail "took $t_total s, more than 3 minutes"
echo "slurm: ok"
