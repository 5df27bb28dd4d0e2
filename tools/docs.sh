#!/usr/bin/env bash
# Builds femdem's API reference (Doxygen, from the headers' comments and docs/concepts) into
# build/docs/html; installs Doxygen from Debian when it is missing.
set -euo pipefail
cd "$(dirname "$0")/.."
./tools/install-dependencies.sh doxygen
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build build --target femdem_docs
echo "femdem: API reference in build/docs/html/index.html"
