#!/usr/bin/python3
"""Draws the last concentration of several 2D partrans runs side by side.

Usage: plot_methods_2d.py --png OUT.png DIR:LABEL [DIR:LABEL ...]
Each DIR is a run's output folder (field.pvd and ledger.csv); the title of each panel gives
the label, the peak concentration and the change of the tracer mass in the domain over the
run, from the ledger. Uses Debian's Python (/usr/bin/python3) with python3-vtk9,
python3-numpy and python3-matplotlib.
"""
import argparse
import csv
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from partrans_fields import read_image_2d, series  # noqa: E402


def last_field(run: pathlib.Path):
    t, path = series(run / "field.pvd")[-1]
    extent, _, _, data = read_image_2d(path, "concentration")
    return t, extent, data["concentration"]


def mass_change(run: pathlib.Path):
    with open(run / "ledger.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    first, last = float(rows[0]["in_domain"]), float(rows[-1]["in_domain"])
    return (last - first) / first


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--png", required=True, type=pathlib.Path)
    parser.add_argument("runs", nargs="+", help="DIR:LABEL")
    args = parser.parse_args()
    runs = [(pathlib.Path(r.rsplit(":", 1)[0]), r.rsplit(":", 1)[1]) for r in args.runs]
    fields = [last_field(d) for d, _ in runs]
    vmax = max(f[2].max() for f in fields)
    fig, axes = plt.subplots(1, len(runs), figsize=(3.3 * len(runs), 3.6), constrained_layout=True, squeeze=False)
    for ax, (run, label), (t, extent, c) in zip(axes[0], runs, fields):
        im = ax.imshow(c, origin="lower", extent=extent, vmin=0, vmax=vmax, cmap="viridis")
        ax.set_title(f"{label}, t = {t:g}\npeak {c.max():.3f}, mass {100 * mass_change(run):+.2f} %")
        ax.set_xlabel("x")
    axes[0][0].set_ylabel("y")
    fig.colorbar(im, ax=axes[0].tolist(), shrink=0.8, label="concentration")
    fig.savefig(args.png, dpi=100)
    print(f"plot: {args.png}")


if __name__ == "__main__":
    main()
