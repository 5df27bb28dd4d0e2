#!/usr/bin/env bash
# Builds femdem, its driver and its tests with clang 14 (Debian's clang-14, installed when
# missing) in build-clang/ and runs the `unit` label: the portability check of a C++20 code that
# users compile with either compiler. clang before 16 compiles the shipped Simulators where they
# are used (FEMDEM_EXPLICIT_SIMULATORS, shipped_simulators.hpp), so this build takes longer.
set -euo pipefail
cd "$(dirname "$0")/.."
./tools/install-dependencies.sh clang-14 libomp-14-dev
build=build-clang
mkdir -p "$build"
log=$build/build.log
CXX=clang++-14 CC=clang-14 cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DFEMDEM_BUILD_BENCHMARKS=OFF \
  > "$log" 2>&1 || { cat "$log"; exit 1; }
cmake --build "$build" -j "$(nproc)" >> "$log" 2>&1 || { grep -m 20 -A 3 'error' "$log"; exit 1; }
cd "$build"
if (($# == 0)); then set -- -L unit; fi
ctest --output-on-failure -j "$(nproc)" "$@"
