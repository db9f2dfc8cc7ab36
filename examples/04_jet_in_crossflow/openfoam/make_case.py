"""Writes the OpenFOAM case of the laminar jet in crossflow (run with /usr/bin/python3).

A square jet exit of side D = 1 centred at the origin of the wall z = 0, bulk velocity 4
(uniform profile) into a uniform crossflow U = 1 along x, Re = U D / nu = 100. The domain is
x in [-5, 15], y in [-5, 5], z in [0, 12]: 3 x 3 blocks in (x, y), the middle one exactly over
the exit, graded towards it and towards the wall. `--cells-per-d` sets the resolution (cells
across the exit); the other blocks follow.

    /usr/bin/python3 make_case.py CASE_DIR [--cells-per-d 8] [--iterations 2000]
    /usr/bin/python3 make_case.py CASE_DIR --tracer DT [--tracer-residual 1e-6] [--tracer-iterations 500]

The tracer case iterates scalarTransportFoam until the initial residual of T is below
`--tracer-residual` (default 1e-6, SIMPLE residualControl; about 20 iterations on these
meshes), at most `--tracer-iterations` (default 500). The explicit (deferred-correction) part
of `linearUpwind` needs those iterations: after 3 the residual is still 0.2 and the tracer is
off by about 9 % in the cross planes. `--tracer-residual 0` turns the residual control off and
runs exactly `--tracer-iterations`. Whether a run converged is for the caller to check
(run_openfoam.sh looks for "SIMPLE solution converged" in the log and stops if it is missing).
"""
import argparse
import math
from pathlib import Path

HEADER = """FoamFile
{{
    version     2.0;
    format      ascii;
    class       {cls};
    object      {obj};
}}
"""

X = [-5.0, -0.5, 0.5, 15.0]
Y = [-5.0, -0.5, 0.5, 5.0]
Z = [0.0, 12.0]
NU = 0.01          # Re = U D / nu = 100
U_CROSS = 1.0
U_JET = 4.0        # velocity ratio 4


def graded_cells(length, fine, expansion):
    """Cells of a geometric series whose fine end has width ~`fine` and ratio `expansion`
    between its coarse and fine ends: the count follows from the mean width."""
    coarse = fine * expansion
    mean = (coarse - fine) / math.log(expansion) if expansion != 1 else fine
    return max(2, round(length / mean))


def foam_file(path, cls, obj, body):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(HEADER.format(cls=cls, obj=obj) + body)


