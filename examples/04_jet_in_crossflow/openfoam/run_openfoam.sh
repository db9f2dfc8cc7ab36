#!/usr/bin/env bash
# Builds and runs the OpenFOAM jet in crossflow, then samples it for partrans:
#   simpleFoam (steady laminar flow), scalarTransportFoam on its frozen flux for the tracer
#   with D = 0.01 and D = 0.001, and the velocity and both tracers sampled onto a regular grid
#   as float32 VTK ImageData (sample_openfoam.py).
# Needs Debian's openfoam package (v1912) and python3-vtk9.
# Usage: run_openfoam.sh [WORK_DIR] [OUT.vti]  (env CELLS_PER_D=8, SPACING=1/6)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
work="${1:-$here/../../../build/examples/04_jet_in_crossflow/openfoam}"
out="${2:-$here/../data/jet_openfoam.vti}"
cells_per_d="${CELLS_PER_D:-8}"
spacing="${SPACING:-0.16666666666666666}"
export WM_PROJECT_DIR="${WM_PROJECT_DIR:-/usr/share/openfoam}"
command -v simpleFoam > /dev/null || { echo "run_openfoam.sh: simpleFoam not found (apt-get install openfoam)" >&2; exit 2; }
py=/usr/bin/python3

mkdir -p "$work"
work="$(cd "$work" && pwd)"
latest() { ls -1 "$1" | grep -E '^[0-9.]+$' | sort -g | tail -1; }
seconds() { date +%s.%N; }

start=$(seconds)
rm -rf "$work/flow"
$py "$here/make_case.py" "$work/flow" --cells-per-d "$cells_per_d" --iterations 2000
(cd "$work/flow" && blockMesh > log.blockMesh && checkMesh > log.checkMesh && simpleFoam > log.simpleFoam)
grep -E "SIMPLE solution converged|^End" "$work/flow/log.simpleFoam" | head -1
flow_time=$(latest "$work/flow")
flow_done=$(seconds)

tracers=()
for diffusivity in 0.01 0.001; do
  case="$work/tracer_D$diffusivity"
  rm -rf "$case"
  mkdir -p "$case/0" "$case/constant"
  cp -r "$work/flow/constant/polyMesh" "$case/constant/"
  $py "$here/make_case.py" "$case" --tracer "$diffusivity"
  cp "$work/flow/$flow_time/U" "$work/flow/$flow_time/phi" "$case/0/"
  t0=$(seconds)
  (cd "$case" && scalarTransportFoam > log.scalarTransportFoam)
  echo "scalarTransportFoam D = $diffusivity: $(awk "BEGIN{printf \"%.1f\", $(seconds) - $t0}") s"
  tracers+=(--tracer "c_D$diffusivity=$case")
done

$py "$here/sample_openfoam.py" "$out" --flow "$work/flow" "${tracers[@]}" --spacing "$spacing"
echo "OpenFOAM: flow $(awk "BEGIN{printf \"%.0f\", $flow_done - $start}") s (converged at iteration $flow_time), " \
     "all $(awk "BEGIN{printf \"%.0f\", $(seconds) - $start}") s; cases in $work; sampled field in $out"
