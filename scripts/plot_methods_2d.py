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
import xml.etree.ElementTree as ET

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402
from vtkmodules.vtkIOXML import vtkXMLImageDataReader  # noqa: E402


def last_field(run: pathlib.Path):
    entries = ET.parse(run / "field.pvd").getroot().find("Collection")
    last = max(entries, key=lambda e: float(e.get("timestep")))
    reader = vtkXMLImageDataReader()
    reader.SetFileName(str(run / last.get("file")))
    reader.Update()
    image = reader.GetOutput()
    nx, ny, _ = image.GetDimensions()
    ox, oy, _ = image.GetOrigin()
    dx, dy, _ = image.GetSpacing()
    c = vtk_to_numpy(image.GetPointData().GetArray("concentration")).reshape(ny, nx)
    return float(last.get("timestep")), (ox, ox + dx * (nx - 1), oy, oy + dy * (ny - 1)), c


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
