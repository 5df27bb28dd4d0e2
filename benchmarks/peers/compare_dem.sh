#!/usr/bin/env bash
# DEM speed against the peers, measured in one run on this machine, on one core and on two:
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
# Scenes: the lattice bed (settled), a random bed (random: poured once by femdem_dem_box --settle
# into BUILD/peer-beds/, then reused), spheres falling (poured). Each code runs on one core and on
# two (femdem --threads 2, the peers mpirun -np 2), twice, interleaved; the fastest run counts.
# Ends with one line per scene and peer: ratio SCENE PEER R, R = femdem time / peer time per
# particle-step on one core (below 1: femdem is faster), and ratio2 SCENE PEER R on two cores.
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
mpi_run=(mpirun -np 2)
[[ $(id -u) -eq 0 ]] && mpi_run+=(--allow-run-as-root)
beds="$build/peer-beds"   # the random beds, poured once per build tree (about 3 minutes for 1e5)
mkdir -p "$beds"
sizes=(10000 100000)
[[ $quick -eq 1 ]] && sizes=(10000)
results=()
# seconds of a code's stepping loop, by its own timer: femdem's line, or LAMMPS/LIGGGHTS' "Loop time"
femdem_seconds() { sed -E 's/.*, ([0-9.e+-]+) s, .*/\1/' <<<"$1"; }
loop_seconds() { awk '/Loop time/ {print $4}' <<<"$1"; }
best() { printf '%s\n' "$@" | sort -g | head -1; }
ratio() { awk -v a="$1" -v b="$2" 'BEGIN{printf "%.3f", a/b}'; }
for kind in settled random poured; do
  for n in "${sizes[@]}"; do
    steps=$(( n >= 100000 ? 300 : 2000 ))
    dir="$work/$kind-$n"
    if [[ $kind == random ]]; then
      bed="$beds/random-$n.csv"
      if [[ ! -s "$bed" ]]; then
        # the fall takes ~7,000 steps from the 1e5 cloud's height; the rest lets the bed come to rest
        /usr/bin/python3 "$here/make_scene.py" cloud "$n" "$work/cloud-$n" $(( n >= 100000 ? 15000 : 10000 )) >/dev/null
        echo "  pouring the random bed of $n spheres (once per build tree: $bed)"
        "$femdem_box" $(cat "$work/cloud-$n/femdem.args") --threads "$(nproc)" --settle "$bed.part" | sed 's/^/  /'
        mv "$bed.part" "$bed"
      fi
      /usr/bin/python3 "$here/make_scene.py" random "$n" "$dir" "$steps" "$bed"
    else
      /usr/bin/python3 "$here/make_scene.py" "$kind" "$n" "$dir" "$steps"
    fi
    cd "$dir"
    # two rounds, the codes interleaved, the fastest of each kept (the machine is shared)
    f1=(); f2=(); l1=(); l2=(); g1=(); g2=()
    for round in 1 2; do
      line=$("$femdem_box" $(cat femdem.args) --threads 1); f1+=("$(femdem_seconds "$line")")
      [[ $round -eq 1 ]] && echo "  $line"
      line=$("$femdem_box" $(cat femdem.args) --threads 2); f2+=("$(femdem_seconds "$line")")
      [[ $round -eq 1 ]] && echo "  $line"
      line=$(lmp -in in.lammps -log none); l1+=("$(loop_seconds "$line")")
      [[ $round -eq 1 ]] && echo "  lammps: $(grep 'Loop time' <<<"$line")"
      line=$("${mpi_run[@]}" lmp -in in.lammps -log none); l2+=("$(loop_seconds "$line")")
      [[ $round -eq 1 ]] && echo "  lammps: $(grep 'Loop time' <<<"$line")"
      line=$(liggghts -in in.liggghts -log none); g1+=("$(loop_seconds "$line")")
      [[ $round -eq 1 ]] && echo "  liggghts: $(grep 'Loop time' <<<"$line")"
      line=$("${mpi_run[@]}" liggghts -in in.liggghts -log none); g2+=("$(loop_seconds "$line")")
      [[ $round -eq 1 ]] && echo "  liggghts: $(grep 'Loop time' <<<"$line")"
    done
    # not a ratio (the peers' walls are planes): femdem with the box as a block's faces
    echo "  with mesh walls: $("$femdem_box" $(cat femdem.args) --mesh-walls)"
    F1=$(best "${f1[@]}"); F2=$(best "${f2[@]}"); L1=$(best "${l1[@]}"); L2=$(best "${l2[@]}")
    G1=$(best "${g1[@]}"); G2=$(best "${g2[@]}")
    ps=$(( n * steps ))
    echo "  particle-steps/s, 1 core: femdem $(awk -v t="$F1" -v p=$ps 'BEGIN{printf "%.3g", p/t}'), lammps $(awk -v t="$L1" -v p=$ps 'BEGIN{printf "%.3g", p/t}'), liggghts $(awk -v t="$G1" -v p=$ps 'BEGIN{printf "%.3g", p/t}')"
    echo "  particle-steps/s, 2 cores: femdem $(awk -v t="$F2" -v p=$ps 'BEGIN{printf "%.3g", p/t}'), lammps $(awk -v t="$L2" -v p=$ps 'BEGIN{printf "%.3g", p/t}'), liggghts $(awk -v t="$G2" -v p=$ps 'BEGIN{printf "%.3g", p/t}')"
    echo "  speed-up of the second core: femdem $(ratio "$F1" "$F2"), lammps $(ratio "$L1" "$L2"), liggghts $(ratio "$G1" "$G2")"
    results+=("ratio $kind-$n lammps $(ratio "$F1" "$L1")" "ratio $kind-$n liggghts $(ratio "$F1" "$G1")")
    results+=("ratio2 $kind-$n lammps $(ratio "$F2" "$L2")" "ratio2 $kind-$n liggghts $(ratio "$F2" "$G2")")
    cd "$work"
  done
done
printf '%s\n' "${results[@]}"
