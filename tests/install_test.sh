#!/usr/bin/env bash
# `cmake --install` into a temporary prefix, then the tree moved to another folder (an installed
# copy must not depend on where it was installed, nor on the source or build tree): the
# installed binary renders every installed scene (the environment-map scenes read their maps
# from the installed envmaps/), writes EXR + PNG, and compares with the installed region file.
# Usage: install_test.sh BUILD_DIR
set -euo pipefail
build=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$dir/first" > "$dir/install.log" || {
  cat "$dir/install.log" >&2
  fail "cmake --install failed"
}
mv "$dir/first" "$dir/moved"
P=$dir/moved/bin/paprsek
share=$dir/moved/share/paprsek
[ -x "$P" ] || fail "no executable bin/paprsek in the prefix"
for f in scenes/cornell-box.json scenes/veach-mis.json scenes/env-courtyard.json \
  envmaps/courtyard.exr envmaps/license.txt regions/veach-mis.json; do
  [ -f "$share/$f" ] || fail "share/paprsek/$f was not installed"
done

cd "$dir"  # nowhere near the source tree
# The presets' reference cache (viewer/reference_cache.h) here too, never the user's; tiny.
export PAPRSEK_CACHE="$dir/cache" PAPRSEK_PRESET_REF_SPP=4
mkdir out
n=0
for scene in "$share"/scenes/*.json; do
  name=$(basename "$scene" .json)
  "$P" render "$scene" --spp 1 --width 24 --height 16 --quiet -o "$dir/out/$name.exr" \
    || fail "the installed binary could not render the installed $name"
  [ -s "out/$name.exr" ] && [ -s "out/$name.png" ] || fail "$name: no EXR or PNG written"
  n=$((n + 1))
done
[ "$n" -ge 6 ] || fail "only $n scenes installed"
out=$("$P" compare out/veach-mis.exr out/veach-mis.exr --regions "$share/regions/veach-mis.json")
echo "$out" | grep -q "^relMSE" || fail "compare with the installed regions printed no relMSE"
rows=$(echo "$out" | awk '/^region /{f=1; next} f' | wc -l)
[ "$rows" -eq 16 ] || fail "$rows region rows, the installed veach-mis.json has 16"

# The installed viewer (its shaders are compiled in) on an installed scene, where Xvfb is.
if command -v xvfb-run > /dev/null; then
  xvfb-run -a -n $((200 + $$ % 700)) -s '-screen 0 800x600x24' "$P" view \
    "$share/scenes/env-courtyard.json" --width 48 --height 24 --window 600x400 \
    --script "timeout 60; wait-spp 2; quit" > view.log 2>&1 || fail "installed viewer: $(cat view.log)"
  grep -q "scene name=env-courtyard" view.log || fail "installed viewer: $(cat view.log)"
  # A lecture preset finds its scene in the installed share/paprsek (nothing else is near).
  xvfb-run -a -n $((200 + $$ % 700)) -s '-screen 0 800x600x24' "$P" view \
    --preset fig5-8-map-mis --width 48 --height 24 --window 600x400 \
    --script "timeout 60; wait-ab-setting env-sampling mis; wait-ab-spp 2; quit" > preset.log 2>&1 \
    || fail "installed preset: $(cat preset.log)"
  grep -q "preset name=fig5-8-map-mis scene=env-courtyard" preset.log \
    || fail "installed preset: $(cat preset.log)"
fi

# A missing environment map is an error naming the file (so the renders above used the map).
rm "$share/envmaps/courtyard.exr"
if "$P" render "$share/scenes/env-courtyard.json" --spp 1 --width 8 --height 8 --quiet \
  -o out/x.exr 2> err.txt; then
  fail "rendered env-courtyard without its environment map"
fi
grep -q "courtyard.exr" err.txt || fail "the error does not name the map: $(cat err.txt)"
echo "install: $n installed scenes rendered from a moved prefix"
