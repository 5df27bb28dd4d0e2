#!/usr/bin/env bash
# Fuzzes femdem's readers with libFuzzer (clang 14; AddressSanitizer, UndefinedBehaviorSanitizer
# and LeakSanitizer): the scene reader, the Gmsh reader (2.2 and 4.1 ASCII, as 2D and 3D meshes)
# and the particle CSV reader, each for SECONDS (default 60) from its corpus in tests/fuzz/corpus/.
#
#   tools/fuzz.sh [SECONDS]
#
# Exits non-zero on any crash, uncaught exception, leak, timeout (10 s for one input), memory
# blow-up (2 GiB) or sanitizer report, and names the input that caused it
# (build-fuzz/findings/TARGET/); once fixed, copy that input into tests/fuzz/regressions/TARGET/,
# where the unit test `fuzz regressions` replays it. New inputs the fuzzer finds interesting go to
# build-fuzz/corpus/TARGET/ (not to the repository).
set -euo pipefail
seconds=${1:-60}
if ! [[ $seconds =~ ^[0-9]+$ ]] || ((seconds < 1)); then
  echo "usage: tools/fuzz.sh [SECONDS]   (SECONDS: a positive whole number)" >&2
  exit 2
fi
cd "$(dirname "$0")/.."
./tools/install-dependencies.sh clang-14 libfuzzer-14-dev
build=build-fuzz
targets=(scene gmsh particles)
log=$build/build.log
mkdir -p "$build"
cmake -S . -B "$build" -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_BUILD_TYPE=Release -DFEMDEM_FUZZ=ON \
  -DFEMDEM_BUILD_TESTS=OFF -DFEMDEM_BUILD_EXAMPLES=OFF -DFEMDEM_BUILD_BENCHMARKS=OFF > "$log" 2>&1 || { cat "$log"; exit 1; }
cmake --build "$build" -j "$(nproc)" --target "${targets[@]/#/fuzz_}" >> "$log" 2>&1 || { tail -n 60 "$log"; exit 1; }

status=0
for t in "${targets[@]}"; do
  work=$build/corpus/$t
  findings=$build/findings/$t
  mkdir -p "$work" "$findings"
  run_log=$build/fuzz_$t.log
  echo "fuzz: $t for $seconds s (corpus tests/fuzz/corpus/$t, log $run_log)"
  if ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$build/tests/fuzz/fuzz_$t" "$work" "tests/fuzz/corpus/$t" -max_total_time="$seconds" -timeout=10 \
    -rss_limit_mb=2048 -malloc_limit_mb=2048 -max_len=65536 -artifact_prefix="$findings/" -print_final_stats=1 \
    > "$run_log" 2>&1; then
    grep -E "^stat::number_of_executed_units|^stat::new_units_added" "$run_log" | sed "s/^/fuzz: $t: /"
  else
    status=1
    echo "fuzz: $t FAILED — the input is in $findings/:"
    ls "$findings"
    grep -E "ERROR|SUMMARY|==[0-9]+==|terminate|runtime error" "$run_log" | head -n 20 || tail -n 30 "$run_log"
  fi
done
if ((status == 0)); then echo "fuzz: OK, ${#targets[@]} targets, $seconds s each, no finding"; fi
exit $status
