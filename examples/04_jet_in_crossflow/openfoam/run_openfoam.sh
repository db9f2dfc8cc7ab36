#!/usr/bin/env bash
# Builds and runs the OpenFOAM jet in crossflow, then samples it for partrans:
#   simpleFoam (steady laminar flow), scalarTransportFoam on its frozen flux for the tracer
#   with D = 0.01 and D = 0.001, and the velocity and both tracers sampled onto a regular grid
#   as float32 VTK ImageData (sample_openfoam.py).
# Needs Debian's openfoam package (v1912) and python3-vtk9.
# Usage: run_openfoam.sh [WORK_DIR] [OUT.vti]
#   env CELLS_PER_D=8, SPACING=1/6; TRACER_RESIDUAL=1e-6, TRACER_ITERATIONS=500: scalarTransportFoam
#   iterates until T's initial residual is below TRACER_RESIDUAL, at most TRACER_ITERATIONS; if a
#   tracer has not converged by then, the script says so and exits with status 3 before sampling
#   (OUT.vti is not written). TRACER_RESIDUAL=0: no residual control, exactly TRACER_ITERATIONS.
#   WORK_DIR defaults to build/examples/04_jet_in_crossflow/openfoam_cN (N = CELLS_PER_D) and OUT.vti
#   to WORK_DIR/jet_openfoam.vti. It never writes the shipped data/jet_openfoam.vti: that is the
#   finest mesh of run_reference.sh (its --ship copies it there).
#   MAP_FROM=CASE: start simpleFoam from the latest time of the converged flow case CASE (another
#   mesh of the same domain), mapped with mapFields -consistent, instead of the uniform crossflow;
#   each tracer likewise starts from CASE's sibling tracer_D<DT>/ where it exists. The answer is
#   the same converged flow; only the iterations to reach it fall (run_reference.sh).
#   REUSE_FLOW=1: keep WORK_DIR/flow where its simpleFoam converged on this mesh (a rerun after a
#   failed tracer or sampling), else run it as usual.
# Besides the cases and OUT.vti it writes WORK_DIR/run_openfoam.json: cells, cells across the exit,
# simpleFoam iterations and whether it converged, and for each solver its seconds (and for each
# tracer its iterations, last initial residual and whether it converged).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
cells_per_d="${CELLS_PER_D:-8}"
spacing="${SPACING:-0.16666666666666666}"
tracer_residual="${TRACER_RESIDUAL:-1e-6}"
tracer_iterations="${TRACER_ITERATIONS:-500}"
tracer_options=(--tracer-residual "$tracer_residual" --tracer-iterations "$tracer_iterations")
residual_control=$(awk "BEGIN{print ($tracer_residual > 0) ? \"true\" : \"false\"}")
shipped="$(cd "$here/../data" && pwd)/jet_openfoam.vti"
work="${1:-$here/../../../build/examples/04_jet_in_crossflow/openfoam_c$cells_per_d}"
out="${2:-$work/jet_openfoam.vti}"
export WM_PROJECT_DIR="${WM_PROJECT_DIR:-/usr/share/openfoam}"
command -v simpleFoam > /dev/null || { echo "run_openfoam.sh: simpleFoam not found (apt-get install openfoam)" >&2; exit 2; }
py=/usr/bin/python3

mkdir -p "$work" "$(dirname "$out")"
work="$(cd "$work" && pwd)"
out="$(cd "$(dirname "$out")" && pwd)/$(basename "$out")"
if [ "$out" = "$shipped" ]; then
  echo "run_openfoam.sh: would overwrite the shipped $shipped; give another OUT.vti (run_reference.sh --ship makes it)" >&2
  exit 2
fi
map_from="${MAP_FROM:-}"
[ -z "$map_from" ] || map_from="$(cd "$map_from" && pwd)"
latest() { ls -1 "$1" | grep -E '^[0-9.]+$' | sort -g | tail -1; }
seconds() { date +%s.%N; }
elapsed() { awk "BEGIN{printf \"%.1f\", $(seconds) - $1}"; }

start=$(seconds)
reuse=false
if [ "${REUSE_FLOW:-0}" = 1 ] && [ -f "$work/flow/log.simpleFoam" ] && grep -q "SIMPLE solution converged" "$work/flow/log.simpleFoam" &&
   [ -f "$work/run_openfoam.flow.json" ] && grep -q "\"cells_per_d\": $cells_per_d," "$work/run_openfoam.flow.json"; then
  reuse=true
fi
if $reuse; then
  echo "simpleFoam: reusing the converged flow in $work/flow"
  simple_seconds=$(awk -F'"simpleFoam_seconds": ' '{split($2, a, /[,}]/); print a[1]}' "$work/run_openfoam.flow.json")
  cells=$(awk '$1 == "cells:" {print $2; exit}' "$work/flow/log.checkMesh")
