#!/usr/bin/env bash
# The README's first command: installs what is missing, builds, and runs paprsek on the
# embedded default scene (the Cornell box): the viewer where a display exists, else a headless
# render to cornell-box.exr and cornell-box.png in the current folder.
#   scripts/run.sh [paprsek arguments...]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
BUILD_DIR=${BUILD_DIR:-$root/build}
"$root/scripts/install-deps.sh"
cmake -S "$root" -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release
cmake --build "$BUILD_DIR" -j "$(nproc)" --target paprsek
exec "$BUILD_DIR/app/paprsek" "$@"
