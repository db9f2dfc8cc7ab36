"""RK4 advection with SciPy: what a PIV user would write for the Rk4GridTrilinear benchmark.

Run with Debian's Python (/usr/bin/python3, python3-scipy and python3-numpy):

    /usr/bin/python3 bench/peers/scipy_advection.py time --per-axis 100 --grid 64
    /usr/bin/python3 bench/peers/scipy_advection.py check --reference positions.txt \
        --per-axis 10 --grid 16 --steps 10 --dt 0.05

The field is the one bench/bench_advection.cpp builds: the ABC flow (A = 1, B = sqrt(2/3),
C = sqrt(1/3)) sampled on N^3 nodes spanning [0, 2 pi]^3 with nodes on both faces (node N-1 is
node 0 again), interpolated trilinearly by scipy.interpolate.RegularGridInterpolator, with
positions wrapped into the period by np.mod before each evaluation (the particles themselves
are not wrapped, as in partrans). Particles start one per cell of a per_axis^3 lattice, x
fastest, in partrans's order. One vectorised classical RK4 step moves all particles at once.

partrans computes div u as well in each evaluation (for the particle volumes); this script
computes only the velocity, as a user after trajectories would.

Threads: RegularGridInterpolator and NumPy's element-wise operations run on one thread;
nothing here calls BLAS. The JSON output records OMP_NUM_THREADS and OPENBLAS_NUM_THREADS as
found, and `threads` is 1.

`time` prints JSON: the median over the timed steps (after one untimed step) of the time per
step, and particle-steps per second. `check` runs the same steps on a small problem and
compares the positions with partrans's (bench/check.cpp, `partrans_bench_check advect`); it
prints JSON and exits with status 1 if they differ by more than --tolerance.
"""
import argparse
import json
import os
import statistics
import sys
import time

import numpy as np
import scipy
from scipy.interpolate import RegularGridInterpolator

TWO_PI = 2 * np.pi
A, B, C = 1.0, np.sqrt(2.0 / 3.0), np.sqrt(1.0 / 3.0)


def abc_interpolator(n):
    """Trilinear interpolator of the ABC velocity sampled on n^3 nodes over [0, 2 pi]^3."""
    axis = np.linspace(0.0, TWO_PI, n)  # the same nodes as partrans's Axis::uniform
    x, y, z = np.meshgrid(axis, axis, axis, indexing="ij")
    u = np.stack([A * np.sin(z) + C * np.cos(y), B * np.sin(x) + A * np.cos(z), C * np.sin(y) + B * np.cos(x)], axis=-1)
    # fill_value=None: a wrapped coordinate that rounds to exactly 2 pi is still inside.
    return RegularGridInterpolator((axis, axis, axis), u, method="linear", bounds_error=False, fill_value=None)


def lattice(per_axis):
    """(n, 3) positions: one particle at the centre of each lattice cell, x fastest."""
    h = TWO_PI / per_axis
    centres = (np.arange(per_axis) + 0.5) * h
    z, y, x = np.meshgrid(centres, centres, centres, indexing="ij")
    return np.stack([x.ravel(), y.ravel(), z.ravel()], axis=1)


def rk4_step(velocity, x, dt):
    """One classical RK4 step of all particles, summed in the order partrans sums it."""
    def u(p):
        return velocity(np.mod(p, TWO_PI))

    k1 = u(x)
    k2 = u(x + 0.5 * dt * k1)
    k3 = u(x + 0.5 * dt * k2)
    k4 = u(x + dt * k3)
    acc = (1.0 / 6) * k1
    acc += (1.0 / 3) * k2
    acc += (1.0 / 3) * k3
    acc += (1.0 / 6) * k4
    return x + dt * acc


def run_time(args):
    velocity = abc_interpolator(args.grid)
    x = lattice(args.per_axis)
    x = rk4_step(velocity, x, args.dt)  # untimed: first-touch of the temporaries
    seconds = []
    for _ in range(args.steps):
        start = time.perf_counter()
        x = rk4_step(velocity, x, args.dt)
        seconds.append(time.perf_counter() - start)
    step = statistics.median(seconds)
    return {
        "particles": len(x), "per_axis": args.per_axis, "grid": args.grid, "steps": args.steps, "dt": args.dt,
        "s_per_step": step, "s_per_step_all": seconds, "particle_steps_per_s": len(x) / step,
        "threads": 1, "OMP_NUM_THREADS": os.environ.get("OMP_NUM_THREADS"),
        "OPENBLAS_NUM_THREADS": os.environ.get("OPENBLAS_NUM_THREADS"),
        "numpy": np.__version__, "scipy": scipy.__version__,
    }


def run_check(args):
    velocity = abc_interpolator(args.grid)
    x = lattice(args.per_axis)
    start = x.copy()
    for _ in range(args.steps):
        x = rk4_step(velocity, x, args.dt)
    reference = np.loadtxt(args.reference, ndmin=2)
    if reference.shape != x.shape:
        sys.exit(f"scipy_advection: {args.reference} has shape {reference.shape}, expected {x.shape}")
    diff = float(np.max(np.abs(x - reference)))
    return {
        "particles": len(x), "per_axis": args.per_axis, "grid": args.grid, "steps": args.steps, "dt": args.dt,
        "max_abs_diff": diff, "max_displacement": float(np.max(np.abs(x - start))),
        "tolerance": args.tolerance, "ok": diff <= args.tolerance,
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mode", choices=["time", "check"])
    parser.add_argument("--per-axis", type=int, default=100, help="particles per axis (100: 10^6 particles)")
    parser.add_argument("--grid", type=int, default=64, help="field nodes per axis")
    parser.add_argument("--steps", type=int, default=5, help="timed steps (time) or steps before comparing (check)")
    parser.add_argument("--dt", type=float, default=1e-3)
    parser.add_argument("--reference", help="check: partrans positions after the steps, one 'x y z' line per particle")
    parser.add_argument("--tolerance", type=float, default=1e-10, help="check: largest accepted position difference")
    args = parser.parse_args()
    if args.mode == "check":
        if not args.reference:
            parser.error("check needs --reference")
        result = run_check(args)
        print(json.dumps(result))
        sys.exit(0 if result["ok"] else 1)
    print(json.dumps(run_time(args)))


if __name__ == "__main__":
    main()
