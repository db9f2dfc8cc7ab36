"""Compares partrans runs of the jet in crossflow with OpenFOAM's tracer (run with
/usr/bin/python3; needs python3-vtk9, python3-numpy, python3-scipy, python3-matplotlib).

    /usr/bin/python3 compare.py --openfoam data/jet_openfoam.vti --tracer c_D0.01 \
        --out DIR LABEL=RUN_DIR [LABEL=RUN_DIR ...] [--reference LABEL=RUN_DIR] \
        [--field LABEL=FILE.vti[:ARRAY] ...] [--grid RUN_DIR|FILE.vti | --grid-spacing H] [--no-figures]
    /usr/bin/python3 compare.py --against CLEAN_RUN_DIR --out DIR LABEL=RUN_DIR [...]

Each RUN_DIR is a partrans output folder: its last field_*.vti (array mean_concentration,
else concentration), or with --reference its reference.vti (the backward-characteristics
answer). OpenFOAM's tracer is interpolated (trilinearly) onto each run's output grid.
--against RUN_DIR takes another partrans run instead of OpenFOAM as the field compared with
(its last field_*.vti, mean_concentration else concentration): a run in a degraded field
against the same method's run in the clean one (synthetic_piv.sh).

--field compares another solver's field the same way, e.g. OpenFOAM on a coarser mesh as
sampled by openfoam/sample_openfoam.py (ARRAY defaults to --tracer). A field is evaluated,
like the reference, by trilinear interpolation at the nodes of --grid: a partrans output folder
(its last field_*.vti) or any .vti, or with --grid-spacing H the nodes of spacing H over the box
of --openfoam; by default the output grid of the first LABEL=RUN_DIR, or, with no run given, the
field's own grid. jet.toml's output grid is --grid-spacing 1/3 over [-2, 12] x [-3, 3] x [0, 11]
(43 x 19 x 34 nodes), a subset of the 1/6 sampling grid: there both fields are taken at their own
nodes, and the errors are those of a partrans run on the same points.

For the symmetry plane y = 0 and the cross planes x/D = 2, 4, 6, 8, 10 it writes:
  planes.csv      the relative L2 error ||c - c_OF|| / ||c_OF|| in each plane, per run, and
                  cross_planes_mean, the mean of the five cross-plane errors, and
                  trajectory_max_dz, the largest height difference of the trajectories
                  (below) over x in [1, 10], at the run's nodes (OpenFOAM's interpolated)
  trajectory.csv  along x in the symmetry plane: height and value of the concentration
                  maximum (the jet trajectory and its decay), per run and for OpenFOAM
  symmetry_plane.png, cross_planes.png, trajectory.png (not with --no-figures)
and prints the table of plane errors.
"""
import argparse
import csv
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from scipy.interpolate import RegularGridInterpolator

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "scripts"))
from partrans_fields import read_image_3d  # noqa: E402  (the project's reader of partrans outputs)

PLANES_X = [2.0, 4.0, 6.0, 8.0, 10.0]
TRAJECTORY_END = 10.0   # trajectory_max_dz: over x in [1, TRAJECTORY_END]


class Image:
    """A 3D .vti: its axes x, y, z and the arrays asked for, indexed [i, j, k]."""

    def __init__(self, path: Path, *arrays: str):
        self.path = path
        self.axes, self.data = read_image_3d(path, *arrays)

    def array(self, name):
        return self.data.get(name)


def run_field(run: Path, reference: bool):
    if reference:
        path = run / "reference.vti"
        if not path.exists():
            raise SystemExit(f"{run}: no reference.vti (run with output.steady_reference = true)")
        image = Image(path, "reference_concentration")
        return image, image.array("reference_concentration"), "reference_concentration"
    fields = sorted(run.glob("field_*.vti"))
    if not fields:
        raise SystemExit(f"{run}: no field_*.vti")
    image = Image(fields[-1], "mean_concentration", "concentration")
    for name in ("mean_concentration", "concentration"):
        c = image.array(name)
        if c is not None:
            return image, c, name
    raise SystemExit(f"{fields[-1]}: no concentration array")


class Grid:
    """The nodes a --field is evaluated at, and the field there (an Image-like .axes)."""

    def __init__(self, axes, path):
        self.axes, self.path = axes, path


