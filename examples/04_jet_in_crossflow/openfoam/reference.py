"""The jet's reference and its estimated error, from OpenFOAM on three meshes (run with
/usr/bin/python3; needs python3-vtk9, python3-numpy, python3-scipy).

    /usr/bin/python3 reference.py --out DIR N1=FILE.vti N2=FILE.vti N3=FILE.vti [N4=FILE.vti ...] [--grid-spacing 1/3]

Each FILE.vti is a mesh's sampled flow and tracers (run_openfoam.sh, all on the same grid), N
its cells across the exit, coarse to fine (run_reference.sh: 8, 9, 10, 12). The tracers are taken
at the nodes of partrans' coarse output grid (spacing 1/3 by default, a subset of the 1/6
sampling grid) in the planes compare.py uses: the symmetry plane y = 0 and the cross planes
x/D = 2, 4, 6, 8, 10.

Per tracer and plane, with c_f the finest mesh's tracer and d_k = ||c_k - c_f|| / ||c_f|| for
each coarser mesh k (h = 1/N):
  - the observed order p and the constant C of the Richardson model c_h = c + C h^p, fitted to
    d_k = C (h_k^p - h_f^p) by least squares over the coarser meshes (exact with three meshes);
  - the finest mesh's estimated error e_f = C h_f^p;
  - how well the model holds: the fit's relative residual over the d_k, and (three meshes) the
    part of c_1 - c_f that is not along c_2 - c_f (0: the differences are parallel as the model
    says).
Where no order in 0.1 to 8 fits better than its ends (the differences fall more slowly than
order 0.1 gives, or grow), no order is claimed and e_f is taken as the change from the next
coarser mesh, and the table says so.
The trajectory (height of the concentration maximum in the symmetry plane, as compare.py) is
compared likewise, as the largest height difference over x in [1, 10].

Writes DIR/jet_reference.vti (the finest mesh's arrays, and c_D*_extrapolated: c_f - C h_f^p with
the order observed over the whole output grid and C from the next coarser mesh, where an order
fits), DIR/reference.csv,
DIR/reference.md and DIR/reference.json, and prints the tables.
"""
import argparse
import csv
import json
import sys
from pathlib import Path

import numpy as np
import vtk
from vtk.util import numpy_support

here = Path(__file__).resolve().parent
sys.path.insert(0, str(here.parent))
sys.path.insert(0, str(here))
from compare import PLANES_X, plane_index, trajectory  # noqa: E402
from sample_openfoam import write_image  # noqa: E402

TRACERS = ("c_D0.01", "c_D0.001")
ORDER_RANGE = (0.1, 8.0)


def read_vti(path: Path):
    r = vtk.vtkXMLImageDataReader()
    r.SetFileName(str(path))
    r.Update()
    image = r.GetOutput()
    if image.GetNumberOfPoints() == 0:
        raise SystemExit(f"{path}: not a VTK ImageData file with points")
    arrays = {}
    pd = image.GetPointData()
    for i in range(pd.GetNumberOfArrays()):
        arrays[pd.GetArrayName(i)] = numpy_support.vtk_to_numpy(pd.GetArray(i))
    return image, arrays


def as_grid(image, values):
    """Point values of a .vti as an array indexed [i, j, k] (x fastest in the file)."""
    nx, ny, nz = image.GetDimensions()
    return values.reshape(nz, ny, nx).transpose(2, 1, 0)


def axes_of(image):
    (nx, ny, nz), o, s = image.GetDimensions(), image.GetOrigin(), image.GetSpacing()
    return [o[a] + s[a] * np.arange(n) for a, n in enumerate((nx, ny, nz))]


def subset(axes, spacing):
    """Indices of the nodes of spacing `spacing` (a multiple of the file's) along each axis."""
    out = []
    for x in axes:
        step = (x[1] - x[0])
        every = int(round(spacing / step))
        if every < 1 or abs(every * step - spacing) > 1e-6 * spacing:
            raise SystemExit(f"--grid-spacing {spacing} is not a multiple of the sampling spacing {step}")
        out.append(np.arange(0, len(x), every))
    return out


