"""Particle-to-grid interpolation with PySPH, for the reconstruction benchmark.

Run with Debian's Python (/usr/bin/python3, python3-pysph):

    /usr/bin/python3 bench/peers/pysph_interpolate.py time --per-axis 100 --nodes 128 \
        --kernel m4 --method plain
    /usr/bin/python3 bench/peers/pysph_interpolate.py check --reference nodes.txt \
        --per-axis 20 --nodes 16 --kernel m4 --method plain

The problem is bench/bench_reconstruction.cpp's: particles at the centres of a per_axis^3
lattice over [0, 2 pi]^3 (spacing h, volume h^3 each) carrying c = 1 + 0.5 sin x sin y sin z,
interpolated onto nodes^3 nodes spanning the same box (nodes on the faces), no periodic
images, with pysph.tools.interpolator.Interpolator.

Kernels and smoothing length: PySPH's kernels take q = r / h with support 2h; its CubicSpline
is partrans's M4 and its WendlandQuintic is partrans's Wendland C2 (same profile, same
normalisation), so PySPH's h is partrans's epsilon: h = 1.5 x spacing.

Methods: Interpolator's default, method='shepard', is sum W c / sum W. With equal particle
volumes that is partrans's `rsf`, sum c v W / sum v W, so `--method rsf` uses it. `--method
plain` uses method='sph', sum (m / rho) W c, with m = h^3 and rho = 1: sum c_p v_p W =
sum Gamma_p W, partrans's `plain`.

Threads: PySPH's generated loops run on one thread unless compyle is told to use OpenMP;
`--threads N` with N > 1 turns it on and sets OMP_NUM_THREADS = N before PySPH is loaded (the
neighbour search is built serially either way). The first use of a kernel compiles a Cython
extension (cached under ~/.pysph); that compilation is not timed.

`time` prints JSON with the median over --reps of the time for one reconstruction: building
the neighbour search (as partrans's cell list is part of its time) and interpolating.
`check` compares with partrans's answer (bench/check.cpp, `partrans_bench_check reconstruct`)
and exits with status 1 if the largest difference, relative to the largest value, exceeds
--tolerance.
"""
import argparse
import json
import os
import statistics
import sys
import time

import numpy as np

TWO_PI = 2 * np.pi
EPS_OVER_H = 1.5


def parse():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mode", choices=["time", "check"])
    parser.add_argument("--per-axis", type=int, default=100, help="particles per axis (100: 10^6 particles)")
    parser.add_argument("--nodes", type=int, default=128, help="output nodes per axis")
    parser.add_argument("--kernel", choices=["m4", "wendland_c2"], default="m4")
    parser.add_argument("--method", choices=["plain", "rsf"], default="plain")
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--reps", type=int, default=3, help="time: timed reconstructions")
    parser.add_argument("--reference", help="check: partrans's 'x y z c' per node, x fastest")
    parser.add_argument("--tolerance", type=float, default=1e-10)
    return parser.parse_args()


def main():
    args = parse()
    if args.threads > 1:
        os.environ["OMP_NUM_THREADS"] = str(args.threads)
    # Imported after OMP_NUM_THREADS is set: the OpenMP runtime reads it when first loaded.
    from compyle.config import get_config
    get_config().use_openmp = args.threads > 1
    import pysph
    from pysph.base.kernels import CubicSpline, WendlandQuintic
    from pysph.base.utils import get_particle_array
    from pysph.tools.interpolator import Interpolator

    spacing = TWO_PI / args.per_axis
    centres = (np.arange(args.per_axis) + 0.5) * spacing
    z, y, x = np.meshgrid(centres, centres, centres, indexing="ij")  # x fastest, partrans's order
    x, y, z = x.ravel(), y.ravel(), z.ravel()
    n = len(x)
    particles = get_particle_array(name="tracer", x=x, y=y, z=z, h=np.full(n, EPS_OVER_H * spacing),
                                   m=np.full(n, spacing**3), rho=np.ones(n))
    particles.add_property("c")
    particles.c[:] = 1 + 0.5 * np.sin(x) * np.sin(y) * np.sin(z)

    axis = np.linspace(0.0, TWO_PI, args.nodes)
    gz, gy, gx = np.meshgrid(axis, axis, axis, indexing="ij")
    kernel = CubicSpline(dim=3) if args.kernel == "m4" else WendlandQuintic(dim=3)
    method = "sph" if args.method == "plain" else "shepard"
    interpolator = Interpolator([particles], kernel=kernel, x=gx.ravel(), y=gy.ravel(), z=gz.ravel(),
                                method=method)  # compiles on first use

    def reconstruct():
        interpolator.update_particle_arrays([particles])  # a new neighbour search
        return interpolator.interpolate("c")

    result = {"particles": n, "per_axis": args.per_axis, "nodes": args.nodes ** 3, "nodes_per_axis": args.nodes,
              "kernel": args.kernel, "method": args.method, "pysph_method": method, "threads": args.threads,
              "h_over_spacing": EPS_OVER_H, "pysph": pysph.__version__}
    if args.mode == "check":
        values = reconstruct()
        reference = np.loadtxt(args.reference, ndmin=2)
        if reference.shape != (values.size, 4):
            sys.exit(f"pysph_interpolate: {args.reference} has shape {reference.shape}, expected ({values.size}, 4)")
        grid = np.stack([gx.ravel(), gy.ravel(), gz.ravel()], axis=1)
        if np.max(np.abs(reference[:, :3] - grid)) > 1e-12:
            sys.exit("pysph_interpolate: the reference's nodes are not this script's nodes")
        diff = float(np.max(np.abs(values - reference[:, 3])) / np.max(np.abs(reference[:, 3])))
        result.update(max_rel_diff=diff, tolerance=args.tolerance, ok=diff <= args.tolerance)
        print(json.dumps(result))
        sys.exit(0 if result["ok"] else 1)

    # No untimed warm-up: the first call after compilation is no slower than the next ones.
    seconds = []
    for _ in range(args.reps):
        start = time.perf_counter()
        reconstruct()
        seconds.append(time.perf_counter() - start)
    result.update(s_per_reconstruction=statistics.median(seconds), s_all=seconds)
    print(json.dumps(result))


if __name__ == "__main__":
    main()
