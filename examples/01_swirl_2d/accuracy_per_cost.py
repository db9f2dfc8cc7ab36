"""Accuracy per cost on LeVeque's swirl: partrans's reconstructions beside OpenFOAM's
scalarTransportFoam. accuracy_per_cost.sh drives it (see its header); it runs partrans itself.

Run with Debian's Python (/usr/bin/python3); needs python3-numpy and python3-vtk9.

    /usr/bin/python3 accuracy_per_cost.py --partrans BIN --case swirl.toml --work DIR
                                          --openfoam OPENFOAM_JSON [--n 100 200] [--threads 1]

For each N it runs `partrans run` with N x N particles (seed.spacing = 1/N, time.dt = 0.5/N:
Courant 0.5 on the particle spacing at the peak speed 1), fields on the 101 x 101 nodes i/100 of
[0, 1]^2 at t = T/2 and t = T, and each reconstruction of METHODS, in DIR/N<N>_<label>/. The
relative L2 error of the concentration on those nodes is taken at t = T/2 against the exact
solution traced back to t = 0 (exact_half of openfoam/swirl_openfoam.py, the one the OpenFOAM
errors use) and at t = T against the initial bell. `seconds` is the wall time of the whole
`partrans run` process (a monotonic clock around it: start-up, seeding, stepping, the two
reconstructions and their files); `partrans_seconds` is the time partrans prints in its summary
(from the first step to the end of the last output). The OpenFOAM rows come from
OPENFOAM_JSON (run_openfoam_swirl.sh): `seconds` there is scalarTransportFoam's two processes
(both halves), without blockMesh and the case set-up. Writes DIR/accuracy_per_cost.json (all
numbers) and DIR/accuracy_per_cost.md (the table), and prints the table.
"""
import argparse
import json
import os
import re
import shlex
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "openfoam"))
sys.path.insert(0, str(HERE.parent.parent / "scripts"))
import swirl_openfoam as of  # noqa: E402  (bell, exact_half, rel_l2, GRID_NODES)
from partrans_fields import read_image_2d, series  # noqa: E402

# label: (method, kernel, epsilon in particle spacings)
METHODS = {
    "rsf_m4_1.5": ("rsf", "m4", 1.5),
    "rsf_m4prime_1.0": ("rsf", "m4prime", 1.0),
    "mls2_m4_2.25": ("mls2", "m4", 2.25),
    "mls2_gaussian_1.5": ("mls2", "gaussian", 1.5),
}
OPENFOAM_SCHEMES = {"linear": "Gauss linear", "linearUpwind": "Gauss linearUpwind"}


def run_partrans(binary, case, out, n, method, kernel, epsilon, threads):
    settings = {"seed.spacing": 1.0 / n, "time.dt": 0.5 / n, "reconstruction.method": f'"{method}"',
                "reconstruction.kernel": f'"{kernel}"', "reconstruction.epsilon": epsilon,
                "reconstruction.shape": f"[{of.GRID_NODES}, {of.GRID_NODES}]",
                "output.times": f"[{of.T_PERIOD / 2!r}]", "output.particles": "false"}
    cmd = [str(binary), "run", str(case), "--output", str(out), "--threads", str(threads)]
    for key, value in settings.items():
        cmd += ["--set", f"{key}={value}"]
    t0 = time.monotonic()
    done = subprocess.run(cmd, capture_output=True, text=True)
    seconds = time.monotonic() - t0
    out.mkdir(parents=True, exist_ok=True)
    (out / "log.partrans").write_text(done.stdout + done.stderr)
    if done.returncode != 0:
        raise SystemExit(f"partrans failed ({done.returncode}), see {out / 'log.partrans'}:\n{done.stderr}")
    m = re.search(r"particles at the end, ([0-9.]+) s", done.stdout)
    return seconds, float(m.group(1)) if m else None, shlex.join(cmd)


NODES = np.linspace(0.0, 1.0, of.GRID_NODES)
_GX, _GY = np.meshgrid(NODES, NODES)
EXACT = {"_half": of.exact_half(_GX, _GY), "": of.bell(_GX, _GY)}  # indexed [y, x], as the fields


