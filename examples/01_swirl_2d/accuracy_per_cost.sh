#!/usr/bin/env bash
# Accuracy per cost on LeVeque's swirl (T = 1.5, cosine bell): partrans's reconstructions beside
# OpenFOAM's scalarTransportFoam, for docs/accuracy.md.
# Usage: examples/01_swirl_2d/accuracy_per_cost.sh       (after `make build`)
#   env N_LIST="100 200"   particles per axis for partrans, cells per axis for OpenFOAM
#       THREADS=1          partrans --threads (OpenFOAM runs serially)
#       OPENFOAM=run       run openfoam/run_openfoam_swirl.sh (Gauss linear and linearUpwind,
#                          backward, Courant 0.5) into OPENFOAM_DIR; `reuse`: use
#                          OPENFOAM_DIR/swirl_openfoam.json if it exists (else run)
#       OPENFOAM_DIR=build/examples/01_swirl_2d/openfoam   (run_openfoam_swirl.sh's default)
#       WORK_DIR=build/examples/01_swirl_2d/accuracy_per_cost
# partrans: N x N particles, rk4 with dt = 0.5/N (Courant 0.5 on the particle spacing at the peak
# speed 1; swirl.toml's 0.0025 at N = 200), fields on the 101 x 101 nodes at T/2 and T, no
# particle files, for rsf (m4, eps = 1.5 h; m4prime, 1.0 h) and mls2 (m4, 2.25 h; gaussian,
# 1.5 h). Errors: relative L2 on the 101 x 101 nodes i/100, at T/2 against the exact solution
# traced back to t = 0, at T against the initial bell; OpenFOAM also at its cell centres.
# Seconds: the whole partrans process, and the time partrans reports; for OpenFOAM the two
# scalarTransportFoam processes. Timings depend on the machine's load: run it on an idle machine.
# Needs /usr/bin/python3 with numpy and python3-vtk9, and (unless reused) Debian's openfoam.
# Writes WORK_DIR/accuracy_per_cost.md (the table, also printed) and WORK_DIR/accuracy_per_cost.json
# (all numbers, and the load average before and after); the partrans runs are in WORK_DIR/N<N>_*.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
n_list="${N_LIST:-100 200}"
threads="${THREADS:-1}"
openfoam="${OPENFOAM:-run}"
foam_dir="${OPENFOAM_DIR:-$root/build/examples/01_swirl_2d/openfoam}"
work="${WORK_DIR:-$root/build/examples/01_swirl_2d/accuracy_per_cost}"
partrans="$root/build/bin/partrans"
[[ -x "$partrans" ]] || { echo "accuracy_per_cost.sh: $partrans not found (make build)" >&2; exit 2; }
case "$openfoam" in run | reuse) ;; *) echo "accuracy_per_cost.sh: OPENFOAM=run or reuse" >&2; exit 2 ;; esac

if [[ "$openfoam" == run || ! -f "$foam_dir/swirl_openfoam.json" ]]; then
  N_LIST="$n_list" SCHEMES="linear linearUpwind" COURANT=0.5 DDT=backward WORK_DIR="$foam_dir" \
    "$here/openfoam/run_openfoam_swirl.sh"
else
  echo "accuracy_per_cost.sh: reusing $foam_dir/swirl_openfoam.json"
fi
mkdir -p "$work"
# shellcheck disable=SC2086  # N_LIST is a list
/usr/bin/python3 "$here/accuracy_per_cost.py" --partrans "$partrans" --case "$here/swirl.toml" --work "$work" \
  --openfoam "$foam_dir/swirl_openfoam.json" --n $n_list --threads "$threads"
echo "accuracy_per_cost.sh: results in $work/accuracy_per_cost.md and .json"