def block_mesh(n_jet):
    h = 1.0 / n_jet
    nx = [graded_cells(X[1] - X[0], h, 4), n_jet, graded_cells(X[3] - X[2], h, 3)]
    ny = [graded_cells(Y[1] - Y[0], h, 4), n_jet, graded_cells(Y[3] - Y[2], h, 4)]
    nz = graded_cells(Z[1] - Z[0], 0.75 * h, 4)
    gx = [0.25, 1, 3]
    gy = [0.25, 1, 4]

    def v(i, j, k):
        return i + 4 * j + 16 * k

    verts = "\n".join(f"    ({X[i]} {Y[j]} {Z[k]})" for k in range(2) for j in range(4) for i in range(4))
    blocks = []
    for j in range(3):
        for i in range(3):
            ids = [v(i, j, 0), v(i + 1, j, 0), v(i + 1, j + 1, 0), v(i, j + 1, 0),
                   v(i, j, 1), v(i + 1, j, 1), v(i + 1, j + 1, 1), v(i, j + 1, 1)]
            blocks.append(f"    hex ({' '.join(map(str, ids))}) ({nx[i]} {ny[j]} {nz}) "
                          f"simpleGrading ({gx[i]} {gy[j]} 4)")

    def quad(a, b, c, d):
        return f"            ({a} {b} {c} {d})"

    # Faces listed with outward normals (right-hand rule).
    inlet = [quad(v(0, j, 0), v(0, j, 1), v(0, j + 1, 1), v(0, j + 1, 0)) for j in range(3)]
    outlet = [quad(v(3, j, 0), v(3, j + 1, 0), v(3, j + 1, 1), v(3, j, 1)) for j in range(3)]
    sides = [quad(v(i, 0, 0), v(i + 1, 0, 0), v(i + 1, 0, 1), v(i, 0, 1)) for i in range(3)]
    sides += [quad(v(i, 3, 0), v(i, 3, 1), v(i + 1, 3, 1), v(i + 1, 3, 0)) for i in range(3)]
    top = [quad(v(i, j, 1), v(i + 1, j, 1), v(i + 1, j + 1, 1), v(i, j + 1, 1))
           for j in range(3) for i in range(3)]
    bottom = [(i, j) for j in range(3) for i in range(3)]
    wall = [quad(v(i, j, 0), v(i, j + 1, 0), v(i + 1, j + 1, 0), v(i + 1, j, 0))
            for (i, j) in bottom if (i, j) != (1, 1)]
    jet = [quad(v(1, 1, 0), v(1, 2, 0), v(2, 2, 0), v(2, 1, 0))]

    def patch(name, kind, faces):
        return f"    {name}\n    {{\n        type {kind};\n        faces\n        (\n" + "\n".join(faces) + "\n        );\n    }\n"

    body = ("scale 1;\n\nvertices\n(\n" + verts + "\n);\n\nblocks\n(\n" + "\n".join(blocks) +
            "\n);\n\nedges\n(\n);\n\nboundary\n(\n" + patch("inlet", "patch", inlet) +
            patch("outlet", "patch", outlet) + patch("sides", "patch", sides) + patch("top", "patch", top) +
            patch("wall", "wall", wall) + patch("jet", "patch", jet) + ");\n\nmergePatchPairs\n(\n);\n")
    cells = (sum(nx)) * (sum(ny)) * nz
    return body, cells


def write_control_dict(case, application, start_from, end):
    """Steady runs: iterations as unit time steps, only the last one written (binary)."""
    foam_file(case / "system/controlDict", "dictionary", "controlDict", f"""
application     {application};
startFrom       {start_from};
startTime       0;
stopAt          endTime;
endTime         {end};
deltaT          1;
writeControl    timeStep;
writeInterval   {end};
purgeWrite      1;
writeFormat     binary;
writePrecision  8;
writeCompression off;
timeFormat      general;
timePrecision   6;
runTimeModifiable false;
""")


def write_flow_case(case, n_jet, iterations):
    body, cells = block_mesh(n_jet)
    foam_file(case / "system/blockMeshDict", "dictionary", "blockMeshDict", body)
    write_control_dict(case, "simpleFoam", "latestTime", iterations)

    foam_file(case / "system/fvSchemes", "dictionary", "fvSchemes", """
ddtSchemes      { default steadyState; }
gradSchemes     { default Gauss linear; }
divSchemes
{
    default         none;
    div(phi,U)      bounded Gauss upwind;
    div((nuEff*dev2(T(grad(U))))) Gauss linear;
}
laplacianSchemes { default Gauss linear corrected; }
interpolationSchemes { default linear; }
snGradSchemes   { default corrected; }
""")
    foam_file(case / "system/fvSolution", "dictionary", "fvSolution", """
solvers
{
    p { solver GAMG; tolerance 1e-08; relTol 0.05; smoother GaussSeidel; }
    U { solver smoothSolver; smoother symGaussSeidel; tolerance 1e-08; relTol 0.1; }
}
SIMPLE
{
    nNonOrthogonalCorrectors 0;
    consistent      yes;
    residualControl { p 1e-5; U 1e-6; }
}
relaxationFactors { equations { U 0.9; } }
""")
    foam_file(case / "constant/transportProperties", "dictionary", "transportProperties",
              f"\ntransportModel  Newtonian;\nnu              {NU};\n")
    foam_file(case / "constant/turbulenceProperties", "dictionary", "turbulenceProperties",
              "\nsimulationType laminar;\n")
    foam_file(case / "0/U", "volVectorField", "U", f"""
dimensions      [0 1 -1 0 0 0 0];
internalField   uniform ({U_CROSS} 0 0);
boundaryField
{{
    inlet  {{ type fixedValue; value uniform ({U_CROSS} 0 0); }}
    jet    {{ type fixedValue; value uniform (0 0 {U_JET}); }}
    wall   {{ type noSlip; }}
    top    {{ type slip; }}
    sides  {{ type slip; }}
    outlet {{ type inletOutlet; inletValue uniform (0 0 0); value uniform ({U_CROSS} 0 0); }}
}}
""")
    foam_file(case / "0/p", "volScalarField", "p", """
dimensions      [0 2 -2 0 0 0 0];
internalField   uniform 0;
boundaryField
{
    inlet  { type zeroGradient; }
    jet    { type zeroGradient; }
    wall   { type zeroGradient; }
    top    { type zeroGradient; }
    sides  { type zeroGradient; }
    outlet { type fixedValue; value uniform 0; }
}
""")
    return cells


