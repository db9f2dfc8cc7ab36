#!/usr/bin/env bash
# Runs the jet in crossflow with every method on the sampled OpenFOAM field and compares each
# with OpenFOAM's tracer (compare.py): plane errors printed, figures and CSV written.
# Usage: examples/04_jet_in_crossflow/run.sh [OUTPUT_DIR] [--fine] [--diffusivity D] [--methods "plain rsf ..."]
#          [--set KEY=VALUE ...] [--tag NAME]
#   methods: plain rsf relax rsf+relax mls2 mls2+relax remesh projection advection (default: all
#   but mls2 and mls2+relax)
#   --fine: particles at the sampled grid's spacing 1/6 (8 times as many, steps of 0.04)
#   --diffusivity D: 0.01 (jet.toml's, the default) or 0.001; the runs are compared with OpenFOAM's
#   tracer of that D (c_D0.01, c_D0.001), and their folders and comparison are tagged with it
#   --set KEY=VALUE: passed to every run (after the method's own settings, so it wins); --tag NAME
#   names the runs NAME_<method> and the comparison compare_NAME_D<D> instead of coarse or fine
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
out="$root/build/examples/04_jet_in_crossflow"
methods="plain rsf relax rsf+relax remesh projection advection"
resolution=()
tag=coarse
diffusivity=0.01
extra=()
custom_tag=""
while [ $# -gt 0 ]; do
  case "$1" in
    --fine) resolution=(--set seed.spacing=0.16666666666666666 --set time.dt=0.04 --set average.every=4); tag=fine ;;
    --methods) methods="$2"; shift ;;
    --set) extra+=(--set "$2"); shift ;;
    --tag) custom_tag="$2"; shift ;;
    --diffusivity)
      diffusivity="$2"; shift
      case "$diffusivity" in 0.01|0.001) ;; *) echo "run.sh: --diffusivity: 0.01 or 0.001 (OpenFOAM's tracers)" >&2; exit 2 ;; esac ;;
    -*) echo "run.sh: unknown option $1" >&2; exit 2 ;;
    *) out="$1" ;;
  esac
  shift
done
partrans="$root/build/bin/partrans"
[ -z "$custom_tag" ] || tag="$custom_tag"
if [ "$diffusivity" != 0.01 ]; then
  resolution+=(--set "diffusion.diffusivity=$diffusivity")
  tag="${tag}_D$diffusivity"
fi
mkdir -p "$out"
"$partrans" inspect "$here/data/jet_openfoam.vti" --array velocity > "$out/inspect.txt"
grep -E "grid|divergence|rms\(div\)" "$out/inspect.txt"

runs=()
advection=""
for method in $methods; do
  name="${tag}_${method/+/_}"
  settings=()
  case "$method" in
    plain|rsf|relax|rsf+relax|mls2|mls2+relax) settings=(--set "reconstruction.method=$method" --set field.project=false) ;;
    remesh) settings=(--set reconstruction.method=plain --set remesh.every=5 --set field.project=false) ;;
    projection) settings=(--set reconstruction.method=plain --set field.project=true) ;;
    advection) settings=(--set reconstruction.method=plain --set diffusion.method=none --set output.steady_reference=true) ;;
    *) echo "run.sh: unknown method $method" >&2; exit 2 ;;
  esac
  start=$(date +%s)
  "$partrans" run "$here/jet.toml" --output "$out/$name" "${resolution[@]}" "${settings[@]}" "${extra[@]}" \
    > "$out/$name.log" 2>&1
  echo "$method: $(( $(date +%s) - start )) s; $(grep -E '^time average' "$out/$name.log")"
  if [ "$method" = advection ]; then advection="$out/$name"; else runs+=("$method=$out/$name"); fi
done

py=/usr/bin/python3
if [ ${#runs[@]} -gt 0 ]; then
  $py "$here/compare.py" --openfoam "$here/data/jet_openfoam.vti" --tracer "c_D$diffusivity" \
      --out "$out/compare_${tag%_D*}_D$diffusivity" --title "D = $diffusivity, ${tag%_D*}" "${runs[@]}"
fi
if [ -n "$advection" ]; then
  # Pure advection: against the backward-characteristics answer in the same field, and
  # against OpenFOAM's least diffusive tracer.
  $py "$here/compare.py" --openfoam "$advection/reference.vti" --tracer reference_concentration \
      --peer-label "backward characteristics" --out "$out/compare_${tag}_advection" --title "pure advection, $tag" \
      "advection=$advection"
  $py "$here/compare.py" --openfoam "$here/data/jet_openfoam.vti" --tracer c_D0.001 --out "$out/compare_${tag}_D0.001" \
      --title "pure advection against OpenFOAM D = 0.001, $tag" "advection=$advection" \
      --reference "backward characteristics=$advection"
fi
echo "jet in crossflow: results in $out (compare_*/: symmetry_plane.png, cross_planes.png, trajectory.png, planes.csv)"
