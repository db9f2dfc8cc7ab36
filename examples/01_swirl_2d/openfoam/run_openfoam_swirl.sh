#!/usr/bin/env bash
# OpenFOAM's scalarTransportFoam on LeVeque's swirl (the case of examples/01_swirl_2d), as a
# peer of partrans: the relative L2 errors at t = T/2 and t = T of the finite-volume schemes, on
# N x N meshes.
# Needs Debian's openfoam package (v1912) and /usr/bin/python3 with numpy.
# Usage: run_openfoam_swirl.sh
#   env N_LIST="100 200"                                  meshes (N x N x 1 cells)
#       SCHEMES="linear linearUpwind limitedLinear"       div(phi,T): Gauss linear (central),
#                                                         Gauss linearUpwind grad(T), Gauss limitedLinear 1
#       COURANT=0.5   largest Courant number (sets the time step)
#       DDT=backward  time scheme (backward, CrankNicolson = CrankNicolson 0.9, Euler)
#       WORK_DIR=build/examples/01_swirl_2d/openfoam
# Writes the cases and their logs under WORK_DIR/N<N>_<scheme>/ and WORK_DIR/swirl_openfoam.json:
# per N and scheme the cells, the time step, the steps, the seconds of scalarTransportFoam (one
# process, both halves together), OpenFOAM's largest Courant number, and the relative L2 errors
# at t = T: rel_l2_centres (OpenFOAM's cell values against the bell at the cell centres),
# rel_l2_grid101 (the cell values interpolated bilinearly, zero gradient at the walls, onto the
# 101 x 101 nodes i/100 of [0,1]^2, against the bell there; the grid the project compares on) and
# rel_l2_grid101_interpolation_only (the same interpolation of the exact cell-centre values: what
# the interpolation alone adds), and the smallest and largest final cell values (min, max);
# rel_l2_half_centres, rel_l2_half_grid101, rel_l2_half_grid101_interpolation_only, min_half and
# max_half are the same at t = T/2 (the end of the first half), where the exact solution is the
# bell at the foot of each point's trajectory, traced back to t = 0 in the time-dependent flow with
# RK4 in steps of T/2000 (as the project's reference is).
#
# The flow is u = g(t) u0(x), g(t) = cos(pi t / T), T = 1.5, with
# u0 = (sin^2(pi x) sin(2 pi y), -sin^2(pi y) sin(2 pi x)); scalarTransportFoam reads a fixed U.
# In the pseudo-time s(t) = integral_0^t g = (T/pi) sin(pi t / T) the equation
# dc/dt + g(t) u0.grad c = 0 becomes dc/ds + u0.grad c = 0, the steady-flow problem: s rises from
# 0 to T/pi at t = T/2 and falls back to 0 at t = T. So each run is two cases: U = u0 from s = 0 to
# T/pi (first half), then, from its final T, U = -u0 for another T/pi (second half, a new case that
# starts afresh: the two-level time scheme does not reach back across the reversal). The time
# steps are uniform in s, not in t (a fixed dt in t would be a step g(t) dt in s, smaller near
# the reversal); this changes the time discretisation only.
# At t = T, for linearUpwind and limitedLinear the spatial error dominates: halving the time step
# (COURANT=0.25) changes rel_l2_centres by 5 to 10 % (N = 100 and 200). For Gauss linear it does
# not: its face value (c_P + c_N)/2 makes the semi-discrete operator change sign with phi, so the
# second half undoes the first exactly in space, and at t = T only the time-integration error is
# left (halving the step divides rel_l2_centres by about 4.5, 0.0075 -> 0.0017 at N = 100,
# 0.0018 -> 0.0004 at N = 200). At t = T/2 nothing is undone: rel_l2_half_centres of Gauss linear
# is 0.12 at N = 100 and 0.035 at N = 200 (min_half -0.06 and -0.02) and changes by 5 to 6 % with
# the halved step; compare the central scheme at t = T/2, not at t = T. With the halved step
# linearUpwind's rel_l2_half_centres falls by a third or more (0.068 -> 0.045 at N = 100,
# 0.018 -> 0.011 at N = 200) while its error at t = T rises; limitedLinear's changes by 1 to 3 %.
# The interpolation onto the 101 x 101 nodes alone makes 0.022 (N = 100) and 0.0057 (N = 200) at
# t = T/2, where the tracer is a thin crescent, against 0.0056 and 0.0014 at t = T.
# U is written at the cell centres (u0 there); scalarTransportFoam interpolates it linearly to the
# faces for the flux phi, as a user's case does (no phi is given). That flux is discretely
# divergence-free except in the cells along the walls (U = 0 on the walls), where the tracer is 0.
# DT = 0 (no diffusion, no fvOptions). The bell is set as its point values at the cell centres,
# and the errors compare point values throughout (a cell average differs from the centre value
# by h^2/24 times the Laplacian, of second order like the schemes).
# backward is the default time scheme: at COURANT=0.5, N = 100, it gives rel_l2_centres 0.0075
# (Gauss linear), 0.057 (linearUpwind), 0.115 (limitedLinear) against 0.025, 0.069, 0.124 for
# CrankNicolson 0.9.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../../.." && pwd)"
n_list="${N_LIST:-100 200}"
schemes="${SCHEMES:-linear linearUpwind limitedLinear}"
courant="${COURANT:-0.5}"
ddt="${DDT:-backward}"
work="${WORK_DIR:-$root/build/examples/01_swirl_2d/openfoam}"
export WM_PROJECT_DIR="${WM_PROJECT_DIR:-/usr/share/openfoam}"
command -v scalarTransportFoam > /dev/null || {
  echo "run_openfoam_swirl.sh: scalarTransportFoam not found (apt-get install openfoam)" >&2; exit 2; }