def field_errors(out):
    """Errors and extremes of the concentration at t = T/2 and t = T on the 101 x 101 nodes."""
    snapshots = series(out / "field.pvd")
    result = {}
    for suffix, t_wanted in (("_half", of.T_PERIOD / 2), ("", of.T_PERIOD)):
        t, path = min(snapshots, key=lambda s: abs(s[0] - t_wanted))
        if abs(t - t_wanted) > 1e-9:
            raise SystemExit(f"{out}: no field at t = {t_wanted}")
        _, x, y, data = read_image_2d(path, "concentration")
        if x.shape != NODES.shape or y.shape != NODES.shape or not np.allclose(x, NODES) or not np.allclose(y, NODES):
            raise SystemExit(f"{path}: not the {of.GRID_NODES} x {of.GRID_NODES} nodes i/{of.GRID_NODES - 1}")
        c = data["concentration"]
        result.update({f"rel_l2{suffix}_grid101": of.rel_l2(c, EXACT[suffix]),
                       f"min{suffix}": float(c.min()), f"max{suffix}": float(c.max())})
    return result


def fmt(v, digits=3):
    return "—" if v is None else f"{v:.{digits}g}"


def table(rows):
    lines = ["| N | solver / method | rel L2 T/2 (101²) | rel L2 T (101²) | rel L2 T/2 (centres) "
             "| rel L2 T (centres) | wall s | partrans s |", "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['n']} | {r['name']} | {fmt(r['rel_l2_half_grid101'])} | {fmt(r['rel_l2_grid101'])} "
                     f"| {fmt(r.get('rel_l2_half_centres'))} | {fmt(r.get('rel_l2_centres'))} "
                     f"| {r['seconds']:.2f} | {fmt(r.get('partrans_seconds'))} |")
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--partrans", type=Path, required=True)
    ap.add_argument("--case", type=Path, required=True)
    ap.add_argument("--work", type=Path, required=True)
    ap.add_argument("--openfoam", type=Path, required=True)
    ap.add_argument("--n", type=int, nargs="+", default=[100, 200])
    ap.add_argument("--threads", type=int, default=1)
    a = ap.parse_args()
    foam = json.loads(a.openfoam.read_text())
    if abs(foam["courant"] - 0.5) > 1e-12:
        raise SystemExit(f"{a.openfoam}: Courant {foam['courant']}, expected 0.5")
    load_before = os.getloadavg()
    rows = []
    for n in a.n:
        for label, (method, kernel, epsilon) in METHODS.items():
            out = a.work / f"N{n}_{label}"
            seconds, own, cmd = run_partrans(a.partrans, a.case, out, n, method, kernel, epsilon, a.threads)
            row = {"n": n, "solver": "partrans", "name": f"partrans {method}, {kernel}, ε = {epsilon:g} h",
                   "method": method, "kernel": kernel, "epsilon": epsilon, "particles": n * n, "dt": 0.5 / n,
                   "threads": a.threads, "seconds": seconds, "partrans_seconds": own, "command": cmd,
                   **field_errors(out)}
            rows.append(row)
            print(f"N = {n}, {label}: {seconds:.2f} s, rel L2 T/2 {row['rel_l2_half_grid101']:.4g}, "
                  f"T {row['rel_l2_grid101']:.4g}", file=sys.stderr)
        for scheme, name in OPENFOAM_SCHEMES.items():
            try:
                r = foam["runs"][str(n)][scheme]
            except KeyError:
                raise SystemExit(f"{a.openfoam}: no run for N = {n}, {scheme}") from None
            rows.append({"n": n, "solver": "OpenFOAM", "name": f"OpenFOAM {name}, {foam['ddt']}", "scheme": scheme,
                         "ddt": foam["ddt"], "courant": foam["courant"], **r})
    load_after = os.getloadavg()
    md = table(rows)
    a.work.mkdir(parents=True, exist_ok=True)
    (a.work / "accuracy_per_cost.md").write_text(md)
    (a.work / "accuracy_per_cost.json").write_text(json.dumps(
        {"period": of.T_PERIOD, "grid_nodes": of.GRID_NODES, "cpus": os.cpu_count(),
         "load_average_before": load_before, "load_average_after": load_after,
         "openfoam_json": str(a.openfoam.resolve()), "rows": rows}, indent=1) + "\n")
    print(md, end="")


if __name__ == "__main__":
    main()
