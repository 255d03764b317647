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
# The Python module, when built, lands in the prefix's site directory and imports from there.
if [ -n "${BARESA_PYTHON:-}" ]; then
  module=$(find "$tmp/prefix" -name 'baresa.cpython-*.so' | head -n 1)
  test -n "$module"
  (cd "$tmp" && PYTHONPATH=$(dirname "$module") "$BARESA_PYTHON" -c \
    "import baresa; V, F = baresa.load_mesh('$src/tests/assets/cube_quads.obj'); assert F.shape == (12, 3)")
  echo "python module: ${module#$tmp/prefix/}"
fi
echo "install_consumer: ok"
