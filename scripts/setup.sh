#!/usr/bin/env bash
# baresa setup: installs the Debian packages that are missing, builds in ./build, then
#   scripts/setup.sh          runs the demo (the main job on built-in data)
#   scripts/setup.sh test     runs the whole test suite (ctest)
#   scripts/setup.sh sanitize builds the test suite with AddressSanitizer + UndefinedBehavior-
#                             Sanitizer in build-sanitize (BUILD_DIR) and runs it (ctest; a
#                             regex in SANITIZE_TESTS selects tests, default all but the
#                             install test, which has its own build)
#   scripts/fuzz.sh [SECONDS] builds and runs the libFuzzer targets (clang; docs/reliability.md)
# Environment: BUILD_DIR (default build), JOBS (default: number of cores).
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-demo}
case "$mode" in demo|test|build|sanitize) ;; *) echo "usage: scripts/setup.sh [demo|test|build|sanitize]" >&2; exit 2 ;; esac

packages=(cmake g++ make ocl-icd-opencl-dev opencl-headers pocl-opencl-icd libeigen3-dev
          liblbfgspp-dev doctest-dev nlohmann-json3-dev zlib1g-dev libhdf5-dev
          libcairo2-dev fonts-dejavu-core pkg-config
          python3-dev pybind11-dev python3-numpy python3-pytest)
# Random fuzzing (scripts/fuzz.sh) needs clang and libFuzzer; installed with sanitize.
[ "$mode" = sanitize ] && packages+=(clang-14 libfuzzer-14-dev)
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
flags=(-DCMAKE_BUILD_TYPE=Release)
if [ "$mode" = sanitize ]; then
  build=${BUILD_DIR:-build-sanitize}
  flags=(-DCMAKE_BUILD_TYPE=RelWithDebInfo -DBARESA_SANITIZE=ON -DBARESA_BUILD_BENCH=ON)
fi
jobs=${JOBS:-$(nproc)}
cmake -S . -B "$build" "${flags[@]}" >/dev/null
# The demo needs the command-line tool only; the other modes build every target.
targets=()
[ "$mode" = demo ] && targets=(--target baresa_cli)
cmake --build "$build" -j "$jobs" "${targets[@]}"
export POCL_CACHE_DIR="$PWD/$build/pocl-cache"

case "$mode" in
  build) ;;
  demo) BARESA="$build/baresa" bash scripts/demo.sh "$build/demo" ;;
  test) ctest --test-dir "$build" --output-on-failure --timeout 1500 ;;
  sanitize)
    # Leaks are not checked: the OpenCL runtime (PoCL, LLVM) keeps its allocations to exit.
    export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=0:abort_on_error=1:check_initialization_order=1}
    export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
    if [ -n "${SANITIZE_TESTS:-}" ]; then
      ctest --test-dir "$build" --output-on-failure --timeout 3000 -R "$SANITIZE_TESTS"
    else
      ctest --test-dir "$build" --output-on-failure --timeout 3000 -E '^install_consumer$'
    fi ;;
esac