def fit_order(d, h):
    """(p, C, relative residual) of d_k = C (h_k^p - h_f^p) by least squares over the coarser
    meshes (h[-1] the finest), p on a fine grid in ORDER_RANGE; p None where the best p is at an
    end of the range (no order fits there)."""
    d = np.asarray(d, dtype=float)
    hk, hf = np.asarray(h[:-1]), h[-1]
    best = None
    for p in np.linspace(*ORDER_RANGE, 3991):
        g = hk ** p - hf ** p
        c = float(np.dot(g, d) / np.dot(g, g))
        r = float(np.sum((d - c * g) ** 2))
        if best is None or r < best[2]:
            best = (float(p), c, r)
    p, c, r = best
    residual = float(np.sqrt(r / np.sum(d * d))) if np.sum(d * d) > 0 else 0.0
    if p <= ORDER_RANGE[0] + 1e-9 or p >= ORDER_RANGE[1] - 1e-9 or c <= 0:
        return None, None, residual
    return p, c, residual


def estimate(cs, h):
    """Richardson estimate on one set of values cs (coarse to fine): (d_k list, order or None,
    e_f, fit residual, departure or None)."""
    cf = cs[-1]
    norm = np.sqrt(np.sum(cf * cf))
    d = [float(np.sqrt(np.sum((c - cf) ** 2)) / norm) for c in cs[:-1]]
    p, c, residual = fit_order(d, h)
    if p is None:
        return d, None, d[-1], residual, None
    departure = None
    if len(cs) == 3:
        k = (h[0] ** p - h[2] ** p) / (h[1] ** p - h[2] ** p)
        departure = float(np.sqrt(np.sum(((cs[0] - cf) - k * (cs[1] - cf)) ** 2)) / np.sqrt(np.sum((cs[0] - cf) ** 2)))
    return d, p, c * h[-1] ** p, residual, departure


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("meshes", nargs="+", metavar="N=FILE.vti")
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--grid-spacing", type=float, default=1.0 / 3.0)
    a = ap.parse_args()

    cells, images, data = [], [], []
    for spec in a.meshes:
        n, _, path = spec.partition("=")
        cells.append(int(n))
        image, arrays = read_vti(Path(path))
        for name in ("velocity",) + TRACERS:
            if name not in arrays:
                raise SystemExit(f"{path}: no array {name}")
        images.append(image)
        data.append(arrays)
    if len(cells) < 3 or any(a >= b for a, b in zip(cells, cells[1:])):
        raise SystemExit("give three meshes or more, coarse to fine")
    axes = axes_of(images[-1])
    for image in images[:-1]:
        if image.GetDimensions() != images[-1].GetDimensions() or not np.allclose(axes_of(image)[0], axes[0]):
            raise SystemExit("the meshes are not sampled on the same grid")
    h = [1.0 / n for n in cells]
    picks = subset(axes, a.grid_spacing)
    grid_axes = [x[i] for x, i in zip(axes, picks)]
    x, y, z = grid_axes

    def on_grid(arrays, name):
        c = as_grid(images[-1], arrays[name]).astype(np.float64)
        return c[np.ix_(*picks)]

    rows, summary, extrapolated = [], {}, {}
    finest = cells[-1]
    for tracer in TRACERS:
        cs = [on_grid(d, tracer) for d in data]
        planes = {"symmetry plane": (slice(None), plane_index(y, 0.0), slice(None))}
        for xp in PLANES_X:
            planes[f"x = {xp:g}"] = (plane_index(x, xp), slice(None), slice(None))
        planes["whole output grid"] = (slice(None), slice(None), slice(None))
        for label, where in planes.items():
            d, p, ef, residual, departure = estimate([c[where] for c in cs], h)
            row = {"tracer": tracer, "plane": label}
            row.update({f"d_{n}": v for n, v in zip(cells, d)})
            row.update(order=p, finest_error=ef, fit_residual=residual, departure=departure)
            rows.append(row)
        # The pointwise extrapolation with the order of the whole output grid: c_f - C h_f^p,
        # C from the next coarser mesh (c_m - c_f = C (h_m^p - h_f^p)).
        p_all = rows[-1]["order"]
        full = [as_grid(images[-1], d[tracer]).astype(np.float64) for d in data]
        if p_all is not None:
            extrapolated[tracer] = full[-1] - (full[-2] - full[-1]) * h[-1] ** p_all / (h[-2] ** p_all - h[-1] ** p_all)
        # Trajectories in the symmetry plane: the largest height difference over x in [1, 10].
        j0 = plane_index(axes[1], 0.0)
        heights = [trajectory(axes[2], f[:, j0, :])[0] for f in full]
        span = (axes[0] >= 1.0) & (axes[0] <= 10.0)
        t = [float(np.max(np.abs(z[span] - heights[-1][span]))) for z in heights[:-1]]
        pt, ct, _ = fit_order(t, h)
        summary[tracer] = {
            "trajectory_difference": {str(n): v for n, v in zip(cells, t)},
            "trajectory_order": pt,
            "trajectory_finest_error": ct * h[-1] ** pt if pt is not None else t[-1],
            "extrapolation_order": p_all,
        }

    a.out.mkdir(parents=True, exist_ok=True)
    arrays = dict(data[-1])
    for tracer, c in extrapolated.items():
        arrays[f"{tracer}_extrapolated"] = c.transpose(2, 1, 0).reshape(-1)
    write_image(a.out / "jet_reference.vti", images[-1], arrays)

    keys = list(rows[0].keys())
    with open(a.out / "reference.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)

    def fmt(v, spec=".3f"):
        return "–" if v is None else format(v, spec)

    lines = []
    coarser = cells[:-1]
    for tracer in TRACERS:
        lines += [f"`{tracer}`, meshes of {', '.join(map(str, coarser))} and {finest} cells across the exit "
                  f"(differences relative to the {finest}-cell tracer's norm):", "",
                  "| plane | " + " | ".join(f"{n} vs {finest}" for n in coarser) +
                  f" | observed order | estimated error of the {finest}-cell tracer | fit residual |" +
                  (" departure from the model |" if len(cells) == 3 else ""),
                  "|---|" + "---|" * (len(coarser) + 3 + (len(cells) == 3))]
        for r in rows:
            if r["tracer"] != tracer:
                continue
            note = "" if r["order"] is not None else " (no order fits: the last change)"
            lines.append(f"| {r['plane']} | " + " | ".join(fmt(r[f'd_{n}']) for n in coarser) +
                         f" | {fmt(r['order'], '.2f')} | {fmt(r['finest_error'])}{note} | {fmt(r['fit_residual'], '.2f')} |" +
                         (f" {fmt(r['departure'], '.2f')} |" if len(cells) == 3 else ""))
        s = summary[tracer]
        td = s["trajectory_difference"]
        lines += ["", f"Trajectory (height of the maximum at y = 0, x = 1..10), largest difference from the "
                      f"{finest}-cell one: " + ", ".join(f"{td[str(n)]:.3f} ({n} cells)" for n in coarser) +
                      f"; observed order {fmt(s['trajectory_order'], '.2f')}, estimated error of "
                      f"the {finest}-cell trajectory {s['trajectory_finest_error']:.3f} D.", ""]
    (a.out / "reference.md").write_text("\n".join(lines))
    (a.out / "reference.json").write_text(json.dumps({"cells_per_d": cells, "grid_spacing": a.grid_spacing,
                                                      "planes": rows, "tracers": summary}, indent=1))
    print("\n".join(lines))
    print(f"reference.py: {a.out / 'jet_reference.vti'}, tables in {a.out / 'reference.md'}")


if __name__ == "__main__":
    main()
