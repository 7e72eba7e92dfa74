#!/usr/bin/env bash
# The README's test command (what CI runs): installs what is missing, then builds and runs
#   release  the whole suite, Release build (build/)
#            (with the `slurm` test: scripts/slurm/ on a private Slurm cluster, tests/slurm/)
#   asan     the whole suite but `slurm` under AddressSanitizer + UndefinedBehaviorSanitizer (build-asan/)
#   tsan     the concurrency-labelled suites under ThreadSanitizer (build-tsan/)
#   fuzz     the libFuzzer targets, a bounded number of executions each (in build-asan/)
# and prints, per stage, its time and how many of its tests passed, failed and were skipped
# (with the skipped tests' names), then one closing line "N passed, M failed" over distinct
# tests: a test that runs in several stages (release and asan run the same suite, tsan part
# of it again) counts once; it failed if it failed in any stage, passed if it passed in one
# and failed in none. A test skipped in every stage it ran is neither, and is listed.
# A failing stage stops the run (later stages are not started); the summary still prints and
# the exit status is 1.
# Environment: JOBS (default: cores); STAGES (default "release asan tsan fuzz") to run a subset;
# BUILD_DIR (default build) for the release stage. With CI=true the tests that need a tool
# scripts/install-deps.sh installs (Xvfb, xdotool, munge, slurm-wlm) fail instead of skipping
# without it.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-$(nproc)}
STAGES=${STAGES:-release asan tsan fuzz}

results=$(mktemp -d)
trap 'rm -rf "$results"' EXIT
summary=()
stage_failed=0

# Runs ctest and writes one "<status><TAB><test name>" line per test it ran to $results/<stage>
# (status: passed, failed or skipped; a timeout, crash or "not run" is a failure). A name may
# hold spaces (value-parameterised tests): it ends where CTest's dot leader begins.
run_ctest() {
  local out=$results/$current
  local log=$results/$current.log
  local rc=0
  ctest --output-on-failure -j "$JOBS" "$@" 2>&1 | tee "$log" || rc=$?
  awk '
    match($0, /^ *[0-9]+\/[0-9]+ +Test +#[0-9]+: /) {
      rest = substr($0, RSTART + RLENGTH)
      if (!match(rest, / \.+( +Passed|\*\*\*)/)) next
      name = substr(rest, 1, RSTART - 1)
      status = "failed"
      if (rest ~ / \.+ +Passed +[0-9.]+ sec/) status = "passed"
      else if (rest ~ / \.+\*\*\*Skipped/) status = "skipped"
      print status "\t" name
    }' "$log" >"$out"
  if ((rc != 0)) || grep -q '^failed' "$out"; then stage_failed=1; fi
  # No status line at all (ctest itself failed): a failure.
  if [[ ! -s $out ]]; then
    printf 'failed\t<ctest in stage %s>\n' "$current" >"$out"
    stage_failed=1
  fi
}
stage() {
  local name=$1
  shift
  local t0=$SECONDS
  echo "==== $name"
  current=$name
  "$@"
  local counts=""
  if [[ -f $results/$name ]]; then
    counts=$(awk -F '\t' '{ n[$1]++ } END { printf "%4d passed, %d failed, %d skipped", n["passed"], n["failed"], n["skipped"] }' "$results/$name")
    local skipped
    skipped=$(awk -F '\t' '$1 == "skipped" { printf "%s%s", sep, $2; sep = "; " }' "$results/$name")
    if [[ -n $skipped ]]; then counts+=" (skipped: $skipped)"; fi
  fi
  summary+=("$(printf '%-8s %4d s  %s' "$name" $((SECONDS - t0)) "$counts")")
}
wants() { [[ " $STAGES " == *" $1 "* ]]; }

release() {
  cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release
  cmake --build "$BUILD_DIR" -j "$JOBS"
  run_ctest --test-dir "$BUILD_DIR"
}
asan_build() {
  cmake --preset asan
  cmake --build build-asan -j "$JOBS"
}
asan() {
  asan_build
  run_ctest --test-dir build-asan -LE 'fuzz|slurm'
}
tsan() {
  cmake --preset tsan
  cmake --build build-tsan -j "$JOBS" --target concurrency_tests
  run_ctest --test-dir build-tsan -L concurrency
}
fuzz() {
  if ! wants asan; then asan_build; fi
  # Fresh scratch corpora: every run starts from the seeds.
  rm -rf build-asan/tests/fuzz/*/corpus/*
  run_ctest --test-dir build-asan -L fuzz
  awk '/^[0-9]+\/[0-9]+ Test: fuzz\./ { sub(/.*Test: /, ""); name = $0 }
       /^stat::number_of_executed_units:/ { printf "  %-12s %8d executions\n", name, $2; total += $2 }
       END { printf "  %-12s %8d executions\n", "fuzz total", total }' \
    build-asan/Testing/Temporary/LastTest.log
}

current=install
stage install scripts/install-deps.sh
for s in release asan tsan fuzz; do
  if wants "$s" && ((stage_failed == 0)); then stage "$s" "$s"; fi
done

echo "==== stages (time, then that stage's tests)"
printf '  %s\n' "${summary[@]}"
if ((stage_failed)); then echo "  (a stage failed: the stages after it did not run)"; fi
# Distinct tests over all stages (by name): failed anywhere > passed somewhere > skipped
# everywhere.
stage_results=()
for s in release asan tsan fuzz; do
  if [[ -f $results/$s ]]; then stage_results+=("$results/$s"); fi
done
awk -F '\t' '
  { rank = ($1 == "failed") ? 3 : ($1 == "passed") ? 2 : 1
    if (rank > best[$2]) best[$2] = rank }
  END {
    passed = failed = skipped = 0
    for (t in best) {
      if (best[t] == 3) { failed++; failedNames = failedNames "\n    " t }
      else if (best[t] == 2) passed++
      else { skipped++; skippedNames = skippedNames "\n    " t }
    }
    printf "==== distinct tests: %d ran; %d passed, %d failed, %d skipped in every stage they ran\n",
           passed + failed + skipped, passed, failed, skipped
    if (failed) print "  failed:" failedNames
    if (skipped) print "  skipped:" skippedNames
    printf "%d passed, %d failed\n", passed, failed
  }' "${stage_results[@]}" /dev/null
exit "$stage_failed"
