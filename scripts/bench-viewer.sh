#!/usr/bin/env bash
# Viewer figures for docs/viewer.md, measured back to back in one run (the machine is shared, so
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

echo "scene: embedded Cornell box 512x512, $SPP spp, all cores; window 1280x800; load average: $(cut -d' ' -f1-3 /proc/loadavg)"
# Wall-clock throughput depends on what else the machine runs (a process with more threads gets
# a larger share of a busy machine), CPU time much less. The marginal CPU time per sample,
# between a render of SPP and of 2*SPP samples per pixel, leaves out the fixed costs (scene
# build, EXR writing, GL start-up): the viewer's extra is what it takes from the renderer.
headless_run() {  # spp -> "cpu_seconds Msamples_per_s"
  TIMEFORMAT='%U %S'
  local cpu
  cpu=$( { time "$PAPRSEK" render --spp "$1" -o "$out/h.exr" 2> "$out/h.txt"; } 2>&1 )
  echo "$(echo "$cpu" | awk '{ print $1 + $2 }')" \
       "$(tr '\r' '\n' < "$out/h.txt" | grep -o '[0-9.]* Msamples/s' | tail -n1 | cut -d' ' -f1)"
}
viewer_run() {  # spp -> "cpu_seconds Msamples_per_s ui_thread_cpu_seconds frame_median frame_p95"
  local s
  s=$(xvfb "$PAPRSEK" view --spp "$1" --window 1280x800 \
        --script "timeout 300; wait-spp $1; quit" | grep ' stats ')
  echo "$(echo "$s" | field cpu_s) $(echo "$s" | field samples_per_s | awk '{ print $1 / 1e6 }')" \
       "$(echo "$s" | field ui_thread_cpu_s) $(echo "$s" | field frame_ms_median)" \
       "$(echo "$s" | field frame_ms_p95)"
}
extra=$((512 * 512 * SPP))  # samples between the SPP and the 2*SPP render
for r in $(seq "$ROUNDS"); do
  read -r h1 hw1 < <(headless_run "$SPP")
  read -r v1 vw1 u1 _ _ < <(viewer_run "$SPP")
  read -r h2 hw2 < <(headless_run $((2 * SPP)))
  read -r v2 vw2 u2 fmed fp95 < <(viewer_run $((2 * SPP)))
  awk -v r="$r" -v h1="$h1" -v h2="$h2" -v v1="$v1" -v v2="$v2" -v u1="$u1" -v u2="$u2" \
      -v n="$extra" -v hw="$hw2" -v vw="$vw2" -v fmed="$fmed" -v fp95="$fp95" 'BEGIN {
    hs = (h2 - h1) / n * 1e6; vs = (v2 - v1) / n * 1e6; us = (u2 - u1) / n * 1e6
    printf "round %d: marginal CPU per sample: headless %.3f us, viewer open %.3f us (UI thread %.3f us)", r, hs, vs, us
    printf " -> viewer open renders at %.2f x the headless rate on an otherwise idle machine;", hs / vs
    printf " wall (busy machine): headless %.3f, viewer %.3f Msamples/s; UI frames median %s ms, p95 %s ms\n", hw, vw, fmed, fp95 }'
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
  END { printf "UI frames over the whole run (moves and drag): %d frames, median %s ms, mean %s ms, p95 %s ms\n", v["frames"], v["frame_ms_median"], v["frame_ms_mean"], v["frame_ms_p95"] }'