def field_spec(spec, tracer):
    """LABEL=FILE.vti[:ARRAY] -> (label, path, array)."""
    label, _, rest = spec.partition("=")
    if not rest:
        raise SystemExit(f"{spec}: expected LABEL=FILE.vti[:ARRAY]")
    head, sep, tail = rest.rpartition(":")
    if sep and head.endswith(".vti") and "/" not in tail:
        return label, Path(head), tail
    return label, Path(rest), tracer


def grid_axes(where: Path):
    """The axes of a partrans output folder's last field_*.vti, or of a .vti."""
    if where.is_dir():
        fields = sorted(where.glob("field_*.vti"))
        if not fields:
            raise SystemExit(f"{where}: no field_*.vti")
        where = fields[-1]
    return Image(where).axes


def on_nodes(interp, axes):
    X, Y, Z = np.meshgrid(*axes, indexing="ij")
    return interp(np.stack([X, Y, Z], axis=-1))


def plane_errors(axes, c, c_ref):
    """Relative L2 errors in the symmetry plane and each cross plane, and their mean over x."""
    x, y, z = axes
    j0 = plane_index(y, 0.0)
    row = {"symmetry_plane": relative_l2(c[:, j0, :], c_ref[:, j0, :])}
    for xp in PLANES_X:
        i = plane_index(x, xp)
        row[f"x={xp:g}"] = relative_l2(c[i], c_ref[i])
    row["cross_planes_mean"] = float(np.mean([row[f"x={xp:g}"] for xp in PLANES_X]))
    return row


def plane_index(axis_values, x):
    k = int(np.argmin(np.abs(axis_values - x)))
    if abs(axis_values[k] - x) > 1e-6 * max(1.0, abs(x)):
        raise SystemExit(f"no grid plane at {x} (nearest {axis_values[k]})")
    return k


def trajectory(z, c_plane):
    """Height and value of the maximum over z for each x column (parabolic refinement)."""
    heights, peaks = [], []
    dz = z[1] - z[0]
    for col in c_plane:
        k = int(np.argmax(col))
        if 0 < k < len(col) - 1:
            a, b, d = col[k - 1], col[k], col[k + 1]
            den = a - 2 * b + d
            shift = 0.5 * (a - d) / den if den < 0 else 0.0
            heights.append(z[k] + shift * dz)
            peaks.append(b - 0.25 * (a - d) * shift)
        else:
            heights.append(z[k])
            peaks.append(col[k])
    return np.array(heights), np.array(peaks)


