#!/usr/bin/env bash
# Time to a lecture preset's first image, with its reference in the cache (issue 13's goal:
# within 1 s), measured from the log's clock (t=, seconds since the viewer started):
#   1. `view --preset NAME`: process start -> first image, and when the cached reference was
#      installed (it is read off the UI thread, so the first image does not wait for it);
#   2. the `preset NEXT` command inside a running viewer (the Presets tab's code path), NEXT the
#      next preset of the list (another scene or other settings): command -> its first image.
# The first round fills the cache (references of PAPRSEK_PRESET_REF_SPP spp, default 16 here so
# the script is quick; the file, not its spp, is what is timed).
# Usage: scripts/bench-presets.sh [PAPRSEK] [ROUNDS]   (needs xvfb-run)
set -euo pipefail
cd "$(dirname "$0")/.."
PAPRSEK=${1:-build/app/paprsek}
ROUNDS=${2:-2}
export PAPRSEK_CACHE=${PAPRSEK_CACHE:-$(mktemp -d)}
export PAPRSEK_PRESET_REF_SPP=${PAPRSEK_PRESET_REF_SPP:-16}
xvfb() { xvfb-run -a -s "-screen 0 1400x900x24" "$@"; }
names=$("$PAPRSEK" view --preset list | awk '{ print $1 }')
echo "cache $PAPRSEK_CACHE; load average: $(cut -d' ' -f1-3 /proc/loadavg)"
for p in $names; do  # fill the cache
  xvfb "$PAPRSEK" view --preset "$p" --window 1280x800 --script "timeout 600; wait-reference; quit" \
    >/dev/null 2>&1
done
t() { grep -o "t=[0-9.]* $1" | head -n1 | cut -d' ' -f1 | cut -d= -f2; }
printf "%-22s %8s %14s %12s   %s\n" preset scene_s first_image_s reference_s "preset NEXT -> first image"
for r in $(seq "$ROUNDS"); do
  set -- $names
  first=$1
  for p in $names; do
    shift; next=${1:-$first}
    log=$(xvfb "$PAPRSEK" view --preset "$p" --window 1280x800 \
            --script "timeout 300; wait-reference; wait-spp 1; preset $next; wait-reference; wait-spp 1; quit" 2>/dev/null)
    scene=$(echo "$log" | t scene); img=$(echo "$log" | t first-image)
    ref=$(echo "$log" | t "reference-cache hit")
    # The second `preset` line and the first image after it.
    cmd=$(echo "$log" | grep -o "t=[0-9.]* preset name" | sed -n 2p | cut -d' ' -f1 | cut -d= -f2)
    img2=$(echo "$log" | awk -v c="$cmd" '/ first-image /' | grep -o "t=[0-9.]*" | cut -d= -f2 |
           awk -v c="$cmd" '$1 > c { print; exit }')
    printf "%-22s %8s %14s %12s   %s s (%s)\n" "$p" "$scene" "$img" "$ref" \
           "$(awk -v a="$img2" -v b="$cmd" 'BEGIN { printf "%.3f", a - b }')" "$next"
  done
done
