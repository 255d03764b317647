#!/usr/bin/env bash
# The main job on built-in data (no external files needed): writes into OUT (default
# build/demo) and prints what it did. Called by `scripts/setup.sh`.
set -euo pipefail
out=${1:-build/demo}
baresa=${BARESA:-build/baresa}
mkdir -p "$out"
echo "== OpenCL devices"
"$baresa" devices
echo "== mesh I/O: convert a built-in test cube and describe it"
"$baresa" convert tests/assets/cube_quads.obj "$out/cube.ply"
"$baresa" info "$out/cube.ply"
echo "demo outputs in $out"
