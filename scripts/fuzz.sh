#!/usr/bin/env bash
# Builds the libFuzzer targets in fuzz/ (clang, -fsanitize=fuzzer,address,undefined, build
# folder $FUZZ_BUILD_DIR, default build-fuzz) and runs each for SECONDS (default 60), one after
# the other, niced, on a corpus seeded from tests/assets. Prints one line per target:
#   fuzz_ply: 1234567 inputs in 60 s, 0 crashes
# and exits 1 if any target crashed (the reproducer is under $FUZZ_BUILD_DIR/artifacts/).
# Exit 77 (ctest: skipped) when clang or libFuzzer is missing.
#   scripts/fuzz.sh [SECONDS] [TARGET...]      e.g. scripts/fuzz.sh 5 fuzz_ply fuzz_npy
#   FUZZ_RUNS=N scripts/fuzz.sh 0 ...          N inputs per target instead of a time limit
# Environment: FUZZ_BUILD_DIR, JOBS (default 2), CXX_FUZZ (default clang++-14 or clang++).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
build=${FUZZ_BUILD_DIR:-build-fuzz}
jobs=${JOBS:-2}
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  for f in fuzz/*.cpp; do targets+=("$(basename "$f" .cpp)"); done
fi

cxx=${CXX_FUZZ:-}
if [ -z "$cxx" ]; then
  for c in clang++-14 clang++; do command -v "$c" >/dev/null 2>&1 && { cxx=$c; break; }; done
fi
if [ -z "$cxx" ]; then echo "fuzz: SKIP: no clang++ found (install clang-14)"; exit 77; fi
probe=$(mktemp -d)
trap 'rm -rf "$probe"' EXIT
printf 'extern "C" int LLVMFuzzerTestOneInput(const unsigned char*, unsigned long) { return 0; }\n' >"$probe/p.cpp"
if ! "$cxx" -fsanitize=fuzzer,address,undefined "$probe/p.cpp" -o "$probe/p" >/dev/null 2>&1; then
  echo "fuzz: SKIP: $cxx cannot link -fsanitize=fuzzer (install libfuzzer-14-dev)"; exit 77
fi
cc=${cxx/clang++/clang}

mkdir -p "$build"
if [ ! -f "$build/CMakeCache.txt" ]; then
  CC=$cc CXX=$cxx cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBARESA_FUZZ=ON \
    -DBARESA_BUILD_TESTS=OFF -DBARESA_BUILD_BENCH=OFF \
    $(command -v ccache >/dev/null && echo -DCMAKE_CXX_COMPILER_LAUNCHER=ccache) >/dev/null
fi
nice -n 10 cmake --build "$build" -j "$jobs" --target "${targets[@]}" >"$build/build.log" 2>&1 ||
  { tail -20 "$build/build.log"; echo "fuzz: build failed (log: $build/build.log)"; exit 1; }

# Seeds: the fixtures of tests/assets by format; model folders as one file each, the parts
# joined by the separator line fuzz_model.cpp splits at.
seeds="$build/seeds"
rm -rf "$seeds"
mkdir -p "$seeds"/{fuzz_obj,fuzz_ply,fuzz_npy,fuzz_schedule,fuzz_model,fuzz_mesh_validate}
cp tests/assets/*.obj "$seeds/fuzz_obj/"
cp tests/assets/*.ply "$seeds/fuzz_ply/"
cp tests/assets/*.npy "$seeds/fuzz_npy/"
cp tests/assets/*.npy "$seeds/fuzz_mesh_validate/"
cp tests/assets/schedule_*.json "$seeds/fuzz_schedule/" 2>/dev/null || true
for d in tests/assets/model_*/; do
  [ -f "$d/model.json" ] || continue
  out="$seeds/fuzz_model/$(basename "$d")"
  { cat "$d/model.json"; printf '\n=====\n'; cat "$d/template.obj"; printf '\n=====\n'
    cat "$d/pose_basis.npy"; printf '\n=====\n'; cat "$d/shape_basis.npy"; } >"$out"
done

mkdir -p "$build/artifacts"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
failed=0
for t in "${targets[@]}"; do
  corpus="$build/corpus/$t"
  mkdir -p "$corpus"
  limit=(-max_total_time="$seconds")
  [ -n "${FUZZ_RUNS:-}" ] && limit=(-runs="$FUZZ_RUNS")
  log="$build/$t.log"
  start=$(date +%s.%N)
  rc=0
  nice -n 10 "$build/$t" "${limit[@]}" -print_final_stats=1 -rss_limit_mb=2048 -max_len=65536 \
    -artifact_prefix="$build/artifacts/$t-" "$corpus" "$seeds/$t" >"$log" 2>&1 || rc=$?
  end=$(date +%s.%N)
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  crashes=0
  [ $rc -ne 0 ] && crashes=1 && failed=1
  printf '%s: %s inputs in %.0f s, %d crashes%s\n' "$t" "${runs:-?}" "$(echo "$end - $start" | bc)" \
    "$crashes" "$([ $rc -ne 0 ] && echo " (log: $log; reproducer: $build/artifacts/$t-*)")"
done
exit $failed
