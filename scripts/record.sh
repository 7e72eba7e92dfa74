#!/usr/bin/env bash
# Produces the record of docs/performance.md ("The record"), from scratch or resumed:
#   1. per scene, a reference render (paprsek reference, checkpointed; a rerun resumes it),
#   2. per scene, paprsek converge over every direct technique x every unbiased survival
#      strategy (and, with an environment map, its bsdf and map sampling) against that
#      reference: CSV, efficiency table (markdown) and log-log plot,
#   3. the benchmarks (tracer against raw Embree, thread scaling, stage costs),
#   4. a description of the machine and its load while it ran.
# Usage: scripts/record.sh [SCENE...]   scene names under assets/scenes (default: cornell-box,
#        veach-mis, env-courtyard); e.g. scripts/record.sh env-studio adds one more scene
# Environment: BUILD_DIR (build), OUT (where the big files go: out/record), DOCS (where the
#   small committed results go: docs/record), REF_SPP (2048), TIME (seconds per configuration:
#   10), BENCH=0 to skip the benchmarks.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build}
OUT=${OUT:-out/record}
DOCS=${DOCS:-docs/record}
REF_SPP=${REF_SPP:-2048}
TIME=${TIME:-10}
BENCH=${BENCH:-1}
P="$BUILD_DIR/app/paprsek"
[ -x "$P" ] || { echo "record: build first ($P missing)" >&2; exit 1; }
mkdir -p "$OUT" "$DOCS"

scenes=("$@")
[ ${#scenes[@]} -eq 0 ] && scenes=(cornell-box veach-mis env-courtyard)

directs=(mis bsdf light)
survivals=(rr-albedo rr-ratio rr-throughput)  # the unbiased strategies
configs=()
for d in "${directs[@]}"; do
  for s in "${survivals[@]}"; do configs+=(--config "direct=$d survival=$s"); done
done

machine() {
  echo "date: $(date -u +%Y-%m-%dT%H:%MZ)"
  lscpu | grep -E "^(Model name|CPU\(s\)|Thread|Core|Socket|L2|L3)" | sed 's/  */ /g'
  echo "memory: $(free -g | awk '/Mem:/ {print $2}') GiB"
  echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
}
machine > "$DOCS/machine.txt"

for s in "${scenes[@]}"; do
  scene="assets/scenes/$s.json"
  [ -f "$scene" ] || { echo "record: no scene $scene" >&2; exit 1; }
  scene_configs=("${configs[@]}")
  if grep -q '"environment"' "$scene"; then
    # The environment's own techniques too (--direct governs the other lights only).
    for e in bsdf map; do scene_configs+=(--config "direct=mis survival=rr-albedo env-sampling=$e"); done
  fi
  echo "== $s: reference ($REF_SPP spp)"
  # Seed 1000 for the reference; converge then draws its samples with another seed.
  "$P" reference "$scene" --spp "$REF_SPP" --seed 1000 --resume -o "$OUT/$s-ref.exr"
  echo "== $s: converge ($((${#scene_configs[@]} / 2)) configurations, $TIME s each)"
  "$P" converge "$scene" --ref "$OUT/$s-ref.exr" --time "$TIME" "${scene_configs[@]}" -o "$OUT/$s" \
    > /dev/null
  cp "$OUT/$s.md" "$OUT/$s.csv" "$OUT/$s.png" "$DOCS/"
  # A 16 spp render against the reference, with its false-colour error (kept in $OUT: big).
  "$P" render "$scene" --spp 16 --seed 7 --quiet -o "$OUT/$s-16spp.exr"
  "$P" compare "$OUT/$s-16spp.exr" "$OUT/$s-ref.exr" --error-png "$OUT/$s-error-16spp.png" \
    > "$OUT/$s-16spp.txt"
done

if [ "$BENCH" = 1 ]; then
  echo "== benchmarks"
  "$BUILD_DIR/benchmarks/bench_tracer_vs_embree" --benchmark_color=false \
    > "$DOCS/bench_tracer_vs_embree.txt" 2>&1
  "$BUILD_DIR/benchmarks/bench_stage_costs" --benchmark_color=false \
    > "$DOCS/bench_stage_costs.txt" 2>&1
fi
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)" >> "$DOCS/machine.txt"
echo "record: wrote $DOCS"
