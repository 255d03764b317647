#!/usr/bin/env bash
# Puts an evaluation report into the documentation: copies REPORT_DIR's report.json, report.md
# and figures/ to docs/results/, and replaces the README's results block (between
# "<!-- results:" and "<!-- end of results -->") with the one `baresa eval --readme` writes from
# that report.json. Nothing in the block is typed by hand; tests/eval checks that the README's
# block is the one the checked-in report gives.
#
#   scripts/results_to_readme.sh REPORT_DIR [BARESA]      (BARESA: default build/baresa)
set -euo pipefail
if [ $# -lt 1 ] || [ ! -f "$1/report.json" ]; then
  echo "usage: scripts/results_to_readme.sh REPORT_DIR [BARESA] (REPORT_DIR/report.json from baresa eval)" >&2
  exit 2
fi
report=$1
baresa=${2:-build/baresa}
root=$(cd "$(dirname "$0")/.." && pwd)
dest=$root/docs/results
mkdir -p "$dest"
if [ "$(cd "$report" && pwd)" != "$dest" ]; then
  rm -rf "$dest/figures"
  cp "$report/report.json" "$report/report.md" "$dest/"
  cp -r "$report/figures" "$dest/figures"
fi
block=$(mktemp)
trap 'rm -f "$block" "$block.readme"' EXIT
"$baresa" eval --readme "$dest" --figure-prefix docs/results/ > "$block"
awk -v blockfile="$block" '
  /^<!-- results:/ { while ((getline line < blockfile) > 0) print line; skip = 1; next }
  skip && /^<!-- end of results -->/ { skip = 0; next }
  !skip { print }
' "$root/README.md" > "$block.readme"
grep -q '^<!-- results:' "$block.readme" || { echo "README.md: no '<!-- results:' marker" >&2; exit 2; }
mv "$block.readme" "$root/README.md"
echo "docs/results/ and the README's results block now hold $report/report.json"