def relative_l2(c, ref):
    norm = np.sqrt(np.sum(ref * ref))
    return float(np.sqrt(np.sum((c - ref) ** 2)) / norm) if norm > 0 else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="*", metavar="LABEL=RUN_DIR")
    ap.add_argument("--reference", action="append", default=[], metavar="LABEL=RUN_DIR",
                    help="a run whose reference.vti is compared (backward characteristics)")
    ap.add_argument("--field", action="append", default=[], metavar="LABEL=FILE.vti[:ARRAY]",
                    help="another solver's field compared like a run (e.g. OpenFOAM on a coarser mesh)")
    ap.add_argument("--grid", type=Path, metavar="RUN_DIR|FILE.vti",
                    help="nodes at which the --field entries are evaluated (default: the first run's output "
                         "grid, else each field's own grid)")
    ap.add_argument("--grid-spacing", type=float, metavar="H",
                    help="evaluate the --field entries on nodes of spacing H over the box of --openfoam "
                         "(1/3: partrans' coarse output grid of jet.toml)")
    ap.add_argument("--no-figures", action="store_true", help="only planes.csv, trajectory.csv and the table")
    ap.add_argument("--openfoam", type=Path, help="the OpenFOAM .vti compared with (or --against)")
    ap.add_argument("--against", type=Path, metavar="RUN_DIR",
                    help="compare with this partrans run's last field instead of --openfoam")
    ap.add_argument("--tracer", default="c_D0.01", help="OpenFOAM tracer array")
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--title", default="")
    ap.add_argument("--peer-label", default="OpenFOAM",
                    help="name of the field compared with (e.g. 'backward characteristics' for a reference.vti)")
    a = ap.parse_args()

    if (a.openfoam is None) == (a.against is None):
        raise SystemExit("compare.py: give --openfoam FILE.vti or --against RUN_DIR (one of them)")
    if a.against is not None:
        of, c_of_full, a.tracer = run_field(a.against, False)
        a.openfoam = of.path
        if a.peer_label == "OpenFOAM":
            a.peer_label = f"run {a.against.name}"
    else:
        of = Image(a.openfoam, a.tracer)
        c_of_full = of.array(a.tracer)
        if c_of_full is None:
            raise SystemExit(f"{a.openfoam}: no array {a.tracer}")
    of_interp = RegularGridInterpolator(of.axes, c_of_full)

    items = [(s, False) for s in a.runs] + [(s, True) for s in a.reference]
    if not items and not a.field:
        raise SystemExit("compare.py: give at least one LABEL=RUN_DIR or --field LABEL=FILE.vti")
    runs = []
    for spec, ref in items:
        label, _, folder = spec.partition("=")
        if not folder:
            raise SystemExit(f"{spec}: expected LABEL=RUN_DIR")
        image, c, name = run_field(Path(folder), ref)
        X, Y, Z = np.meshgrid(*image.axes, indexing="ij")
        c_of = of_interp(np.stack([X, Y, Z], axis=-1))
        runs.append(dict(label=label, image=image, c=c, c_of=c_of, array=name))
    if a.grid is not None and a.grid_spacing is not None:
        raise SystemExit("compare.py: give --grid or --grid-spacing, not both")
    grid = a.grid if a.grid is not None else (Path(a.runs[0].partition("=")[2]) if a.runs else None)
    grid_nodes = grid_axes(grid) if grid is not None and a.field else None
    if a.grid_spacing is not None:
        grid_nodes = [np.linspace(ax[0], ax[-1], int(round((ax[-1] - ax[0]) / a.grid_spacing)) + 1) for ax in of.axes]
        grid = f"spacing {a.grid_spacing:.6g} over the box of {a.openfoam}"
    for spec in a.field:
        label, path, name = field_spec(spec, a.tracer)
        source = Image(path, name)
        if source.array(name) is None:
            raise SystemExit(f"{path}: no array {name}")
        if grid is None:
            axes, where = source.axes, path
        else:
            axes, where = grid_nodes, grid
        c = on_nodes(RegularGridInterpolator(source.axes, source.array(name)), axes)
        runs.append(dict(label=label, image=Grid(axes, where), c=c, c_of=on_nodes(of_interp, axes),
                         array=f"{path.name}:{name}"))
        print(f"{label}: {path} ({name}) at the nodes of {where}")

    a.out.mkdir(parents=True, exist_ok=True)
    # Trajectory and decay in the symmetry plane, for x >= 1 (beyond the exit).
    traj = {}
    for r in runs:
        x, y, z = r["image"].axes
        j0 = plane_index(y, 0.0)
        sel = x >= 1.0 - 1e-9
        zc, cm = trajectory(z, r["c"][sel, j0, :])
        traj[r["label"]] = (x[sel], zc, cm)
    x, y, z = of.axes
    j0 = plane_index(y, 0.0)
    sel = x >= 1.0 - 1e-9
    zc, cm = trajectory(z, c_of_full[sel, j0, :])
    traj[a.peer_label] = (x[sel], zc, cm)
    with open(a.out / "trajectory.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["run", "x", "z_max", "c_max"])
        for label, (xs, zs, cs) in traj.items():
            for xi, zi, ci in zip(xs, zs, cs):
                w.writerow([label, f"{xi:.6g}", f"{zi:.6g}", f"{ci:.6g}"])

    rows = []
    px, pz, _ = traj[a.peer_label]
    for r in runs:
        x = r["image"].axes[0]
        row = {"run": r["label"], "array": r["array"], "grid_spacing": f"{x[1] - x[0]:.6g}"}
        row.update(plane_errors(r["image"].axes, r["c"], r["c_of"]))
        # The largest height difference of the trajectories over x in [1, 10], at the run's nodes.
        rx, rz, _ = traj[r["label"]]
        span = rx <= TRAJECTORY_END + 1e-9
        row["trajectory_max_dz"] = float(np.max(np.abs(rz[span] - np.interp(rx[span], px, pz))))
        rows.append(row)
    keys = list(rows[0].keys())
    with open(a.out / "planes.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        for row in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in row.items()})

    if not a.no_figures:
        figures(a, of, c_of_full, runs, traj)
    print_table(a, rows)


def print_table(a, rows):
    head = f"{'run':<22}{'y=0':>8}" + "".join(f"{f'x={xp:g}':>8}" for xp in PLANES_X) + f"{'mean x':>8}{'traj dz':>9}"
    print(f"relative L2 error against {a.peer_label} ({a.tracer}) in each plane:")
    print(head)
    for row in rows:
        print(f"{row['run']:<22}{row['symmetry_plane']:>8.3f}" + "".join(f"{row[f'x={xp:g}']:>8.3f}" for xp in PLANES_X)
              + f"{row['cross_planes_mean']:>8.3f}{row['trajectory_max_dz']:>9.3f}")
    print(f"{'figures and ' if not a.no_figures else ''}CSV in {a.out}")


def figures(a, of, c_of_full, runs, traj):
    vmax = 1.0
    n = len(runs) + 1
    panel_rows = (n + 1) // 2
    fig, axes = plt.subplots(panel_rows, 2, figsize=(11.0, 2.5 * panel_rows), squeeze=False, constrained_layout=True)
    axes = axes.ravel()
    for ax in axes[n:]:
        ax.axis("off")
    extent = [of.axes[0][0], of.axes[0][-1], of.axes[2][0], of.axes[2][-1]]
    panels = [(a.peer_label + " " + a.tracer, c_of_full[:, plane_index(of.axes[1], 0.0), :])]
    panels += [(r["label"], r["c"][:, plane_index(r["image"].axes[1], 0.0), :]) for r in runs]
    for ax, (title, c) in zip(axes[:n], panels):
        im = ax.imshow(c.T, origin="lower", extent=extent, vmin=0, vmax=vmax, cmap="viridis", aspect="equal")
        ax.set_title(title, fontsize=9)
        ax.set_ylabel("z / D")
        for xp in PLANES_X:
            ax.axvline(xp, color="w", lw=0.4, ls=":")
        ax.set_xlabel("x / D")
    fig.colorbar(im, ax=axes[:n].tolist(), shrink=0.6, label="c")
    if a.title:
        fig.suptitle(a.title + " - symmetry plane y = 0", fontsize=10)
    fig.savefig(a.out / "symmetry_plane.png", dpi=110)
    plt.close(fig)

    fig, axes = plt.subplots(n, len(PLANES_X), figsize=(2.0 * len(PLANES_X), 2.4 * n), constrained_layout=True)
    for row_axes, (title, source) in zip(axes, [(a.peer_label, None)] + [(r["label"], r) for r in runs]):
        for ax, xp in zip(row_axes, PLANES_X):
            if source is None:
                c = c_of_full[plane_index(of.axes[0], xp)]
                ya, za = of.axes[1], of.axes[2]
            else:
                c = source["c"][plane_index(source["image"].axes[0], xp)]
                ya, za = source["image"].axes[1], source["image"].axes[2]
            im = ax.imshow(c.T, origin="lower", extent=[ya[0], ya[-1], za[0], za[-1]], vmin=0, vmax=0.6)
            ax.set_xticks([]), ax.set_yticks([])
            ax.set_title(f"{title}, x={xp:g}", fontsize=7)
    fig.colorbar(im, ax=axes, shrink=0.5, label="c")
    fig.savefig(a.out / "cross_planes.png", dpi=100)
    plt.close(fig)

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4), constrained_layout=True)
    for label, (x, zc, cm) in traj.items():
        style = dict(color="k", lw=2) if label == a.peer_label else dict(lw=1)
        ax1.plot(x, zc, label=label, **style)
        ax2.plot(x, cm, label=label, **style)
    ax1.set_xlabel("x / D"), ax1.set_ylabel("height of the maximum, z / D"), ax1.set_title("jet trajectory (y = 0)")
    ax2.set_xlabel("x / D"), ax2.set_ylabel("maximum concentration"), ax2.set_title("decay along the trajectory")
    ax2.legend(fontsize=8)
    fig.savefig(a.out / "trajectory.png", dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
