#!/usr/bin/python3
"""Draws the last reconstructed concentration of a 2D partrans run beside the exact one.

For the time-reversing flows (swirl) and whole turns of a rotation the exact solution at the
end is the initial profile, which this script evaluates from the case file's
[seed.concentration] profile. Prints the relative L1, L2 and Linf errors on the output grid.

Uses Debian's Python (/usr/bin/python3) with python3-vtk9, python3-numpy and
python3-matplotlib.
"""
import argparse
import math
import pathlib
import tomllib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from partrans_fields import read_image_2d, series  # noqa: E402


def profile(conc: dict, x, y):
    cx, cy = conc["center"][:2]
    r = np.hypot(x - cx, y - cy)
    amp = conc.get("amplitude", 1.0)
    kind = conc["profile"]
    if kind == "gaussian":
        return amp * np.exp(-0.5 * r**2 / conc["sigma"] ** 2)
    if kind == "cosine_bell":
        R = conc["radius"]
        return np.where(r < R, amp * 0.5 * (1 + np.cos(math.pi * r / R)), 0.0)
    return np.where(r <= conc["radius"], amp, 0.0)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", required=True, type=pathlib.Path)
    parser.add_argument("--output", required=True, type=pathlib.Path)
    parser.add_argument("--png", required=True, type=pathlib.Path)
    args = parser.parse_args()

    case = tomllib.loads(args.case.read_text())
    conc = case["seed"]["concentration"]
    if "profile" not in conc:
        raise SystemExit(f"{args.case}: the exact solution needs a named profile in [seed.concentration]")
    outputs = series(args.output / "field.pvd")
    t, path = outputs[-1]
    _, x, y, data = read_image_2d(path, "concentration")
    c = data["concentration"]
    # The most deformed state of a time-reversing flow: the output nearest half the end time.
    t_mid, mid_path = min(outputs, key=lambda e: abs(e[0] - 0.5 * t))
    c_mid = read_image_2d(mid_path, "concentration")[3]["concentration"]
    X, Y = np.meshgrid(x, y)
    exact = profile(conc, X, Y)
    err = c - exact
    l1 = np.abs(err).sum() / np.abs(exact).sum()
    l2 = math.sqrt((err**2).sum() / (exact**2).sum())
    linf = np.abs(err).max() / np.abs(exact).max()
    method = case.get("reconstruction", {}).get("method", "plain")

    fig, axes = plt.subplots(1, 4, figsize=(17, 4.2), constrained_layout=True)
    extent = (x[0], x[-1], y[0], y[-1])
    vmax = max(c.max(), exact.max())
    for ax, data, title in ((axes[0], c_mid, f"partrans ({method}), t = {t_mid:g}"),
                            (axes[1], c, f"partrans ({method}), t = {t:g}"), (axes[2], exact, f"exact, t = {t:g}")):
        im = ax.imshow(data, origin="lower", extent=extent, vmin=0, vmax=vmax, cmap="viridis")
        ax.set_title(title)
        ax.set_xlabel("x")
        ax.set_ylabel("y")
    fig.colorbar(im, ax=axes[:3], shrink=0.85, label="concentration")
    lim = np.abs(err).max() or 1.0
    im = axes[3].imshow(err, origin="lower", extent=extent, vmin=-lim, vmax=lim, cmap="RdBu_r")
    axes[3].set_title(f"partrans - exact\nrelative L1 {l1:.2g}, L2 {l2:.2g}, Linf {linf:.2g}")
    axes[3].set_xlabel("x")
    fig.colorbar(im, ax=axes[3], shrink=0.85)
    fig.savefig(args.png, dpi=110)
    print(f"plot: t = {t:g}, relative errors L1 {l1:.4g}, L2 {l2:.4g}, Linf {linf:.4g}; picture {args.png}")


if __name__ == "__main__":
    main()
