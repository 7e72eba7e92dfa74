#!/usr/bin/env bash
# Viewer figures for the README, measured back to back in one run (the machine is shared, so
# compare the ratios, not absolute numbers from different runs):
#   1. render throughput with the viewer open against headless (same scene, same settings),
#   2. UI frame time while rendering and while dragging the camera,
#   3. time from a camera move to the first preview frame on screen, and to the first
#      full-resolution frame.
# Usage: scripts/bench-viewer.sh [PAPRSEK] [SPP] [ROUNDS]   (needs xvfb-run; default scene)
set -euo pipefail
cd "$(dirname "$0")/.."
PAPRSEK=${1:-build/app/paprsek}
SPP=${2:-16}
ROUNDS=${3:-2}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
xvfb() { xvfb-run -a -s "-screen 0 1400x900x24" "$@"; }
field() { grep -o "$1=[^ ]*" | head -n1 | cut -d= -f2; }

echo "scene: embedded Cornell box 512x512, $SPP spp, all cores; window 1280x800"
for r in $(seq "$ROUNDS"); do
  headless=$("$PAPRSEK" render --spp "$SPP" -o "$out/h.exr" 2>&1 | tr '\r' '\n' |
             grep -o '[0-9.]* Msamples/s' | tail -n1 | cut -d' ' -f1)
  viewer=$(xvfb "$PAPRSEK" view --spp "$SPP" --window 1280x800 \
             --script "timeout 300; wait-spp $SPP; quit" | grep ' stats ')
  vsps=$(echo "$viewer" | field samples_per_s)
  echo "round $r: headless ${headless} Msamples/s, viewer open $(awk "BEGIN{printf \"%.3f\", $vsps/1e6}") Msamples/s," \
       "ratio $(awk "BEGIN{printf \"%.3f\", $vsps/1e6/$headless}");" \
       "UI frames while rendering: mean $(echo "$viewer" | field frame_ms_mean) ms," \
       "p95 $(echo "$viewer" | field frame_ms_p95) ms"
done

# Camera moves: single orbits (latency to the first preview / film frame) and a drag.
moves=""
for i in 1 2 3 4 5 6; do moves="$moves orbit 15 0; wait-preview; sleep 0.4;"; done
drag=""
for i in $(seq 40); do drag="$drag orbit 4 1; wait-frames 1;"; done
log=$(xvfb "$PAPRSEK" view --spp 0 --window 1280x800 \
        --script "timeout 300; wait-spp 4; $moves wait-spp 1; $drag wait-spp 1; quit")
echo "$log" | grep -E ' first-(image|film) epoch=([2-9]|[1-9][0-9]) ' | awk '
  { for (i = 1; i <= NF; i++) { split($i, kv, "="); v[kv[1]] = kv[2] }
    if ($3 == "first-image") { n++; img += v["latency_ms"]; src[v["source"]]++ }
    else { m++; film += v["latency_ms"] } }
  END { printf "camera move -> first frame of the new epoch: mean %.1f ms over %d moves (%d preview, %d film)\n", img / n, n, src["preview"], src["film"];
        printf "camera move -> first full-resolution frame: mean %.1f ms over %d moves\n", film / m, m }'
echo "$log" | grep ' restart ' | awk '{ for (i = 1; i <= NF; i++) { split($i, kv, "="); if (kv[1] == "restart_ms") { s += kv[2]; n++ } } }
  END { printf "session restart call: mean %.3f ms over %d restarts\n", s / n, n }'
echo "$log" | grep ' stats ' | awk '{ for (i = 1; i <= NF; i++) { split($i, kv, "="); v[kv[1]] = kv[2] } }
  END { printf "UI frames over the whole run (moves and drag): %d frames, mean %s ms, p95 %s ms\n", v["frames"], v["frame_ms_mean"], v["frame_ms_p95"] }'
