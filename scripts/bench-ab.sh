#!/usr/bin/env bash
# Before and after: the tracer-against-Embree benchmark of two builds, run alternately (A, B,
# A, B, ...) so both see the same machine load, and the median of the runs per scene and
# thread count. On a shared machine single runs of the same build differ by 5-15 %; the
# alternation and the medians are what make a before/after comparison mean something.
# Usage: scripts/bench-ab.sh BUILD_A BUILD_B [RUNS]   (build directories; RUNS default 3;
#   BENCH_ARGS passes options to the benchmark, e.g. --smoke)
#   e.g. git worktree add out/before <commit> && cmake -S out/before -B build-before
#        && cmake --build build-before --target bench_tracer_vs_embree
#        && scripts/bench-ab.sh build-before build
set -euo pipefail
[ $# -ge 2 ] || { sed -n 2,10p "$0" >&2; exit 2; }
A=$1
B=$2
RUNS=${3:-3}
for b in "$A" "$B"; do
  [ -x "$b/benchmarks/bench_tracer_vs_embree" ] || {
    echo "bench-ab: $b/benchmarks/bench_tracer_vs_embree missing (build it first)" >&2
    exit 1
  }
done
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
for r in $(seq "$RUNS"); do
  for side in A B; do
    [ "$side" = A ] && dir=$A || dir=$B
    # shellcheck disable=SC2086
    "$dir/benchmarks/bench_tracer_vs_embree" --benchmark_color=false ${BENCH_ARGS:-} \
      > "$out/$side-$r.txt" 2>&1
    # The first table after the benchmark lines: scene, threads, tracer, Embree, ratio, ...
    awk -v side="$side" -v run="$r" '/^scene +threads/ {on = 1; next} on && NF == 0 {exit}
      on {print side, run, $1, $2, $3, $4, $5}' "$out/$side-$r.txt" >> "$out/rows.txt"
  done
done
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
python3 - "$out/rows.txt" "$A" "$B" "$RUNS" <<'EOF'
import statistics, sys
rows = [l.split() for l in open(sys.argv[1])]
a, b, runs = sys.argv[2], sys.argv[3], sys.argv[4]
cell = {}
for side, run, scene, threads, tracer, embree, ratio in rows:
    cell.setdefault((scene, int(threads), side), []).append(
        (float(tracer), float(embree), float(ratio.rstrip('%'))))
print(f"A = {a}, B = {b}; medians of {runs} alternating runs (each itself the median of 5)")
print(f"{'scene':12} {'threads':>7} {'tracer A':>9} {'tracer B':>9} {'B/A':>6} "
      f"{'Embree A':>9} {'Embree B':>9} {'ratio A':>8} {'ratio B':>8}  ratio B per run")
scenes = sorted({k[0] for k in cell}, key=lambda s: [r[2] for r in rows].index(s))
for scene in scenes:
    for threads in (1, 2):
        ka, kb = (scene, threads, 'A'), (scene, threads, 'B')
        if ka not in cell or kb not in cell:
            continue
        med = lambda k, i: statistics.median(v[i] for v in cell[k])
        ta, tb = med(ka, 0), med(kb, 0)
        per_run = ' '.join(f"{v[2]:.1f}" for v in cell[kb])
        print(f"{scene:12} {threads:7d} {ta:9.2f} {tb:9.2f} {tb / ta:6.3f} {med(ka, 1):9.2f} "
              f"{med(kb, 1):9.2f} {med(ka, 2):7.1f}% {med(kb, 2):7.1f}%  {per_run}")
    sa = {t: statistics.median(v[0] for v in cell[(scene, t, 'B')]) for t in (1, 2)
          if (scene, t, 'B') in cell}
    if len(sa) == 2:
        print(f"{'':12} B's 2-thread scaling (medians): {sa[2] / sa[1]:.2f}x")
EOF
