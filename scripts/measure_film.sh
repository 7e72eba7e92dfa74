#!/usr/bin/env bash
# The film's cost at high resolutions (docs/measurements/performance/high-resolutions.md): for each size,
# `paprsek render` of the default scene at 1 spp on all cores, and per run
#   render s    rendering time (the samples over the progress line's final rate)
#   process s   the whole process, wall clock (scene load, film, rendering, EXR and PNG)
#   peak RSS    the process's maximum resident set (GNU time)
#   EXR MB      the file written
#   out s       the EXR's and PNG's writing time, as the program reports it ("-" if it does not)
# Usage: scripts/measure_film.sh [PAPRSEK] [SIZES...] [-- extra render flags]
#   e.g. scripts/measure_film.sh build/app/paprsek 1024 2048 4096 -- --layers all
# Needs /usr/bin/time (Debian package time). Runs in a temporary folder it removes.
set -euo pipefail
cd "$(dirname "$0")/.."
PAPRSEK=${1:-build/app/paprsek}
shift || true
sizes=()
while (($#)) && [[ $1 != -- ]]; do sizes+=("$1"); shift; done
[[ ${1:-} == -- ]] && shift
extra=("$@")
((${#sizes[@]})) || sizes=(1024 2048 4096)
[[ -x /usr/bin/time ]] || { echo "measure_film.sh: needs /usr/bin/time (apt-get install time)" >&2; exit 1; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

echo "paprsek render --spp 1 ${extra[*]:-} (default scene, $(nproc) threads; load average $(cut -d' ' -f1-3 /proc/loadavg))"
echo
echo "| size | render s | process s | process / render | peak RSS | bytes/pixel (RSS) | EXR MB | out s |"
echo "|---|---|---|---|---|---|---|---|"
for s in "${sizes[@]}"; do
  /usr/bin/time -f '%e %M' -o "$out/time" \
    "$PAPRSEK" render --spp 1 --width "$s" --height "$s" "${extra[@]}" -o "$out/film.exr" \
    2> "$out/log" || { cat "$out/log" >&2; exit 1; }
  read -r wall rss_kb < "$out/time"
  msps=$(tr '\r' '\n' < "$out/log" | grep -o '[0-9.]* Msamples/s' | tail -n1 | cut -d' ' -f1)
  exr_s=$(grep -o 'written in [0-9.]* s' "$out/log" | awk '{ print $3 }' || true)
  bytes=$(stat -c %s "$out/film.exr")
  awk -v s="$s" -v wall="$wall" -v rss="$rss_kb" -v msps="$msps" -v bytes="$bytes" \
      -v exr="${exr_s:--}" 'BEGIN {
    px = s * s; render = px / (msps * 1e6)
    printf "| %d x %d | %.2f | %.2f | %.1fx | %.2f GB | %.0f | %.1f | %s |\n",
           s, s, render, wall, wall / render, rss * 1024 / 1e9, rss * 1024 / px, bytes / 1e6, exr
  }'
done
