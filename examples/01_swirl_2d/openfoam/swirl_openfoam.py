"""Writes the OpenFOAM cases of LeVeque's swirl and measures their error at t = T/2 and t = T.

Run with Debian's Python (/usr/bin/python3); needs numpy only. run_openfoam_swirl.sh drives it;
see its header for the reparametrisation of the time-dependent flow as two steady-flow runs.

The flow (the project's definition, docs/method.md §6 case 2) on [0, 1]^2:
    u = sin^2(pi x) sin(2 pi y) g(t),  v = -sin^2(pi y) sin(2 pi x) g(t),  g(t) = cos(pi t / T),
T = 1.5; the tracer starts as a cosine bell of radius 0.15 at (0.5, 0.75) and is back at t = T.

    /usr/bin/python3 swirl_openfoam.py steps --n N [--courant 0.5]
        prints the number of time steps of each half (the pseudo-time T/pi) for a largest
        Courant number of about `--courant`
    /usr/bin/python3 swirl_openfoam.py mesh CASE --n N
        writes the blockMeshDict of an N x N x 1 mesh (walls around, empty front and back)
    /usr/bin/python3 swirl_openfoam.py case CASE --n N --scheme S --steps K --direction {1,-1}
                                       [--ddt backward] [--initial T_FILE]
        writes the controls, U = direction * u0 at the cell centres and T: the cosine bell at the
        cell centres, or the file T_FILE (the end of the first half) for the second half
    /usr/bin/python3 swirl_openfoam.py errors T_FILE --half HALF_FILE --n N
        prints, as JSON, the relative L2 errors of the field HALF_FILE (the end of the first half,
        t = T/2) and of the final field T_FILE (t = T), see `errors`

The cells hold point values of the bell at their centres (not cell averages): the exact solution
is compared with OpenFOAM's field at the cell centres, and on the 101 x 101 nodes i/100 of
[0, 1]^2 with the cell-centre field interpolated bilinearly (zero gradient at the walls). At
t = T the exact solution is the initial bell; at t = T/2 it is the bell at the foot of each point's
trajectory, traced back from t = T/2 to 0 in the time-dependent flow (u0 times g(t)) with
classical RK4 in steps of T/2000, as the project's own reference (trace_back_reference) does.
"""
import argparse
import json
import math
import re
from pathlib import Path

import numpy as np

T_PERIOD = 1.5
HALF = T_PERIOD / math.pi           # pseudo-time s = integral of g over [0, T/2]
CENTER = (0.5, 0.75)
RADIUS = 0.15
MAX_SPEED_SUM = 3 * math.sqrt(3) / 4  # max of |u0| + |v0| on [0, 1]^2 (OpenFOAM's Courant number)
GRID_NODES = 101
REFERENCE_STEPS = 1000              # RK4 steps of T/2000 from t = T/2 back to 0

DIV_SCHEMES = {
    "linear": "Gauss linear",
    "linearUpwind": "Gauss linearUpwind grad(T)",
    "limitedLinear": "Gauss limitedLinear 1",
}
DDT_SCHEMES = {"backward": "backward", "CrankNicolson": "CrankNicolson 0.9", "Euler": "Euler"}

HEADER = """FoamFile
{{
    version     2.0;
    format      ascii;
    class       {cls};
    object      {obj};
}}
"""


def foam_file(path, cls, obj, body):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(HEADER.format(cls=cls, obj=obj) + body)


def bell(x, y):
    r = np.hypot(x - CENTER[0], y - CENTER[1])
    return np.where(r < RADIUS, 0.5 * (1 + np.cos(np.pi * np.minimum(r / RADIUS, 1))), 0.0)


def velocity(x, y):
    """u0 (the flow without its factor g(t))."""
    return (np.sin(np.pi * x) ** 2 * np.sin(2 * np.pi * y),
            -np.sin(np.pi * y) ** 2 * np.sin(2 * np.pi * x))


def exact_half(x, y):
    """The exact solution at t = T/2: each point (x, y) is traced back to t = 0 in the flow
    g(t) u0 with classical RK4 (REFERENCE_STEPS steps, the positions clamped to [0, 1]^2 after
    each), and the bell is read at the foot of the trajectory."""
    px, py = np.array(x, dtype=float), np.array(y, dtype=float)
    dt = -0.5 * T_PERIOD / REFERENCE_STEPS

    def rate(t, qx, qy):
        u, v = velocity(qx, qy)
        g = math.cos(math.pi * t / T_PERIOD)
        return g * u, g * v

    t = 0.5 * T_PERIOD
    for _ in range(REFERENCE_STEPS):
        k1 = rate(t, px, py)
        k2 = rate(t + dt / 2, px + dt / 2 * k1[0], py + dt / 2 * k1[1])
        k3 = rate(t + dt / 2, px + dt / 2 * k2[0], py + dt / 2 * k2[1])
        k4 = rate(t + dt, px + dt * k3[0], py + dt * k3[1])
        px = np.clip(px + dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]), 0.0, 1.0)
        py = np.clip(py + dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1]), 0.0, 1.0)
        t += dt
    return bell(px, py)


