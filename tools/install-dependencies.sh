#!/usr/bin/env bash
# Installs femdem's build and run dependencies from Debian 12's packages, only those missing.
# Extra package names as arguments are installed too (tools/fuzz.sh: clang-14 libfuzzer-14-dev).
set -euo pipefail
packages=(
  g++ cmake make                 # the toolchain
  libeigen3-dev                  # Eigen 3.4
  libcgal-dev                    # CGAL 5.5 (exact predicates; pulls GMP, MPFR, Boost headers)
  libfmt-dev                     # fmt 9
  libtomlplusplus-dev            # toml++ 3 (scene files)
  catch2                         # Catch2 2.13 (tests)
  libbenchmark-dev               # Google Benchmark (benchmarks/)
  gmsh                           # meshes .geo scripts at run time
  libopenmpi-dev openmpi-bin     # MPI: mpirun -np N femdem run (core/communicator.hpp)
  libmetis-dev                   # METIS: the element partition of a run over ranks
  python3 python3-numpy python3-matplotlib python3-meshio python3-vtk9  # charts; VTU read-back (meshio, and VTK: ParaView's reader) in tests
  "$@"
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  echo "femdem: all dependencies are installed"
  exit 0
fi
echo "femdem: installing ${missing[*]}"
sudo=""
if [[ $(id -u) -ne 0 ]]; then sudo="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" > /dev/null
echo "femdem: dependencies installed"
