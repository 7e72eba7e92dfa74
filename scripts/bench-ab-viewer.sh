#!/usr/bin/env bash
# The A/B split's figures (docs/viewer.md), measured in one viewer run per round on a shared
# machine (compare within a round, not across runs):
#   1. the time split: A = MIS, B = BSDF-only direct light on the Cornell box, each side's
#      rendering time (CPU time per thread, what the split balances) and wall-clock time;
#   2. total throughput with A/B on against a single render, PAIRS pairs of epochs alternated
#      in one run, with B a copy of A (the same cost per sample): wall-clock samples/s and
#      samples per worker CPU second;
#   3. the UI frame time with A/B on and off (the stats line's frame_ms_median).
# Usage: scripts/bench-ab-viewer.sh [PAPRSEK] [SECONDS] [ROUNDS] [PAIRS]   (needs xvfb-run)
set -euo pipefail
cd "$(dirname "$0")/.."
PAPRSEK=${1:-build/app/paprsek}
T=${2:-5}
ROUNDS=${3:-3}
PAIRS=${4:-4}
xvfb() { xvfb-run -a -s "-screen 0 1400x900x24" "$@"; }
view() { xvfb "$PAPRSEK" view --spp 0 --window 1280x800 --seed 1 "$@"; }
field() { grep -o " $1=[^ ]*" | head -n1 | cut -d= -f2; }

echo "scene: embedded Cornell box 512x512, all cores; window 1280x800; $T s per epoch;" \
     "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
for r in $(seq "$ROUNDS"); do
  # 1. The split of two different techniques.
  s=$(view --script "timeout 600; ab-set direct bsdf; ab on; wait-ab-spp 1; sleep $T; quit" |
      grep ' stats ')
  echo "round $r split: A (mis) $(echo "$s" | field ab_a_seconds) s, B (bsdf) $(echo "$s" | field ab_b_seconds) s," \
       "A/B $(echo "$s" | field ab_time_ratio); wall A $(echo "$s" | field ab_a_wall_seconds) s," \
       "B $(echo "$s" | field ab_b_wall_seconds) s; spp A $(echo "$s" | field ab_a_spp)," \
       "B $(echo "$s" | field ab_b_spp); $(echo "$s" | field ab_switches) switches"

  # 2. Throughput: PAIRS pairs of a single epoch and an A/B epoch, alternated in one run (an
  # orbit of one pixel starts each single epoch), summed over the pairs, so that the machine's
  # changing load falls on both alike.
  threads=$(nproc)
  pairs=""
  for p in $(seq "$PAIRS"); do
    pairs="$pairs orbit 1 0; wait-spp 1; sleep $T; ab on; wait-ab-spp 1; sleep $T; ab off;"
  done
  log=$(view --script "timeout 900; $pairs quit")
  echo "$log" | awk -v r="$r" -v t="$threads" '
    / ab on / { for (i = 1; i <= NF; i++) { split($i, kv, "="); v[kv[1]] = kv[2] }
                ss += v["single_samples"]; sw += v["single_seconds"]; sc += v["single_cpu_seconds"]; n++ }
    / ab off / { for (i = 1; i <= NF; i++) { split($i, kv, "="); v[kv[1]] = kv[2] }
                 as += v["ab_a_samples"] + v["ab_b_samples"]
                 aw += v["ab_a_wall_seconds"] + v["ab_b_wall_seconds"]
                 ac += (v["ab_a_seconds"] + v["ab_b_seconds"]) * t; m++ }
    END { printf "round %d throughput (%d + %d epochs): single %.3f, A/B %.3f Msamples/s wall (A/B / single %.3f);", r, n, m, ss / sw / 1e6, as / aw / 1e6, (as / aw) / (ss / sw)
          printf " per worker CPU second: single %.3f, A/B %.3f Msamples (%.3f)\n", ss / sc / 1e6, as / ac / 1e6, (as / ac) / (ss / sc) }'

  # 3. UI frames while rendering, A/B on and off.
  on=$(view --script "timeout 600; ab-set direct bsdf; ab on; wait-ab-spp 1; sleep $T; quit" | grep ' stats ')
  off=$(view --script "timeout 600; wait-spp 1; sleep $T; quit" | grep ' stats ')
  echo "round $r UI frames: A/B on median $(echo "$on" | field frame_ms_median) ms" \
       "(p95 $(echo "$on" | field frame_ms_p95), $(echo "$on" | field frames) frames)," \
       "off median $(echo "$off" | field frame_ms_median) ms (p95 $(echo "$off" | field frame_ms_p95))"
done