def centres(n):
    """Cell centres in blockMesh's order (x fastest), as n x n arrays indexed [j, i]."""
    c = (np.arange(n) + 0.5) / n
    x, y = np.meshgrid(c, c)
    return x, y


def steps_per_half(n, courant):
    return math.ceil(HALF * MAX_SPEED_SUM * n / courant - 1e-9)


def write_mesh(case, n):
    dz = 1.0 / n
    verts = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, dz), (1, 0, dz), (1, 1, dz), (0, 1, dz)]
    body = ("scale 1;\n\nvertices\n(\n" + "\n".join(f"    ({x} {y} {z})" for x, y, z in verts) +
            f"\n);\n\nblocks\n(\n    hex (0 1 2 3 4 5 6 7) ({n} {n} 1) simpleGrading (1 1 1)\n);\n\n"
            "edges\n(\n);\n\nboundary\n(\n"
            "    walls\n    {\n        type wall;\n        faces\n        (\n"
            "            (0 4 7 3)\n            (1 2 6 5)\n            (0 1 5 4)\n            (3 7 6 2)\n"
            "        );\n    }\n"
            "    frontAndBack\n    {\n        type empty;\n        faces\n        (\n"
            "            (0 3 2 1)\n            (4 5 6 7)\n        );\n    }\n"
            ");\n\nmergePatchPairs\n(\n);\n")
    foam_file(case / "system/blockMeshDict", "dictionary", "blockMeshDict", body)


def scalar_list(values):
    return f"nonuniform List<scalar>\n{values.size}\n(\n" + "\n".join(f"{v:.17g}" for v in values) + "\n)"


def read_internal_field(path, n):
    text = Path(path).read_text()
    m = re.search(r"internalField\s+nonuniform\s+List<scalar>\s*(\d+)\s*\(([^)]*)\)", text)
    if not m:
        raise SystemExit(f"{path}: no nonuniform internalField")
    values = np.array(m.group(2).split(), dtype=float)
    if int(m.group(1)) != n * n or values.size != n * n:
        raise SystemExit(f"{path}: {values.size} values, expected {n * n}")
    return values.reshape(n, n)


def write_case(case, n, scheme, steps, direction, ddt, initial):
    write_mesh(case, n)
    foam_file(case / "system/controlDict", "dictionary", "controlDict", f"""
application     scalarTransportFoam;
startFrom       startTime;
startTime       0;
stopAt          endTime;
endTime         {HALF!r};
deltaT          {HALF / steps!r};
writeControl    timeStep;
writeInterval   {steps};
writeFormat     ascii;
writePrecision  17;
writeCompression off;
timeFormat      general;
timePrecision   12;
runTimeModifiable false;
""")
    foam_file(case / "system/fvSchemes", "dictionary", "fvSchemes", f"""
ddtSchemes      {{ default {DDT_SCHEMES[ddt]}; }}
gradSchemes     {{ default Gauss linear; }}
divSchemes      {{ default none; div(phi,T) {DIV_SCHEMES[scheme]}; }}
laplacianSchemes {{ default Gauss linear corrected; }}
interpolationSchemes {{ default linear; }}
snGradSchemes   {{ default corrected; }}
""")
    foam_file(case / "system/fvSolution", "dictionary", "fvSolution", """
solvers
{
    T { solver PBiCGStab; preconditioner DILU; tolerance 1e-12; relTol 0; maxIter 5000; }
}
SIMPLE { nNonOrthogonalCorrectors 0; }
""")
    foam_file(case / "constant/transportProperties", "dictionary", "transportProperties",
              "\nDT              0;\n")
    x, y = centres(n)
    u, v = velocity(x, y)
    vectors = "\n".join(f"({direction * a:.17g} {direction * b:.17g} 0)" for a, b in zip(u.ravel(), v.ravel()))
    # U at the cell centres; scalarTransportFoam interpolates it linearly to the faces for phi.
    foam_file(case / "0/U", "volVectorField", "U", f"""
dimensions      [0 1 -1 0 0 0 0];
internalField   nonuniform List<vector>
{n * n}
(
{vectors}
)
;
boundaryField
{{
    walls        {{ type fixedValue; value uniform (0 0 0); }}
    frontAndBack {{ type empty; }}
}}
""")
    c = read_internal_field(initial, n) if initial else bell(x, y)
    foam_file(case / "0/T", "volScalarField", "T", f"""
dimensions      [0 0 0 0 0 0 0];
internalField   {scalar_list(c.ravel())};
boundaryField
{{
    walls        {{ type zeroGradient; }}
    frontAndBack {{ type empty; }}
}}
""")


