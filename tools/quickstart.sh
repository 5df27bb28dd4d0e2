#!/usr/bin/env bash
# Sets everything up on a fresh Debian 12 machine and runs femdem's main example with its chart.
set -euo pipefail
cd "$(dirname "$0")/.."
./tools/install-dependencies.sh
echo "femdem: building the driver (a few minutes the first time; tools/test.sh builds the rest)"
./tools/build.sh femdem_cli
example=examples/uniaxial_compression   # the seed's rock uniaxial compression (about two minutes, and 1.5 for the Y)
./build/bin/femdem run "$example/scene.toml"
/usr/bin/python3 "$example/plot.py" "$example/out"
# the same rock with a heterogeneous strength between gripping platens: the seed's Y-type band
./build/bin/femdem run "$example/scene_heterogeneous.toml" --out "$example/out_heterogeneous"
/usr/bin/python3 "$example/plot.py" "$example/out_heterogeneous"
echo "femdem: outputs in $example/out (open blocks.pvd in ParaView; the charts are stress_strain.png and failed_elements.png)"
echo "femdem: the Y-type band of the heterogeneous sample in $example/out_heterogeneous/failed_elements.png"
