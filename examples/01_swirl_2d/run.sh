#!/usr/bin/env bash
# Runs the swirl example and draws the final concentration beside the exact solution.
# Usage: examples/01_swirl_2d/run.sh [OUTPUT_DIR]     (after `make build`)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
out="${1:-$root/build/examples/01_swirl_2d}"
"$root/build/bin/partrans" run "$here/swirl.toml" --output "$out"
/usr/bin/python3 "$root/scripts/plot_field_2d.py" --case "$here/swirl.toml" --output "$out" \
  --png "$out/swirl_final.png"
echo "demo: results in $out (ParaView: field.pvd, particles.pvd; picture: swirl_final.png)"