else
  rm -rf "$work/flow"
  $py "$here/make_case.py" "$work/flow" --cells-per-d "$cells_per_d" --iterations 2000
  (cd "$work/flow" && blockMesh > log.blockMesh && checkMesh > log.checkMesh)
  if [ -n "$map_from" ]; then
    (cd "$work/flow" && mapFields "$map_from" -consistent -sourceTime latestTime > log.mapFields)
    echo "simpleFoam starts from $map_from (latest time), mapped"
  fi
  cells=$(awk '$1 == "cells:" {print $2; exit}' "$work/flow/log.checkMesh")
  t0=$(seconds)
  (cd "$work/flow" && simpleFoam > log.simpleFoam)
  simple_seconds=$(elapsed "$t0")
  echo "{\"cells_per_d\": $cells_per_d, \"simpleFoam_seconds\": $simple_seconds}" > "$work/run_openfoam.flow.json"
fi
flow_time=$(latest "$work/flow")
if grep -q "SIMPLE solution converged" "$work/flow/log.simpleFoam"; then converged=true; else converged=false; fi
echo "simpleFoam: $simple_seconds s, $flow_time iterations, converged: $converged"
flow_done=$(seconds)

tracers=()
tracer_json=()
unconverged=()
for diffusivity in 0.01 0.001; do
  case="$work/tracer_D$diffusivity"
  rm -rf "$case"
  mkdir -p "$case/0" "$case/constant"
  cp -r "$work/flow/constant/polyMesh" "$case/constant/"
  $py "$here/make_case.py" "$case" --tracer "$diffusivity" "${tracer_options[@]}"
  if [ -n "$map_from" ] && [ -d "$map_from/../tracer_D$diffusivity" ]; then
    # Before U and phi are copied: mapFields maps every field it finds, and this mesh's own flow
    # must win.
    (cd "$case" && mapFields "$map_from/../tracer_D$diffusivity" -consistent -sourceTime latestTime > log.mapFields)
  fi
  cp "$work/flow/$flow_time/U" "$work/flow/$flow_time/phi" "$case/0/"
  t0=$(seconds)
  (cd "$case" && scalarTransportFoam > log.scalarTransportFoam)
  s=$(elapsed "$t0")
  iterations=$(latest "$case")
  residual=$(grep "Solving for T" "$case/log.scalarTransportFoam" | tail -1 | sed -E 's/.*Initial residual = ([^,]*),.*/\1/')
  if grep -q "SIMPLE solution converged" "$case/log.scalarTransportFoam"; then
    tracer_converged=true
  else
    tracer_converged=false
    $residual_control && unconverged+=("D = $diffusivity ($iterations iterations, last initial residual $residual)")
  fi
  echo "scalarTransportFoam D = $diffusivity: $s s, $iterations iterations, last initial residual $residual," \
       "converged: $tracer_converged"
  tracers+=(--tracer "c_D$diffusivity=$case")
  tracer_json+=("\"c_D$diffusivity\": {\"seconds\": $s, \"iterations\": $iterations, \"last_initial_residual\": $residual, \"converged\": $tracer_converged}")
done
write_json() {
  cat > "$work/run_openfoam.json" <<JSON
{"cells_per_d": $cells_per_d, "cells": $cells, "simpleFoam_iterations": $flow_time,
 "simpleFoam_converged": $converged, "simpleFoam_seconds": $simple_seconds,
 "tracer_residual": $tracer_residual, "tracer_max_iterations": $tracer_iterations,
 "scalarTransportFoam": {$(IFS=,; echo "${tracer_json[*]}")},
 "sampled": $1, "spacing": $spacing}
JSON
}
if ! $residual_control; then
  echo "run_openfoam.sh: WARNING: TRACER_RESIDUAL=$tracer_residual: the tracers ran a fixed $tracer_iterations" \
       "iterations and are not checked for convergence (see the last initial residuals above)" >&2
fi
if [ ${#unconverged[@]} -gt 0 ]; then
  write_json null
  {
    echo "run_openfoam.sh: ERROR: scalarTransportFoam did not converge to an initial residual of $tracer_residual" \
         "within $tracer_iterations iterations:"
    for u in "${unconverged[@]}"; do echo "  $u"; done
    echo "  $out not written (TRACER_ITERATIONS raises the cap; the cases are in $work)"
  } >&2
  exit 3
fi

$py "$here/sample_openfoam.py" "$out" --flow "$work/flow" "${tracers[@]}" --spacing "$spacing"
write_json "\"$out\""
echo "OpenFOAM: $cells cells ($cells_per_d across the exit), flow $(awk "BEGIN{printf \"%.0f\", $flow_done - $start}") s" \
     "(converged: $converged, at iteration $flow_time), all $(awk "BEGIN{printf \"%.0f\", $(seconds) - $start}") s;" \
     "cases in $work; sampled field in $out"
