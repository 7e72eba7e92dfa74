#!/usr/bin/env bash
# CPack's Debian package: built from the build tree, it holds bin/paprsek and the assets under
# /usr, depends on the libraries the binary links, and its extracted tree renders an installed
# scene from wherever it is unpacked.
# Usage: deb_test.sh BUILD_DIR
set -euo pipefail
build=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

cpack -G DEB --config "$build/CPackConfig.cmake" -B "$dir/pkg" > "$dir/cpack.log" 2>&1 || {
  cat "$dir/cpack.log" >&2
  fail "cpack -G DEB failed"
}
deb=$(ls "$dir"/pkg/paprsek_*.deb 2> /dev/null | head -n1)
[ -n "$deb" ] || fail "no paprsek_*.deb in $(ls "$dir/pkg")"

[ "$(dpkg-deb -f "$deb" Package)" = paprsek ] || fail "package name: $(dpkg-deb -f "$deb" Package)"
depends=$(dpkg-deb -f "$deb" Depends)
for lib in libembree libopenexr libglfw libpng; do
  echo "$depends" | grep -q "$lib" || fail "Depends lacks $lib: $depends"
done
contents=$(dpkg-deb -c "$deb")
for f in ./usr/bin/paprsek ./usr/share/paprsek/scenes/cornell-box.json \
  ./usr/share/paprsek/envmaps/courtyard.exr ./usr/share/paprsek/regions/veach-mis.json; do
  echo "$contents" | grep -q " $f\$" || fail "the package lacks $f"
done

dpkg-deb -x "$deb" "$dir/root"
cd "$dir"
"$dir/root/usr/bin/paprsek" render "$dir/root/usr/share/paprsek/scenes/env-courtyard.json" \
  --spp 1 --width 16 --height 8 --quiet -o "$dir/out.exr" || fail "the packaged binary failed"
[ -s out.exr ] && [ -s out.png ] || fail "no EXR or PNG written"
echo "deb: $(basename "$deb"), $(echo "$contents" | wc -l) entries, Depends: $depends"
