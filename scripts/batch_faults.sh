#!/usr/bin/env bash
# Faults and load in `baresa register` batches (not part of the test suite: minutes).
#   scripts/batch_faults.sh [WORK_DIR]      (default: a fresh temporary folder)
# Environment: BARESA (the CLI, default build/baresa), KILLS (default 20), SCANS (default 24),
# LOAD_SCANS (default 200; 0 skips the load part), SEED (default 1).
#
# A tiny mannequin model and scans, a 3-iteration schedule. Then
#  1. reference: one uninterrupted batch over the scans;
#  2. kills: a batch started again and again on one folder, each run killed with SIGKILL after a
#     random delay, then resumed to the end (further folders until KILLS kills have landed);
#  3. two processes sharing one folder, one of them killed at a random moment (KILLS/4 rounds),
#     the other running on; then resumed;
#  after each kill and at the end: every result.json present is complete (parses, lists files
#  that exist) and, once written, never changes (inode and content); at the end every scan has
#  one; no scan is reported "done" twice over all runs; summary.json equals the reference
#  (every field, "seconds" aside).
#  4. load: LOAD_SCANS scans in one folder, 2 processes; peak RSS (max resident set, from
#     /usr/bin/time) of each process for 10 scans and for LOAD_SCANS scans.
# Prints one line per check and exits 1 if any failed.
set -euo pipefail
cd "$(dirname "$0")/.."
baresa=$(realpath "${BARESA:-build/baresa}")
kills=${KILLS:-20}
nscans=${SCANS:-24}
load_scans=${LOAD_SCANS:-200}
seed=${SEED:-1}
work=${1:-$(mktemp -d)}
mkdir -p "$work"
work=$(realpath "$work")
RANDOM=$seed
failed=0
check() {  # check NAME CONDITION-EXIT-STATUS
  if [ "$2" -eq 0 ]; then echo "ok: $1"; else echo "FAILED: $1"; failed=1; fi
}
export POCL_CACHE_DIR=${POCL_CACHE_DIR:-$work/pocl-cache}
echo "batch_faults: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), load $(cut -d' ' -f1-3 /proc/loadavg)"

# ---- data ---------------------------------------------------------------------------------
if [ ! -f "$work/model/model.json" ]; then
  "$baresa" train --body mannequin --resolution 500 --identities 3 --frames 4 --pose-dims 6 --shape-dims 3 \
    --geodesic-iterations 5 --samples 30 --seed 3 --out "$work/model" --quiet >/dev/null
fi
if [ ! -d "$work/scans" ]; then
  # Posed bodies of held-out motions, each re-meshed as a coarse scan (about 2000 vertices).
  "$baresa" synth scans --body mannequin --resolution 500 --count "$nscans" --motions test --seed 5 \
    --out "$work/bodies" --quiet >/dev/null
  mkdir -p "$work/scans.part"
  for f in "$work"/bodies/scan_*_registration.ply; do
    name=$(basename "$f" _registration.ply)
    "$baresa" scan "$f" --out "$work/scans.part/$name.ply" --voxel 0.05 --noise 1 --seed "${name#scan_}" \
      --quiet >/dev/null
  done
  mv "$work/scans.part" "$work/scans"
fi
cat >"$work/tiny.json" <<'EOF'
{"name": "tiny", "stages": [{"sigma": 0.1, "lambda": 1e3, "kernel": "current", "iterations": 3, "points": 3}]}
EOF
opts=(--schedule "$work/tiny.json" --align none --points 3 --no-png)
scans=$(find "$work/scans" -maxdepth 1 \( -name '*.ply' -o -name '*.obj' \) ! -name '*_registration.*' | wc -l)
echo "batch_faults: $scans scans in $work/scans"