def write_tracer_controls(case, diffusivity, iterations=500, residual=1e-6):
    """Steady scalarTransportFoam on the frozen flux of the flow case (its U and phi): until T's
    initial residual is below `residual`, at most `iterations`; with `residual` 0 (or None)
    exactly `iterations`."""
    write_control_dict(case, "scalarTransportFoam", "startTime", iterations)
    control = f" residualControl {{ T {residual:g}; }}" if residual else ""

    foam_file(case / "system/fvSchemes", "dictionary", "fvSchemes", """
ddtSchemes      { default steadyState; }
gradSchemes     { default Gauss linear; }
divSchemes      { default none; div(phi,T) bounded Gauss linearUpwind grad(T); }
laplacianSchemes { default Gauss linear corrected; }
interpolationSchemes { default linear; }
snGradSchemes   { default corrected; }
""")
    foam_file(case / "system/fvSolution", "dictionary", "fvSolution", """
solvers
{
    T { solver PBiCGStab; preconditioner DILU; tolerance 1e-10; relTol 0; maxIter 5000; }
}
SIMPLE { nNonOrthogonalCorrectors 0;""" + control + """ }
""")
    foam_file(case / "constant/transportProperties", "dictionary", "transportProperties",
              f"\nDT              {diffusivity};\n")
    foam_file(case / "0/T", "volScalarField", "T", """
dimensions      [0 0 0 0 0 0 0];
internalField   uniform 0;
boundaryField
{
    inlet  { type fixedValue; value uniform 0; }
    jet    { type fixedValue; value uniform 1; }
    wall   { type zeroGradient; }
    top    { type zeroGradient; }
    sides  { type zeroGradient; }
    outlet { type inletOutlet; inletValue uniform 0; value uniform 0; }
}
""")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("case", type=Path)
    ap.add_argument("--cells-per-d", type=int, default=8)
    ap.add_argument("--iterations", type=int, default=2000)
    ap.add_argument("--tracer", type=float, metavar="DT",
                    help="write the controls of a scalarTransportFoam case with diffusivity DT instead")
    ap.add_argument("--tracer-iterations", type=int, default=500, metavar="N",
                    help="most scalarTransportFoam iterations (default 500; with --tracer-residual 0 the number run)")
    ap.add_argument("--tracer-residual", type=float, default=1e-6, metavar="R",
                    help="stop scalarTransportFoam when T's initial residual is below R (residualControl; "
                         "default 1e-6; 0: no residual control, a fixed number of iterations)")
    a = ap.parse_args()
    if a.tracer is not None:
        write_tracer_controls(a.case, a.tracer, a.tracer_iterations, a.tracer_residual)
        return
    cells = write_flow_case(a.case, a.cells_per_d, a.iterations)
    print(f"{a.case}: flow case, {a.cells_per_d} cells across the exit, {cells} cells")


if __name__ == "__main__":
    main()
