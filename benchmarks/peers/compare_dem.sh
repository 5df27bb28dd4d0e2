#!/usr/bin/env bash
# DEM speed against the peers, measured in one run on this machine, one core each:
# the same scenes (make_scene.py: spheres in an open box of rigid plane walls, Hooke contact with
# history, the same stiffness, friction and step) in femdem (femdem_dem_box), LAMMPS
# (gran/hooke/history, wall/gran) and LIGGGHTS (hooke/stiffness, tangential history, primitive
# walls). femdem is also timed with the box as a fixed block's faces (--mesh-walls), for information.
#
#   benchmarks/peers/compare_dem.sh [--quick]
#
# --quick runs the 1e4-sphere scenes only. FEMDEM_BUILD_DIR names an existing build (default:
# build/, configured and built here when femdem_dem_box is missing). LAMMPS and LIGGGHTS are
# installed from Debian when absent (apt-get install lammps liggghts).
# Ends with one line per scene and peer: ratio SCENE PEER R, R = femdem time / peer time per
# particle-step (below 1: femdem is faster).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
quick=0
[[ "${1:-}" == "--quick" ]] && quick=1
build="${FEMDEM_BUILD_DIR:-$root/build}"

if ! command -v lmp >/dev/null || ! command -v liggghts >/dev/null; then
  echo "installing the peers from Debian: lammps liggghts"
  sudo_cmd=""; [[ $(id -u) -ne 0 ]] && sudo_cmd="sudo"
  $sudo_cmd env DEBIAN_FRONTEND=noninteractive apt-get install -y -q lammps liggghts >/dev/null
  # apt may drop python3-vtk9 (the tests' VTU reader) to install liggghts: put femdem's set back
  "$root/tools/install-dependencies.sh" >/dev/null
fi
if [[ ! -x "$build/bin/femdem_dem_box" && ! -x "$build/benchmarks/femdem_dem_box" ]]; then
  "$root/tools/install-dependencies.sh" >/dev/null
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$build" --target femdem_dem_box -j"$(nproc)" >/dev/null
fi
femdem_box="$build/bin/femdem_dem_box"
[[ -x "$femdem_box" ]] || femdem_box="$build/benchmarks/femdem_dem_box"

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
sizes=(10000 100000)
[[ $quick -eq 1 ]] && sizes=(10000)
results=()
for kind in settled poured; do
  for n in "${sizes[@]}"; do
    steps=$(( n >= 100000 ? 300 : 2000 ))
    dir="$work/$kind-$n"
    /usr/bin/python3 "$here/make_scene.py" "$kind" "$n" "$dir" "$steps"
    cd "$dir"
    # seconds per particle-step of each code, from its own timer of the stepping loop
    fem_line=$("$femdem_box" $(cat femdem.args))
    echo "  $fem_line"
    # not a ratio (the peers' walls are planes): femdem with the box as a block's faces
    echo "  with mesh walls: $("$femdem_box" $(cat femdem.args) --mesh-walls)"
    t_femdem=$(echo "$fem_line" | sed -E 's/.*, ([0-9.e+-]+) s per particle-step.*/\1/')
    lmp_line=$(lmp -in in.lammps -log none | grep "Loop time")
    echo "  lammps: $lmp_line"
    t_lmp=$(echo "$lmp_line" | awk -v n="$n" -v s="$steps" '{print $4 / (n * s)}')
    lig_line=$(liggghts -in in.liggghts -log none | grep "Loop time")
    echo "  liggghts: $lig_line"
    t_lig=$(echo "$lig_line" | awk -v n="$n" -v s="$steps" '{print $4 / (n * s)}')
    results+=("ratio $kind-$n lammps $(awk -v a="$t_femdem" -v b="$t_lmp" 'BEGIN{printf "%.3f", a/b}')")
    results+=("ratio $kind-$n liggghts $(awk -v a="$t_femdem" -v b="$t_lig" 'BEGIN{printf "%.3f", a/b}')")
    echo "  particle-steps/s: femdem $(awk -v t="$t_femdem" 'BEGIN{printf "%.3g", 1/t}'), lammps $(awk -v t="$t_lmp" 'BEGIN{printf "%.3g", 1/t}'), liggghts $(awk -v t="$t_lig" 'BEGIN{printf "%.3g", 1/t}')"
    cd "$work"
  done
done
printf '%s\n' "${results[@]}"
