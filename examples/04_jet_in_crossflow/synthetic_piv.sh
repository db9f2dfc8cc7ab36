#!/usr/bin/env bash
# Synthetic PIV: the jet in crossflow (coarse, jet.toml) in its OpenFOAM field degraded as a PIV
# measurement would be (field.window, noise, stride, missing; docs/case-file.md, "Synthetic
# PIV"), for each degradation level and each method; every run compared with OpenFOAM's tracer
# c_D0.01 and with the same method's run in the clean field (compare.py --against). Writes
# OUTPUT_DIR/table.md: the plane errors, the field's divergence from each run's log, wall times.
# Usage: examples/04_jet_in_crossflow/synthetic_piv.sh [OUTPUT_DIR] [--methods "plain rsf ..."]
#          [--levels "clean mild ..."] [--jobs N]
#   methods: plain rsf relax rsf+relax remesh projection mls2 mls2+relax (default: all but
#     mls2+relax), set as run.sh sets them
#   levels: clean mild medium strong (default: all), each "window noise stride missing" in the
#     variables LEVEL_CLEAN, LEVEL_MILD, ... (environment; a new level NAME is LEVEL_NAME)
#   --jobs N: runs at a time, each with (cores / N) threads
#   PARTRANS: the partrans binary (default build/bin/partrans); SEED: field.noise_seed (1)
# The lost vectors are filled (field.invalid = "fill"). Each coarse run takes 10-60 s (mls2
# about 5 times more): the whole matrix is 28 runs.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
out="$root/build/examples/04_jet_in_crossflow/synthetic_piv"
methods="plain rsf relax rsf+relax remesh projection mls2"
levels="clean mild medium strong"
jobs=1
#              window noise  stride missing
: "${LEVEL_CLEAN:=1 0 1 0}"
: "${LEVEL_MILD:=2 0.01 1 0.01}"
: "${LEVEL_MEDIUM:=3 0.025 2 0.03}"
: "${LEVEL_STRONG:=4 0.05 2 0.05}"
export LEVEL_CLEAN LEVEL_MILD LEVEL_MEDIUM LEVEL_STRONG
seed="${SEED:-1}"
while [ $# -gt 0 ]; do
  case "$1" in
    --methods) methods="$2"; shift ;;
    --levels) levels="$2"; shift ;;
    --jobs) jobs="$2"; shift ;;
    -*) echo "synthetic_piv.sh: unknown option $1" >&2; exit 2 ;;
    *) out="$1" ;;
  esac
  shift
done
partrans="${PARTRANS:-$root/build/bin/partrans}"
[ -x "$partrans" ] || { echo "synthetic_piv.sh: no $partrans (make build, or set PARTRANS)" >&2; exit 2; }
case "$jobs" in ''|*[!0-9]*|0) echo "synthetic_piv.sh: --jobs expects a positive integer" >&2; exit 2 ;; esac
threads=$(( $(nproc) / jobs )); [ "$threads" -ge 1 ] || threads=1
mkdir -p "$out"

level_spec() {  # the "window noise stride missing" of level $1
  local level="$1" var
  var="LEVEL_$(echo "$level" | tr '[:lower:]' '[:upper:]')"
  local spec="${!var:-}" words
  read -r -a words <<< "$spec"
  if [ ${#words[@]} -ne 4 ]; then
    echo "synthetic_piv.sh: level $level: set $var to \"window noise stride missing\"" >&2
    return 2
  fi
  echo "$spec"
}
method_settings() {  # the --set options of method $1 (as run.sh)
  case "$1" in
    plain|rsf|relax|rsf+relax|mls2|mls2+relax) echo "--set reconstruction.method=$1 --set field.project=false" ;;
    remesh) echo "--set reconstruction.method=plain --set remesh.every=5 --set field.project=false" ;;
    projection) echo "--set reconstruction.method=plain --set field.project=true" ;;
    *) echo "synthetic_piv.sh: unknown method $1" >&2; return 2 ;;
  esac
}
for level in $levels; do level_spec "$level" > /dev/null; done
for method in $methods; do method_settings "$method" > /dev/null; done

run_one() {  # level method: runs into $out/<level>_<method>, its log and wall time beside it
  local level="$1" method="$2" name="$1_${2/+/_}"
  local window noise stride missing
  read -r window noise stride missing <<< "$(level_spec "$level")"
  local settings=(--set "field.window=$window" --set "field.noise=$noise" --set "field.stride=$stride"
                  --set "field.missing=$missing" --set 'field.invalid="fill"')
  if [ "$noise" != 0 ] || [ "$missing" != 0 ]; then settings+=(--set "field.noise_seed=$seed"); fi
  local start end status=0
  start=$(date +%s.%N)
  # shellcheck disable=SC2046  # method_settings gives words
  "$partrans" run "$here/jet.toml" --output "$out/$name" --threads "$threads" "${settings[@]}" \
      $(method_settings "$method") > "$out/$name.log" 2>&1 || status=$?
  end=$(date +%s.%N)
  echo "$start $end" | awk '{printf "%.1f\n", $2 - $1}' > "$out/$name.time"
  echo "$status" > "$out/$name.status"
  echo "$name: $(cat "$out/$name.time") s$([ "$status" = 0 ] || echo ", FAILED (status $status, see $out/$name.log)")"
}

