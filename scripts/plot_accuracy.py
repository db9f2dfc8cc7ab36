#!/usr/bin/python3
"""Plots of `partrans verify` results: error against resolution per method, and maps.

Reads DIR/accuracy.csv and the DIR/map_*.vti fields that `partrans verify` writes, and
writes DIR/convergence_<case>.png (relative L2 error against particles per axis, one panel
per divergence error and time, one line per method) and DIR/maps_<case>.png
(concentration of each method beside the exact one, 2D cases, strongest gradient error,
t = T/2, finest resolution).

Uses Debian's Python (/usr/bin/python3) with python3-matplotlib, python3-numpy and
python3-vtk9. `partrans verify` runs it; it can be rerun alone: plot_accuracy.py --out DIR.
"""
import argparse
import csv
import pathlib
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from partrans_fields import read_image_2d  # noqa: E402

METHOD_ORDER = ["plain", "rsf", "relax", "rsf+relax", "remesh", "remesh+relax", "projection"]


def ordered(methods):
    """The methods present, those of METHOD_ORDER first, then the others (method:kernel:eps) sorted."""
    methods = set(methods)
    return [m for m in METHOD_ORDER if m in methods] + sorted(methods - set(METHOD_ORDER))


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def convergence(rows, out):
    by_case = defaultdict(list)
    for r in rows:
        by_case[r["case"]].append(r)
    for case, case_rows in by_case.items():
        panels = sorted({(r["perturbation"], float(r["amplitude"]), float(r["time"])) for r in case_rows})
        cols = 2
        nrows = (len(panels) + 1) // 2
        fig, axes = plt.subplots(nrows, cols, figsize=(11, 3.6 * nrows), squeeze=False, constrained_layout=True)
        for ax, (pert, amp, time) in zip(axes.flat, panels):
            sel = [r for r in case_rows if (r["perturbation"], float(r["amplitude"]), float(r["time"])) == (pert, amp, time)]
            methods = ordered(r["method"] for r in sel)
            for m in methods:
                pts = sorted((int(r["resolution"]), float(r["l2"])) for r in sel if r["method"] == m)
                ax.loglog([p[0] for p in pts], [p[1] for p in pts], "o-", label=m)
            label = pert + (f" {amp:g}" if amp else "")
            ax.set_title(f"{case}: {label}, t = {time:g} (div_rel {float(sel[0]['div_rel_rms']):.1e})")
            ax.set_xlabel("particles per axis")
            ax.set_ylabel("relative L2 error")
            ax.grid(True, which="both", alpha=0.3)
        for ax in list(axes.flat)[len(panels):]:
            ax.set_visible(False)
        axes.flat[0].legend(fontsize=8)
        fig.savefig(out / f"convergence_{case}.png", dpi=90)
        plt.close(fig)


def read_map(path):
    extent, _, _, data = read_image_2d(path, "concentration", "exact")
    return extent, data["concentration"], data["exact"]


def maps(out):
    files = defaultdict(dict)
    for p in sorted(out.glob("map_*_*.vti")):
        case, method = p.stem[len("map_"):].split("_", 1)
        # The file names write + as _ and : as - (verify.cpp).
        files[case][method.replace("_", "+").replace("-", ":")] = p
    for case, by_method in files.items():
        methods = ordered(by_method)
        fig, axes = plt.subplots(1, len(methods) + 1, figsize=(3.2 * (len(methods) + 1), 3.4), constrained_layout=True)
        extent, _, exact = read_map(by_method[methods[0]])
        vmax = exact.max()
        for ax, m in zip(axes[1:], methods):
            _, c, _ = read_map(by_method[m])
            vmax = max(vmax, c.max())
        axes[0].imshow(exact, origin="lower", extent=extent, vmin=0, vmax=vmax)
        axes[0].set_title("exact")
        for ax, m in zip(axes[1:], methods):
            _, c, _ = read_map(by_method[m])
            im = ax.imshow(c, origin="lower", extent=extent, vmin=0, vmax=vmax)
            l2 = np.sqrt(((c - exact) ** 2).sum() / (exact**2).sum())
            ax.set_title(f"{m}\nL2 {l2:.3f}")
        for ax in axes:
            ax.set_xticks([])
            ax.set_yticks([])
        fig.colorbar(im, ax=axes, shrink=0.8)
        fig.savefig(out / f"maps_{case}.png", dpi=90)
        plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True, type=pathlib.Path, help="the folder partrans verify wrote")
    args = parser.parse_args()
    rows = read_rows(args.out / "accuracy.csv")
    convergence(rows, args.out)
    maps(args.out)
    print(f"plots: {', '.join(sorted(p.name for p in args.out.glob('*.png')))} in {args.out}")


if __name__ == "__main__":
    main()
