#!/usr/bin/env bash
# The main job on built-in data (no external files): `baresa demo` trains a small latent
# model on the procedural mannequin, retrieves the codes of simulated noisy holed scans of two
# fresh identities in held-out poses, interpolates between them, transfers a held-out motion,
# and writes meshes, a contact sheet and a summary with the errors measured against the ground
# truth. Writes into OUT (default build/demo); called by `scripts/setup.sh`.
set -euo pipefail
out=${1:-build/demo}
baresa=${BARESA:-build/baresa}
rm -rf "$out"
mkdir -p "$out"
echo "== OpenCL devices"
"$baresa" devices
"$baresa" demo --out "$out"
echo "demo outputs in $out (picture: $out/contact_sheet.png, numbers: $out/summary.json)"
