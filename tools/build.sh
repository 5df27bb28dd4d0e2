#!/usr/bin/env bash
# Configures and builds femdem (Release) in build/, with tests, examples and benchmarks.
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p build
log=build/build.log
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > "$log" 2>&1 || { cat "$log"; exit 1; }
cmake --build build -j "$(nproc)" >> "$log" 2>&1 || { tail -n 60 "$log"; exit 1; }
