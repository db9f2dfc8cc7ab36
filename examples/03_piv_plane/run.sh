#!/usr/bin/env bash
# Runs the PIV-plane case with every correction method and draws the results side by side.
# Usage: examples/03_piv_plane/run.sh [OUTPUT_DIR]     (after `make build`)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
out="${1:-$root/build/examples/03_piv_plane}"
mkdir -p "$out"
"$root/build/bin/partrans" inspect "$here/insight_soapfilm.vec" | tee "$out/inspect.txt"
runs=()
for method in plain rsf relax rsf+relax projection; do
  tag="${method/+/_}"
  case_file="$out/$tag.toml"
  # The same case with another method; the field file by its absolute path.
  sed -e "s|^file = \"insight_soapfilm.vec\"|file = \"$here/insight_soapfilm.vec\"|" \
      -e "s|^method = \"plain\".*|method = \"${method/projection/plain}\"|" \
      -e "s|^# project = true.*|$([ "$method" = projection ] && echo 'project = true')|" \
      "$here/piv_plane.toml" > "$case_file"
  "$root/build/bin/partrans" run "$case_file" --output "$out/$tag" | tee "$out/$tag.log" | grep -E "residual|relax  |outflow|no data"
  runs+=("$out/$tag:$method")
done
/usr/bin/python3 "$root/scripts/plot_methods_2d.py" --png "$out/piv_plane_methods.png" "${runs[@]}"
echo "piv plane: results in $out (picture: piv_plane_methods.png; one folder per method)"
