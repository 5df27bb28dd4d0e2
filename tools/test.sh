#!/usr/bin/env bash
# Sets everything up and runs femdem's whole test suite (labels unit, validation, slow).
# Pass a ctest label expression to run a part: tools/test.sh -L unit
set -euo pipefail
cd "$(dirname "$0")/.."
./tools/install-dependencies.sh
./tools/build.sh
cd build
ctest --output-on-failure -j "$(nproc)" "$@"
