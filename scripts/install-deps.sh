#!/usr/bin/env bash
# Installs every Debian 12 package paprsek's build, tests, benchmarks and viewer need.
# Idempotent: packages already present are skipped, so a second run does nothing.
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake pkg-config git clang libclang-rt-14-dev
  # renderer
  libembree-dev libtbb-dev libopenexr-dev libglm-dev libstb-dev libpng-dev
  nlohmann-json3-dev libtinyobjloader-dev libtinygltf-dev libjpeg62-turbo-dev
  # viewer
  libglfw3-dev libimgui-dev python3-glad
  # tests and benchmarks (python3: scripts/bench-ab.sh, scripts/measure_techniques.py)
  googletest libgtest-dev libgmock-dev libbenchmark-dev python3
  # the glTF importer's sweep (tests/gltf_test.cpp) and extra fuzz seeds: Khronos sample models
  assimp-testmodels
  # viewer tests (virtual display, software OpenGL) and convergence plots
  xvfb xauth libgl1-mesa-dri xdotool gnuplot-nox
  # the Slurm test's private cluster (tests/slurm/): munged, slurmctld, slurmd, sbatch & co.
  munge slurm-wlm
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
