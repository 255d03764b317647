#!/usr/bin/env bash
# Installs the build tree into a scratch prefix and builds examples/minimal against it with
# find_package(baresa), then runs it on a test asset.
set -euo pipefail
build=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" >/dev/null
cmake -S "$src/examples/minimal" -B "$tmp/build" -DCMAKE_PREFIX_PATH="$tmp/prefix" >/dev/null
cmake --build "$tmp/build" >/dev/null
out=$("$tmp/build/minimal" "$src/tests/assets/cube_quads.obj")
echo "$out"
grep -q "8 vertices, 12 faces, area 6" <<<"$out"
test -x "$tmp/prefix/bin/baresa"
# The installed CLI needs no source tree.
(cd "$tmp" && "$tmp/prefix/bin/baresa" info --json "$src/tests/assets/cube_quads.obj" >/dev/null)
echo "install_consumer: ok"
