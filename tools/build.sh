#!/usr/bin/env bash
# Configures and builds femdem (Release) in build/: everything (tests, examples, benchmarks), or
# only the targets named (tools/build.sh femdem_cli: the driver alone, what the quick start needs).
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p build
log=build/build.log
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > "$log" 2>&1 || { cat "$log"; exit 1; }
targets=()
for t in "$@"; do targets+=(--target "$t"); done
cmake --build build -j "$(nproc)" "${targets[@]}" >> "$log" 2>&1 || { tail -n 60 "$log"; exit 1; }
