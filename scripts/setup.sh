#!/usr/bin/env bash
# baresa setup: installs the Debian packages that are missing, builds in ./build, then
#   scripts/setup.sh          runs the demo (the main job on built-in data)
#   scripts/setup.sh test     runs the whole test suite (ctest)
# Environment: BUILD_DIR (default build), JOBS (default: number of cores).
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-demo}
case "$mode" in demo|test|build) ;; *) echo "usage: scripts/setup.sh [demo|test|build]" >&2; exit 2 ;; esac

packages=(cmake g++ make ocl-icd-opencl-dev opencl-headers pocl-opencl-icd libeigen3-dev
          libtinyobjloader-dev liblbfgspp-dev doctest-dev nlohmann-json3-dev libhdf5-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}" >&2
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

build=${BUILD_DIR:-build}
jobs=${JOBS:-$(nproc)}
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j "$jobs"
export POCL_CACHE_DIR="$PWD/$build/pocl-cache"

case "$mode" in
  build) ;;
  demo) BARESA="$build/baresa" bash scripts/demo.sh "$build/demo" ;;
  test) ctest --test-dir "$build" --output-on-failure --timeout 1500 ;;
esac