running=0
for method in $methods; do
  for level in $levels; do
    if [ "$jobs" -gt 1 ]; then
      run_one "$level" "$method" &
      running=$((running + 1))
      if [ "$running" -ge "$jobs" ]; then wait -n || true; running=$((running - 1)); fi
    else
      run_one "$level" "$method"
    fi
  done
done
wait

py=/usr/bin/python3
# Against OpenFOAM: every run that finished, in one comparison.
runs=()
for method in $methods; do
  for level in $levels; do
    name="${level}_${method/+/_}"
    if [ "$(cat "$out/$name.status")" = 0 ]; then runs+=("$name=$out/$name"); fi
  done
done
if [ ${#runs[@]} -gt 0 ]; then
  $py "$here/compare.py" --openfoam "$here/data/jet_openfoam.vti" --tracer c_D0.01 --no-figures \
      --out "$out/compare_openfoam" "${runs[@]}" > "$out/compare_openfoam.txt"
fi
# Against the same method's clean run (run now or before, in the same folder).
for method in $methods; do
  clean="$out/clean_${method/+/_}"
  compare_out="$out/compare_clean_${method/+/_}"
  rm -rf "$compare_out"
  if ! ls "$clean"/field_*.vti > /dev/null 2>&1; then continue; fi
  degraded=()
  for level in $levels; do
    name="${level}_${method/+/_}"
    if [ "$level" != clean ] && [ "$(cat "$out/$name.status")" = 0 ]; then degraded+=("$name=$out/$name"); fi
  done
  if [ ${#degraded[@]} -eq 0 ]; then continue; fi
  $py "$here/compare.py" --against "$clean" --no-figures --out "$compare_out" "${degraded[@]}" \
      > "$compare_out.txt"
done

OUT="$out" METHODS="$methods" LEVELS="$levels" $py - <<'EOF'
import csv
import os
import re
from pathlib import Path

out = Path(os.environ["OUT"])
methods, levels = os.environ["METHODS"].split(), os.environ["LEVELS"].split()


def planes(path):
    if not path.exists():
        return {}
    with open(path) as f:
        return {row["run"]: row for row in csv.DictReader(f)}


def level_spec(level):
    return os.environ.get(f"LEVEL_{level.upper()}", "").split()


openfoam = planes(out / "compare_openfoam" / "planes.csv")
rows = []
for method in methods:
    tag = method.replace("+", "_", 1)
    clean = planes(out / f"compare_clean_{tag}" / "planes.csv")
    for level in levels:
        name = f"{level}_{tag}"
        window, noise, stride, missing = level_spec(level)
        status = (out / f"{name}.status").read_text().strip()
        log = (out / f"{name}.log").read_text(errors="replace") if (out / f"{name}.log").exists() else ""
        m = re.search(r"h rms\(div u\) / rms\(\|u\|\) = ([-+0-9.eE]+)", log)
        of = openfoam.get(name, {})
        cl = clean.get(name, {})

        def cell(row, key):
            return f"{float(row[key]):.3f}" if key in row else "-"

        rows.append([method, level, window, noise, stride, missing,
                     cell(of, "symmetry_plane") if status == "0" else "failed", cell(of, "cross_planes_mean"),
                     "0" if level == "clean" and status == "0" else cell(cl, "cross_planes_mean"),
                     m.group(1) if m else "-",
                     (out / f"{name}.time").read_text().strip()])
head = ["method", "level", "window", "noise", "stride", "missing", "y=0 vs OpenFOAM", "cross planes vs OpenFOAM",
        "cross planes vs clean", "field divergence", "wall s"]
lines = ["# Synthetic PIV: the coarse jet in a degraded field", "",
         "Relative L2 errors of the time-averaged tracer against OpenFOAM's c_D0.01 in the symmetry plane y = 0 and",
         "the mean over the cross planes x = 2, 4, 6, 8, 10 (compare.py), and the cross-plane mean against the same",
         "method's run in the clean field. Field divergence: h rms(div u) / rms(|u|) over the output box, from the",
         "run's log (after the projection, for `projection`). Lost vectors filled (field.invalid = \"fill\").", "",
         "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
lines += ["| " + " | ".join(r) + " |" for r in rows]
(out / "table.md").write_text("\n".join(lines) + "\n")
print("\n".join(lines))
EOF
echo "synthetic PIV: table in $out/table.md"
