#!/usr/bin/env bash
# Random fuzzing (not part of the test suite; `ctest -L fuzz_replay` replays the committed
# inputs deterministically in the normal build). Builds the libFuzzer targets fuzz/fuzz_*.cpp
# (clang, -fsanitize=fuzzer,address,undefined, build folder $FUZZ_BUILD_DIR, default
# build-fuzz) and runs them one after the other, niced, in one process each (no -jobs),
# starting from the committed corpus fuzz/corpus/<target> and the crash fixtures
# fuzz/crashes/<target>. Prints one line per target:
#   fuzz_ply: 1000000 inputs in 312 s, 0 crashes
# and exits 1 if any target crashed (the reproducer is under $FUZZ_BUILD_DIR/artifacts/;
# add it to fuzz/crashes/<target>/ with the fix).
#   scripts/fuzz.sh [SECONDS] [TARGET...]      e.g. scripts/fuzz.sh 60 fuzz_ply fuzz_npy
#   FUZZ_RUNS=1000000 scripts/fuzz.sh 0 ...    N inputs per target (with SECONDS > 0: whichever
#                                              comes first)
#   FUZZ_MERGE=1 scripts/fuzz.sh ...           afterwards, merge what grew the coverage into
#                                              fuzz/corpus/<target> (inputs <= 4 KiB)
# New inputs found while fuzzing go to $FUZZ_BUILD_DIR/corpus/<target> (kept between runs).
# Exit 77 when clang or libFuzzer is missing.
# Scratch files of the targets go to $TMPDIR (a tmpfs such as /dev/shm makes the file-based
# targets several times faster).
# Environment: FUZZ_BUILD_DIR, JOBS (build jobs, default 2), CXX_FUZZ (default clang++-14 or
# clang++), NICE (default 15), FUZZ_MAX_LEN (longest input, default 16384 bytes),
# FUZZ_NO_BUILD=1 (run the targets as built).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
build=${FUZZ_BUILD_DIR:-build-fuzz}
jobs=${JOBS:-2}
niceness=${NICE:-15}
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  for f in fuzz/fuzz_*.cpp; do targets+=("$(basename "$f" .cpp)"); done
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
    -DBARESA_BUILD_TESTS=OFF -DBARESA_BUILD_BENCH=OFF -DBARESA_BUILD_PYTHON=OFF \
    $(command -v ccache >/dev/null && echo -DCMAKE_CXX_COMPILER_LAUNCHER=ccache) >/dev/null
fi
if [ -z "${FUZZ_NO_BUILD:-}" ]; then
  nice -n "$niceness" cmake --build "$build" -j "$jobs" --target "${targets[@]}" >"$build/build.log" 2>&1 ||
    { tail -20 "$build/build.log"; echo "fuzz: build failed (log: $build/build.log)"; exit 1; }
fi

mkdir -p "$build/artifacts"
# Leaks are checked per input (libFuzzer), except for fuzz_hdf5 (the HDF5 library's own caches).
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
failed=0
for t in "${targets[@]}"; do
  corpus="$build/corpus/$t"
  mkdir -p "$corpus"
  seeds=(fuzz/corpus/"$t")
  [ -d fuzz/crashes/"$t" ] && seeds+=(fuzz/crashes/"$t")
  limit=(-max_total_time="$seconds")  # 0: no time limit
  [ -n "${FUZZ_RUNS:-}" ] && limit+=(-runs="$FUZZ_RUNS")
  extra=()
  # The HDF5 library (not instrumented) sizes allocations from file fields and handles a
  # failed malloc itself (an error, then our InputError); ASan would abort on the request.
  asan=$ASAN_OPTIONS
  # Its global allocations also stay until exit, so leak checking is off for that target.
  [ "$t" = fuzz_hdf5 ] && extra=(-detect_leaks=0) && asan="$asan:allocator_may_return_null=1:detect_leaks=0"
  log="$build/$t.log"
  start=$(date +%s.%N)
  rc=0
  ASAN_OPTIONS=$asan nice -n "$niceness" "$build/$t" "${limit[@]}" "${extra[@]}" -print_final_stats=1 \
    -rss_limit_mb=2048 -max_len="${FUZZ_MAX_LEN:-16384}" -timeout=30 -artifact_prefix="$build/artifacts/$t-" \
    "$corpus" "${seeds[@]}" >"$log" 2>&1 || rc=$?
  end=$(date +%s.%N)
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  crashes=0
  [ $rc -ne 0 ] && crashes=1 && failed=1
  printf '%s: %s inputs in %.0f s, %d crashes%s\n' "$t" "${runs:-?}" "$(echo "$end - $start" | bc)" \
    "$crashes" "$([ $rc -ne 0 ] && echo " (log: $log; reproducer: $build/artifacts/$t-*)")"
  if [ -n "${FUZZ_MERGE:-}" ] && [ $rc -eq 0 ]; then
    nice -n "$niceness" "$build/$t" -merge=1 -max_len=4096 "${extra[@]}" fuzz/corpus/"$t" "$corpus" \
      >>"$log" 2>&1 || echo "fuzz: merge of $t failed (log: $log)"
  fi
done
exit $failed
