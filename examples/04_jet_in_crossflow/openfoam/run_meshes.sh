#!/usr/bin/env bash
# OpenFOAM's jet in crossflow on coarser meshes than the reference (data/jet_openfoam.vti, the
# finest mesh of run_reference.sh: 12 cells across the exit), to find the mesh at which its plane
# error matches partrans' (docs/jet-in-crossflow.md, "OpenFOAM at coarser meshes";
# bench/run_bench.py's whole-run table uses these cases).
#
# For each N, run_openfoam.sh with CELLS_PER_D=N into build/examples/04_jet_in_crossflow/openfoam_cN
# (its own simpleFoam flow, both tracers, sampled to openfoam_cN/jet_openfoam.vti; the shipped
# data/jet_openfoam.vti is never written); where run_reference.sh has already made that mesh
# (reference_cN/), its case is taken instead of running it again. Then compare.py: each mesh's
# c_D0.01 against the shipped reference's, at the nodes of partrans' coarse output grid (spacing
# 1/3), the planes and norm of the partrans rows. Writes build/examples/04_jet_in_crossflow/compare_openfoam_meshes/
# (planes.csv, meshes.md) and prints the table.
#
# Usage: run_meshes.sh [--compare-only] [N ...]   (default N: 2 3 4 5 6 7 8 9 10; about 5 minutes
#   when 6 and 8 come from run_reference.sh)
#   --compare-only: no OpenFOAM runs, only the comparison of the cases already there.
#   Environment as for run_openfoam.sh (TRACER_RESIDUAL=1e-6, TRACER_ITERATIONS=500, SPACING): the
#   tracers are iterated to convergence, and a mesh whose tracer does not converge stops the script.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
example="$(cd "$here/.." && pwd)"
root="$(cd "$example/../.." && pwd)"
build="$root/build/examples/04_jet_in_crossflow"
run=true
meshes=()
for arg in "$@"; do
  case "$arg" in
    --compare-only) run=false ;;
    -*) echo "run_meshes.sh: unknown option $arg" >&2; exit 2 ;;
    *) meshes+=("$arg") ;;
  esac
done
[ ${#meshes[@]} -gt 0 ] || meshes=(2 3 4 5 6 7 8 9 10)
py=/usr/bin/python3

fields=()
for n in "${meshes[@]}"; do
  work="$build/openfoam_c$n"
  if [ ! -f "$work/jet_openfoam.vti" ] && [ -f "$build/reference_c$n/jet_openfoam.vti" ]; then
    work="$build/reference_c$n"
    echo "== CELLS_PER_D=$n: run_reference.sh's case $work"
  elif $run; then
    echo "== CELLS_PER_D=$n"
    CELLS_PER_D="$n" "$here/run_openfoam.sh" "$work" "$work/jet_openfoam.vti"
  fi
  [ -f "$work/jet_openfoam.vti" ] || { echo "run_meshes.sh: $work/jet_openfoam.vti missing (run without --compare-only)" >&2; exit 2; }
  fields+=(--field "OpenFOAM $n/D=$work/jet_openfoam.vti")
done

out="$build/compare_openfoam_meshes"
$py "$example/compare.py" --openfoam "$example/data/jet_openfoam.vti" --tracer c_D0.01 --out "$out" \
    --grid-spacing 0.3333333333333333 --title "OpenFOAM meshes against the reference" "${fields[@]}"

# The table of docs/jet-in-crossflow.md: planes.csv with each case's run_openfoam.json.
$py - "$out" "$build" "${meshes[@]}" <<'EOF'
import csv, json, sys
from pathlib import Path
out, build, meshes = Path(sys.argv[1]), Path(sys.argv[2]), sys.argv[3:]
rows = {r["run"]: r for r in csv.DictReader(open(out / "planes.csv"))}
lines = ["| cells across the exit | cells | y = 0 | x = 2 | x = 4 | x = 6 | x = 8 | x = 10 | mean x = 2..10 "
         "| simpleFoam iterations (converged) | simpleFoam | scalarTransportFoam D = 0.01 |",
         "|" + "---|" * 12]
for n in meshes:
    r = rows[f"OpenFOAM {n}/D"]
    work = build / f"openfoam_c{n}"
    if not (work / "jet_openfoam.vti").exists():
        work = build / f"reference_c{n}"
    info = json.loads((work / "run_openfoam.json").read_text())
    tracer = info["scalarTransportFoam"]["c_D0.01"]
    errors = [float(r[k]) for k in ("symmetry_plane", "x=2", "x=4", "x=6", "x=8", "x=10", "cross_planes_mean")]
    lines.append(f"| {n} | {info['cells']:,} | ".replace(",", " ") + " | ".join(f"{e:.3f}" for e in errors) +
                 f" | {info['simpleFoam_iterations']} ({'yes' if info['simpleFoam_converged'] else 'no'}) | "
                 f"{info['simpleFoam_seconds']:.1f} s | {tracer['seconds']:.1f} s ({tracer['iterations']} iterations) |")
(out / "meshes.md").write_text("\n".join(lines) + "\n")
print("\n".join(lines))
print(f"run_meshes.sh: table in {out / 'meshes.md'}")
EOF