# Summary rows without the timing field, one JSON line per row (for comparison).
rows() { python3 -c '
import json, sys
s = json.load(open(sys.argv[1]))
for r in s["rows"]:
    r.pop("seconds", None)
    print(json.dumps(r, sort_keys=True))
print(json.dumps({"scans": s["scans"], "done": s["done"]}))' "$1"; }

# Every result.json under $1 parses and lists files that exist; records inode+hash per scan in
# $2 (NAME INODE SHA) and fails if a recorded one changed.
audit() {
  python3 - "$1" "$2" <<'EOF'
import hashlib, json, os, sys
out, ledger = sys.argv[1], sys.argv[2]
seen = {}
if os.path.exists(ledger):
    for line in open(ledger):
        n, ino, sha = line.split()
        seen[n] = (ino, sha)
bad = 0
for name in sorted(os.listdir(out)):
    r = os.path.join(out, name, "result.json")
    if not os.path.isfile(r):
        continue
    data = open(r, "rb").read()
    try:
        doc = json.loads(data)
        missing = [f for f in doc["files"] if not os.path.isfile(os.path.join(out, name, f))]
    except Exception as e:
        print(f"  {r}: unreadable ({e})"); bad += 1; continue
    if missing:
        print(f"  {r}: lists missing files {missing}"); bad += 1
    key = (str(os.stat(r).st_ino), hashlib.sha256(data).hexdigest())
    if name in seen and seen[name] != key:
        print(f"  {r}: rewritten after it was complete (done twice)"); bad += 1
    seen[name] = key
with open(ledger, "w") as f:
    for n, (ino, sha) in sorted(seen.items()):
        f.write(f"{n} {ino} {sha}\n")
sys.exit(1 if bad else 0)
EOF
}

# How many times each scan was reported "done" over the logs $@ (fails if any twice).
done_once() { cat "$@" | grep -o '^[^ :]*: done$' | sort | uniq -c | awk '$1 > 1 {print "  " $2 " done " $1 " times"; bad=1} END {exit bad}'; }

# ---- 1. reference -------------------------------------------------------------------------
rm -rf "$work/ref"
t0=$(date +%s.%N)
"$baresa" register "$work/model" "$work/scans" --out "$work/ref" "${opts[@]}" >"$work/ref.log" 2>&1
t1=$(date +%s.%N)
per_scan=$(echo "($t1 - $t0) / $scans" | bc -l)
printf 'batch_faults: reference batch %.1f s (%.2f s per scan, start-up included)\n' "$(echo "$t1 - $t0" | bc)" "$per_scan"
rows "$work/ref/summary.json" >"$work/ref.rows"

# A random delay in seconds, uniform in [0.05, MAX]: MAX = 2 scans' time plus 0.5 s, so a run
# is killed while loading the model, creating its context, registering or writing, and does
# about one scan per run (KILLS runs are needed).
delay() { python3 -c "import random; random.seed($1); print(round(random.uniform(0.05, $2), 3))"; }
total=$(echo "2 * $per_scan + 0.5" | bc -l)

# ---- 2. SIGKILL at random moments, then resume ----------------------------------------------
# Runs on one folder, each killed after a random delay, until the folder is complete or all
# KILLS kills have landed; then a resume run. When a folder completes before, the next kills
# go to a fresh folder (each folder checked on its own).
landed=0 round=0 folder=0
audit_fail=0 finished_fail=0 twice_fail=0 summary_fail=0
rm -rf "$work"/killed.*
while [ $landed -lt "$kills" ]; do
  folder=$((folder + 1))
  out="$work/killed.$folder"
  before=$landed
  while [ $landed -lt "$kills" ] && [ $round -lt $((kills * 4)) ]; do
    round=$((round + 1))
    "$baresa" register "$work/model" "$work/scans" --out "$out" "${opts[@]}" >"$out.run$round.log" 2>&1 &
    pid=$!
    sleep "$(delay "$seed$round" "$total")"
    if kill -9 "$pid" 2>/dev/null; then landed=$((landed + 1)); fi
    wait "$pid" 2>/dev/null || true
    audit "$out" "$out.ledger" || audit_fail=1
    [ "$(find "$out" -name result.json | wc -l)" -eq "$scans" ] && break
  done
  partial=$(find "$out" -name result.json | wc -l)
  "$baresa" register "$work/model" "$work/scans" --out "$out" "${opts[@]}" >"$out.final.log" 2>&1
  audit "$out" "$out.ledger" || audit_fail=1
  echo "batch_faults: folder $folder: $((landed - before)) SIGKILLs, $partial of $scans scans finished before resuming;" \
    "leftovers: $(find "$out" -name '*.tmp.*' | wc -l) temporary files, $(find "$out" -name '*.claim' | wc -l) claims"
  [ "$(find "$out" -name result.json | wc -l)" -eq "$scans" ] || finished_fail=1
  done_once "$out".*.log || twice_fail=1
  rows "$out/summary.json" >"$out.rows"
  diff "$work/ref.rows" "$out.rows" >/dev/null || summary_fail=1
  [ $round -ge $((kills * 4)) ] && break
done
check "kills: $landed >= $kills SIGKILLs landed ($round runs, $folder folders)" $([ $landed -ge "$kills" ]; echo $?)
check "kills: every result.json complete and never rewritten" $audit_fail
check "kills: every scan finished" $finished_fail
check "kills: no scan reported done twice" $twice_fail
check "kills: summary.json equals the uninterrupted run's (seconds aside)" $summary_fail

# ---- 3. two processes sharing the folder, one killed --------------------------------------
# Each round: a fresh folder, processes A and B started together, A killed after a random
# delay (within the first third of the batch), B left to finish, then one resume run.
rounds=$(( (kills + 3) / 4 ))
audit_fail=0 finished_fail=0 twice_fail=0 summary_fail=0
rm -rf "$work"/shared.*
for round in $(seq 1 "$rounds"); do
  out="$work/shared.$round"
  "$baresa" register "$work/model" "$work/scans" --out "$out" "${opts[@]}" >"$work/shared.$round.a.log" 2>&1 &
  a=$!
  "$baresa" register "$work/model" "$work/scans" --out "$out" "${opts[@]}" >"$work/shared.$round.b.log" 2>&1 &
  b=$!
  sleep "$(delay "7$seed$round" "$(echo "$per_scan * $scans / 3" | bc -l)")"
  kill -9 "$a" 2>/dev/null || true
  wait "$a" 2>/dev/null || true
  audit "$out" "$work/shared.$round.ledger" || audit_fail=1
  wait "$b" || true
  audit "$out" "$work/shared.$round.ledger" || audit_fail=1
  by_b=$(find "$out" -name result.json | wc -l)
  "$baresa" register "$work/model" "$work/scans" --out "$out" "${opts[@]}" >"$work/shared.$round.final.log" 2>&1
  audit "$out" "$work/shared.$round.ledger" || audit_fail=1
  echo "batch_faults: shared round $round: A killed, $by_b of $scans finished when B ended, the rest on resuming"
  [ "$(find "$out" -name result.json | wc -l)" -eq "$scans" ] || finished_fail=1
  done_once "$work"/shared.$round.*.log || twice_fail=1
  rows "$out/summary.json" >"$work/shared.$round.rows"
  diff "$work/ref.rows" "$work/shared.$round.rows" >/dev/null || summary_fail=1
done
check "shared: every result.json complete and never rewritten ($rounds rounds, one of two killed)" $audit_fail
check "shared: every scan finished" $finished_fail
check "shared: no scan reported done twice" $twice_fail
check "shared: summary.json equals the uninterrupted run's (seconds aside)" $summary_fail

# ---- 4. load: many scans, 2 processes, peak RSS -------------------------------------------
if [ "$load_scans" -gt 0 ]; then
  first=$(find "$work/scans" -maxdepth 1 \( -name '*.ply' -o -name '*.obj' \) ! -name '*_registration.*' | sort)
  peak() {  # peak N: batch over N scans (copies of the scans, renamed) with 2 processes
    local n=$1 dir="$work/load$1"
    rm -rf "$dir"
    mkdir -p "$dir/scans"
    local i=0
    while [ $i -lt "$n" ]; do
      for f in $first; do
        [ $i -ge "$n" ] && break
        cp "$f" "$dir/scans/scan_$(printf %04d $i).${f##*.}"
        i=$((i + 1))
      done
    done
    for p in 1 2; do
      /usr/bin/time -f '%M %e' -o "$dir/time$p" "$baresa" register "$work/model" "$dir/scans" --out "$dir/out" \
        "${opts[@]}" --quiet >/dev/null 2>"$dir/err$p" &
    done
    wait
    local r1 r2 done
    r1=$(cut -d' ' -f1 "$dir/time1"); r2=$(cut -d' ' -f1 "$dir/time2")
    done=$(python3 -c "import json;print(json.load(open('$dir/out/summary.json'))['done'])")
    echo "$n $r1 $r2 $done $(cut -d' ' -f2 "$dir/time1") $(cut -d' ' -f2 "$dir/time2")"
  }
  read -r n10 a10 b10 d10 s10a s10b < <(peak 10)
  read -r nN aN bN dN sNa sNb < <(peak "$load_scans")
  echo "batch_faults: load $(cut -d' ' -f1-3 /proc/loadavg)"
  echo "batch_faults: peak RSS at $n10 scans: $((a10 / 1024)) and $((b10 / 1024)) MiB ($s10a s, $s10b s; $d10 done)"
  echo "batch_faults: peak RSS at $nN scans: $((aN / 1024)) and $((bN / 1024)) MiB ($sNa s, $sNb s; $dN done)"
  m10=$(( a10 > b10 ? a10 : b10 )); mN=$(( aN > bN ? aN : bN ))
  printf 'batch_faults: peak RSS ratio %d/%d scans: %.3f\n' "$nN" "$n10" "$(echo "$mN / $m10" | bc -l)"
  check "load: all $nN scans done by 2 processes" $([ "$dN" -eq "$nN" ]; echo $?)
  check "load: peak RSS at $nN scans within 10 % of that at $n10" \
    $(python3 -c "import sys; sys.exit(0 if $mN <= 1.10 * $m10 else 1)"; echo $?)
fi
exit $failed
