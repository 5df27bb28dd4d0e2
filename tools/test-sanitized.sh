#!/usr/bin/env bash
# Builds femdem and its unit tests with AddressSanitizer and UndefinedBehaviorSanitizer
# (FEMDEM_SANITIZE, in build-sanitize/: -O1, assertions on) and runs the `unit` label under them:
# any out-of-bounds access, use after free, leak, signed overflow or misaligned load fails the
# test that made it. .ci/run runs this after the full suite. Pass a ctest label expression or
# other ctest arguments to run a part: tools/test-sanitized.sh -R checkpoint
set -euo pipefail
cd "$(dirname "$0")/.."
./tools/install-dependencies.sh
build=build-sanitize
mkdir -p "$build"
log=$build/build.log
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1" -DFEMDEM_SANITIZE=ON \
  -DFEMDEM_BUILD_EXAMPLES=OFF -DFEMDEM_BUILD_BENCHMARKS=OFF > "$log" 2>&1 || { cat "$log"; exit 1; }
cmake --build "$build" -j "$(nproc)" >> "$log" 2>&1 || { tail -n 60 "$log"; exit 1; }
cd "$build"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
if (($# == 0)); then set -- -L unit; fi
ctest --output-on-failure -j "$(nproc)" "$@"
