#!/usr/bin/env bash
# The jet's reference and its error (docs/jet-in-crossflow.md, "The reference and its error"):
# OpenFOAM at 8, 9, 10 and 12 cells across the exit, each mesh with its own converged simpleFoam
# flow and both tracers (D = 0.01, 0.001) iterated to convergence, each finer mesh started from
# the coarser one's converged flow and tracers (mapFields; MAP_FROM of run_openfoam.sh), all
# sampled onto the same 1/6 grid as data/jet_openfoam.vti. Then reference.py: the observed
# order and the finest mesh's estimated error per plane (Richardson), and reference/ with
#   jet_reference.vti   the finest mesh's velocity and tracers (the flow partrans is given when
#                       it is compared with this reference), and the Richardson-extrapolated
#                       tracers c_D*_extrapolated
#   reference.csv, reference.md, reference.json   per tracer and plane: the meshes' differences,
#                       the observed order, the finest mesh's estimated error; the trajectories
# Needs Debian's openfoam (v1912) and python3-vtk9, python3-scipy.
#
# Usage: run_reference.sh [--compare-only | --resume] [--ship] [N1 N2 N3 ...]   (default 8 9 10 12; three or
#   more meshes, coarse to fine)
#   --compare-only: no OpenFOAM runs, only reference.py on the cases there.
#   --resume: keep the meshes already sampled, and a mesh's converged flow (REUSE_FLOW=1 of
#   run_openfoam.sh); run what is missing.
#   --ship: copy the finest mesh's sampled file to data/jet_openfoam.vti, the example's field.
#   Cases in build/examples/04_jet_in_crossflow/reference_cN/, results in
#   build/examples/04_jet_in_crossflow/reference/. Environment as run_openfoam.sh (TRACER_RESIDUAL,
#   TRACER_ITERATIONS). About 10 minutes on 2 cores, most of it the 10- and 12-cell simpleFoam (16
#   cells: its simpleFoam stalls, see the docs).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
example="$(cd "$here/.." && pwd)"
root="$(cd "$example/../.." && pwd)"
build="$root/build/examples/04_jet_in_crossflow"
run=true
resume=false
ship=false
meshes=()
for arg in "$@"; do
  case "$arg" in
    --compare-only) run=false ;;
    --resume) resume=true ;;
    --ship) ship=true ;;
    -*) echo "run_reference.sh: unknown option $arg" >&2; exit 2 ;;
    *) meshes+=("$arg") ;;
  esac
done
[ ${#meshes[@]} -gt 0 ] || meshes=(8 9 10 12)
[ ${#meshes[@]} -ge 3 ] || { echo "run_reference.sh: give three meshes or more (cells across the exit), coarse to fine" >&2; exit 2; }
py=/usr/bin/python3

previous=""
fields=()
for n in "${meshes[@]}"; do
  work="$build/reference_c$n"
  if $run && ! { $resume && [ -f "$work/jet_openfoam.vti" ]; }; then
    echo "== $n cells across the exit${previous:+, started from $previous}"
    REUSE_FLOW=$($resume && echo 1 || echo 0) MAP_FROM="$previous" CELLS_PER_D="$n" "$here/run_openfoam.sh" "$work" "$work/jet_openfoam.vti"
  fi
  [ -f "$work/jet_openfoam.vti" ] || { echo "run_reference.sh: $work/jet_openfoam.vti missing (run without --compare-only)" >&2; exit 2; }
  previous="$work/flow"
  fields+=("$n=$work/jet_openfoam.vti")
done
$py "$here/reference.py" --out "$build/reference" "${fields[@]}"
if $ship; then
  cp "$work/jet_openfoam.vti" "$example/data/jet_openfoam.vti"
  echo "run_reference.sh: $work/jet_openfoam.vti copied to $example/data/jet_openfoam.vti"
fi
