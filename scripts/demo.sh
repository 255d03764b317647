#!/usr/bin/env bash
# The main job on built-in data (no external files): build the procedural mannequin, simulate
# an unregistered scan of a shaped, posed body (re-meshed at 2 cm, 1 mm noise, two holes),
# match the mannequin template to it along an H2 geodesic with kernel data terms, and report
# the varifold distance before and after. Writes into OUT (default build/demo); called by
# `scripts/setup.sh`. About 30 s on two cores.
set -euo pipefail
out=${1:-build/demo}
baresa=${BARESA:-build/baresa}
rm -rf "$out"
mkdir -p "$out"
echo "== OpenCL devices"
"$baresa" devices
echo "== the built-in mannequin (2000 vertices) and a simulated scan of another body"
"$baresa" synth export --body mannequin --resolution 2000 --motions hips --frames 2 \
  --out "$out/mannequin" --quiet
"$baresa" synth scans --body mannequin --resolution 2000 --count 1 --motions hips --voxel 0.02 \
  --noise 1 --holes 2 --seed 3 --out "$out/scans" --quiet
"$baresa" info "$out/scans/scan_000.ply"
echo "== geodesic matching: template -> scan (schedule body-coarse)"
"$baresa" match "$out/mannequin/template.obj" "$out/scans/scan_000.ply" --out "$out/match" \
  --schedule body-coarse
echo "== varifold distance to the scan (sigma 2.5 cm): template, then the matched body"
for m in "$out/mannequin/template.obj" "$out/match/path_04.obj"; do
  "$baresa" distance "$m" "$out/scans/scan_000.ply" --sigma 0.025 --quiet | grep -E "^sqrt"
done
echo "== path energy of the matched path"
"$baresa" energy "$out"/match/path_0*.obj --quiet
"$baresa" render "$out/mannequin/template.obj" "$out/match/path_04.obj" \
  "$out/scans/scan_000.ply" "$out/scans/scan_000_registration.ply" --view three-quarter \
  --size 1200x500 --out "$out/demo.png" --quiet
echo "demo outputs in $out (pictures: $out/match/path.png, $out/demo.png)"