def bilinear(c, nodes):
    """Interpolates the cell-centre field c[j, i] of an n x n mesh on [0, 1]^2 bilinearly onto the
    nodes (k / (nodes - 1), l / (nodes - 1)); outside the outermost centres it is constant along
    the wall normal (zero gradient)."""
    n = c.shape[0]
    p = np.clip(np.linspace(0.0, 1.0, nodes) * n - 0.5, 0.0, n - 1.0)
    i0 = np.minimum(np.floor(p).astype(int), n - 2)
    w = p - i0
    cy = c[i0, :] * (1 - w)[:, None] + c[i0 + 1, :] * w[:, None]          # along y (rows)
    return cy[:, i0] * (1 - w)[None, :] + cy[:, i0 + 1] * w[None, :]      # along x (columns)


def rel_l2(a, exact):
    return float(np.sqrt(np.sum((a - exact) ** 2) / np.sum(exact ** 2)))


def field_errors(c, exact_centres, exact_nodes):
    return (rel_l2(c, exact_centres), rel_l2(bilinear(c, GRID_NODES), exact_nodes),
            rel_l2(bilinear(exact_centres, GRID_NODES), exact_nodes), float(c.min()), float(c.max()))


def errors(path, half_path, n):
    """Relative L2 errors of OpenFOAM's field at t = T (path; the exact solution is the initial
    bell) and at t = T/2 (half_path; the exact solution is exact_half):
    rel_l2_centres, rel_l2_half_centres: the cell values against the exact solution at the cell
    centres; rel_l2_grid101, rel_l2_half_grid101: the cell values interpolated bilinearly onto the
    101 x 101 nodes against the exact solution at the nodes; rel_l2_grid101_interpolation_only,
    rel_l2_half_grid101_interpolation_only: the same interpolation applied to the exact
    cell-centre values (the part of the grid101 error that the interpolation alone makes);
    min, max, min_half, max_half: the smallest and largest cell values."""
    x, y = centres(n)
    g = np.linspace(0.0, 1.0, GRID_NODES)
    gx, gy = np.meshgrid(g, g)
    half = field_errors(read_internal_field(half_path, n), exact_half(x, y), exact_half(gx, gy))
    end = field_errors(read_internal_field(path, n), bell(x, y), bell(gx, gy))
    out = {}
    for suffix, values in (("", end), ("_half", half)):
        out.update({f"rel_l2{suffix}_centres": values[0], f"rel_l2{suffix}_grid101": values[1],
                    f"rel_l2{suffix}_grid101_interpolation_only": values[2],
                    f"min{suffix}": values[3], f"max{suffix}": values[4]})
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="command", required=True)
    s = sub.add_parser("steps")
    s.add_argument("--n", type=int, required=True)
    s.add_argument("--courant", type=float, default=0.5)
    m = sub.add_parser("mesh")
    m.add_argument("case", type=Path)
    m.add_argument("--n", type=int, required=True)
    c = sub.add_parser("case")
    c.add_argument("case", type=Path)
    c.add_argument("--n", type=int, required=True)
    c.add_argument("--scheme", choices=sorted(DIV_SCHEMES), required=True)
    c.add_argument("--steps", type=int, required=True)
    c.add_argument("--direction", type=int, choices=(1, -1), required=True)
    c.add_argument("--ddt", choices=sorted(DDT_SCHEMES), default="backward")
    c.add_argument("--initial", type=Path)
    e = sub.add_parser("errors")
    e.add_argument("field", type=Path)
    e.add_argument("--half", type=Path, required=True)
    e.add_argument("--n", type=int, required=True)
    a = ap.parse_args()
    if a.command == "steps":
        print(steps_per_half(a.n, a.courant))
    elif a.command == "mesh":
        write_mesh(a.case, a.n)
    elif a.command == "case":
        write_case(a.case, a.n, a.scheme, a.steps, a.direction, a.ddt, a.initial)
    else:
        print(json.dumps(errors(a.field, a.half, a.n)))


if __name__ == "__main__":
    main()