command -v blockMesh > /dev/null || { echo "run_openfoam_swirl.sh: blockMesh not found (apt-get install openfoam)" >&2; exit 2; }
py=/usr/bin/python3
helper="$here/swirl_openfoam.py"

mkdir -p "$work"
work="$(cd "$work" && pwd)"
latest() { ls -1 "$1" | grep -E '^[0-9.e+-]+$' | sort -g | tail -1; }
seconds() { date +%s.%N; }

n_json=()
for n in $n_list; do
  steps=$($py "$helper" steps --n "$n" --courant "$courant")
  dt=$($py -c "import math; print(repr(1.5 / math.pi / $steps))")
  scheme_json=()
  for scheme in $schemes; do
    run="$work/N${n}_$scheme"
    rm -rf "$run"
    $py "$helper" case "$run/first" --n "$n" --scheme "$scheme" --steps "$steps" --direction 1 --ddt "$ddt"
    (cd "$run/first" && blockMesh > log.blockMesh)
    t0=$(seconds)
    (cd "$run/first" && scalarTransportFoam > log.scalarTransportFoam)
    t1=$(seconds)
    half="$(latest "$run/first")"
    $py "$helper" case "$run/second" --n "$n" --scheme "$scheme" --steps "$steps" --direction -1 --ddt "$ddt" \
      --initial "$run/first/$half/T"
    cp -r "$run/first/constant/polyMesh" "$run/second/constant/"
    t2=$(seconds)
    (cd "$run/second" && scalarTransportFoam > log.scalarTransportFoam)
    t3=$(seconds)
    end="$(latest "$run/second")"
    s=$(awk "BEGIN{printf \"%.2f\", $t1 - $t0 + $t3 - $t2}")
    co=$(awk '/^Courant Number/ {print $NF; exit}' "$run/first/log.scalarTransportFoam")
    taken=$(( $(grep -c '^Time = ' "$run/first/log.scalarTransportFoam") + $(grep -c '^Time = ' "$run/second/log.scalarTransportFoam") ))
    err=$($py "$helper" errors "$run/second/$end/T" --half "$run/first/$half/T" --n "$n")
    echo "N = $n, $scheme: $taken steps of $dt, $s s, max Courant $co: $err"
    scheme_json+=("\"$scheme\": {\"cells\": $((n * n)), \"time_step\": $dt, \"steps\": $taken, \"seconds\": $s, \"courant_max\": $co, ${err:1:-1}}")
  done
  n_json+=("\"$n\": {$(IFS=,; echo "${scheme_json[*]}")}")
done
cat > "$work/swirl_openfoam.json" <<JSON
{"period": 1.5, "pseudo_time_per_half": $($py -c "import math; print(repr(1.5 / math.pi))"),
 "ddt": "$ddt", "courant": $courant, "initial": "point values of the bell at the cell centres",
 "runs": {$(IFS=,; echo "${n_json[*]}")}}
JSON
echo "OpenFOAM swirl: results in $work/swirl_openfoam.json"
