#!/usr/bin/env bash
# The README's test command (what CI runs): installs what is missing, then builds and runs
#   release  the whole suite, Release build (build/)
#   asan     the whole suite under AddressSanitizer + UndefinedBehaviorSanitizer (build-asan/)
#   tsan     the concurrency-labelled suites under ThreadSanitizer (build-tsan/)
#   fuzz     the libFuzzer targets, a bounded number of executions each (in build-asan/)
# and prints the time of each stage.
# Environment: JOBS (default: cores); STAGES (default "release asan tsan fuzz") to run a subset;
# BUILD_DIR (default build) for the release stage.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-$(nproc)}
STAGES=${STAGES:-release asan tsan fuzz}

summary=()
passed=0
failed=0
# ctest with its output kept for the totals; fails the script if a test fails.
run_ctest() {
  local log
  log=$(mktemp)
  ctest --output-on-failure -j "$JOBS" "$@" 2>&1 | tee "$log"
  local line
  line=$(grep -E "tests passed, [0-9]+ tests failed out of [0-9]+" "$log" | tail -1 || true)
  rm -f "$log"
  if [[ $line =~ ([0-9]+)\ tests\ failed\ out\ of\ ([0-9]+) ]]; then
    failed=$((failed + BASH_REMATCH[1]))
    passed=$((passed + BASH_REMATCH[2] - BASH_REMATCH[1]))
  fi
}
stage() {
  local name=$1
  shift
  local t0=$SECONDS
  echo "==== $name"
  "$@"
  summary+=("$(printf '%-8s %4d s' "$name" $((SECONDS - t0)))")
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
  run_ctest --test-dir build-asan -LE fuzz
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

stage install scripts/install-deps.sh
for s in release asan tsan fuzz; do
  if wants "$s"; then stage "$s" "$s"; fi
done

echo "==== stage times"
printf '  %s\n' "${summary[@]}"
echo "total: $passed passed, $failed failed"
