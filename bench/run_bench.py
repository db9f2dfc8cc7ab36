"""Runs partrans's benchmarks and their peers, writes build/bench/results.json, and regenerates
the tables of docs/performance.md from it.

    /usr/bin/python3 bench/run_bench.py            # what `make bench` runs (about 8 min on 2 cores)
    /usr/bin/python3 bench/run_bench.py --quick    # small sizes, checks the pipeline; docs untouched
    /usr/bin/python3 bench/run_bench.py --no-docs
    /usr/bin/python3 bench/run_bench.py --filter 'Reconstruct|pysph'
    /usr/bin/python3 bench/run_bench.py --docs-only   # tables again from an existing results.json

Runs, in order: build/bin/partrans_bench (advection, reconstruction, STREAM triad; medians of
repetitions), build/bin/partrans_memory, the peers' agreement checks against
build/bin/partrans_bench_check (bench/peers/*.py; a peer that disagrees is not timed), then
the peers' timings on the same inputs as partrans's benchmarks, and last the headline
advection comparison again, partrans and SciPy alternated round by round.

results.json is a list of figures, each {name, value, unit, parameters, machine}: one per
measured or derived number, with the machine as read at run time. The tables in
docs/performance.md between <!-- bench:NAME --> and <!-- /bench:NAME --> are rewritten from
results.json only, and only after a full run without --filter. A --quick or --filter run
writes build/bench/results-partial.json instead, so that it never replaces a full run's
results.json.
"""
import argparse
import csv
import filecmp
import datetime
import json
import os
import platform
import re
import time
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs" / "performance.md"
PEERS = ROOT / "bench" / "peers"
PYTHON = "/usr/bin/python3"

# ---------------------------------------------------------------------------------------------
# Work per particle-step and per kernel evaluation, counted from the algorithms (not measured).
#
# RK4 step with volumes: the compulsory memory traffic is reading and writing each particle's
# three coordinates and ln V once per step, 8 doubles, plus reading once each cache line of
# node values that the particles' corner rows touch (the benchmark's `field_bytes` counter,
# counted exactly from the particles' cells: 5 B per particle for 10^7 particles in 128^3
# nodes, 267 B for 10^5). Any implementation moves at least this much, so the share of STREAM
# bandwidth computed from it is a lower bound on the bandwidth a step uses.
ADVECTION_BYTES_PER_PARTICLE_STEP = 8 * 8


def trilinear_evaluation_flops():
    """Floating-point operations of one trilinear evaluation of 3 velocity components and the
    divergence at a point."""
    wrap = 3 * 4            # per axis: (x - lo) / period, floor, x - period * floor(...)
    locate = 3 * 3          # per axis: s = (x - x_i) / h (2), 1 - s (1)
    weights = 8 * 2         # 8 corner weights, products of three 1D weights
    value = 3 * 8 * 2       # 3 components, 8 corners, multiply and add
    divergence = 3 * (8 * 2 + 8 * 2)  # per axis a: 8 derivative weights, then d u_a / d x_a
    return wrap + locate + weights + value + divergence


def rk4_flops_per_particle_step():
    """Four evaluations, the three stage positions x + h k (3 coordinates, multiply and add), the
    four accumulations of k and div u into the weighted sum (4 values, multiply and add), the
    final update of x and ln V (4 values, multiply and add)."""
    return 4 * trilinear_evaluation_flops() + 3 * 3 * 2 + 4 * 4 * 2 + 4 * 2


# One kernel evaluation in the scatter's row loop (grid_scatter.hpp), counted per candidate
# (every node of a computed row, inside the support or not, since the loop is vectorised):
# dx (1), |dx|^2 = (dx^2 + dy^2) + dz^2 (3), sqrt (1), q = r / eps (1), the M4 profile with
# both pieces evaluated (11; Wendland C2 8, counted as 11), the scale (1), a w and b w (2),
# the two accumulations (2). Its operands are the node's x coordinate and its two sums, read
# and written (8 + 2 x 16 bytes), from cache: a particle's rows are contiguous and its
# neighbours in store order reuse them, so the reconstruction is bound by the arithmetic, not by
# memory bandwidth, and no share of STREAM is given for it.
FLOPS_PER_KERNEL_EVAL = 1 + 3 + 1 + 1 + 11 + 1 + 2 + 2
BYTES_PER_KERNEL_EVAL = 8 + 2 * 16

# Arguments of benchmarks registered without ArgNames, by family prefix: bench_advection.cpp's
# convention (particles per axis, threads, grid nodes per axis).
POSITIONAL_ARGS = {"Rk4": ("per_axis", "threads", "grid")}
# Other spellings of those arguments, for benchmarks registered with ArgNames.
ARG_ALIASES = {"particles_per_axis": "per_axis", "grid_nodes": "grid", "field_nodes": "grid", "grid_per_axis": "grid"}

# Largest problem the SciPy peer is run on: its temporaries for 10^7 particles would need
# several GB and minutes per step.
SCIPY_MAX_PER_AXIS = 100


# ---------------------------------------------------------------------------------------------
# The machine.

def run_text(cmd, **kw):
    try:
        return subprocess.run(cmd, capture_output=True, text=True, check=False, **kw).stdout
    except OSError:
        return ""


def machine(build):
    lscpu = {}
    for line in run_text(["lscpu"]).splitlines():
        key, _, value = line.partition(":")
        lscpu[key.strip()] = value.strip()
    meminfo = Path("/proc/meminfo").read_text() if Path("/proc/meminfo").exists() else ""
    mem = re.search(r"MemTotal:\s+(\d+) kB", meminfo)
    cache = {}
    cache_file = build / "CMakeCache.txt"
    if cache_file.exists():
        for line in cache_file.read_text().splitlines():
            m = re.match(r"(CMAKE_CXX_COMPILER|CMAKE_BUILD_TYPE|CMAKE_CXX_FLAGS_RELEASE):\w+=(.*)", line)
            if m:
                cache[m.group(1)] = m.group(2)
    compiler = cache.get("CMAKE_CXX_COMPILER") or shutil.which("c++") or "c++"
    # The flags the benchmarks were really compiled with (build type, PARTRANS_NATIVE and the
    # core's own options), from the compile command of one benchmark source.
    flags = cache.get("CMAKE_CXX_FLAGS_RELEASE")
    commands = build / "compile_commands.json"
    if commands.exists():
        for entry in json.loads(commands.read_text()):
            if entry.get("file", "").endswith("bench_advection.cpp"):
                words = entry.get("command", "").split()
                flags = " ".join(w for w in words if re.match(r"-(O|m|f|std=|DNDEBUG)", w))
                break
    os_release = {}
    if Path("/etc/os-release").exists():
        for line in Path("/etc/os-release").read_text().splitlines():
            key, _, value = line.partition("=")
            os_release[key] = value.strip('"')

    def as_int(v):
        return int(v) if v and v.isdigit() else None

    sockets, per_socket = as_int(lscpu.get("Socket(s)")), as_int(lscpu.get("Core(s) per socket"))
    return {
        "cpu_model": lscpu.get("Model name") or platform.processor(),
        "logical_cpus": as_int(lscpu.get("CPU(s)")) or os.cpu_count(),
        "cores": sockets * per_socket if sockets and per_socket else None,
        "threads_per_core": as_int(lscpu.get("Thread(s) per core")),
        "memory_bytes": int(mem.group(1)) * 1024 if mem else None,
        "compiler": (run_text([compiler, "--version"]).splitlines() or [compiler])[0],
        "build_type": cache.get("CMAKE_BUILD_TYPE"),
        "cxx_flags": flags,
        "os": os_release.get("PRETTY_NAME", platform.platform()),
        "kernel": platform.release(),
        "python": platform.python_version(),
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "load_average_at_start": [round(x, 2) for x in os.getloadavg()],
    }


# ---------------------------------------------------------------------------------------------
# partrans_bench: selecting, running, and reading Google Benchmark's JSON.

STANDARD_KEYS = {"name", "family_index", "per_family_instance_index", "run_name", "run_type", "repetitions",
                 "repetition_index", "iterations", "real_time", "cpu_time", "time_unit", "aggregate_name",
                 "aggregate_unit", "label", "error_occurred", "error_message"}
NAME_SUFFIXES = re.compile(r"^(real_time|process_time|manual_time|min_time:.*|repeats:.*|iterations:.*)$")
TIME_UNITS = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}


def parse_name(run_name):
    """(family, {arg: value}) from a benchmark name: 'Family/a:1/b:2/real_time' (ArgNames) or
    'Family/1/2/real_time' (positional, named by POSITIONAL_ARGS where known)."""
    family, *parts = run_name.split("/")
    parts = [p for p in parts if not NAME_SUFFIXES.match(p)]
    names = next((v for k, v in POSITIONAL_ARGS.items() if family.startswith(k)), ())
    args = {}
    for i, part in enumerate(parts):
        key, sep, value = part.partition(":")
        if not sep:
            key, value = (names[i] if i < len(names) else f"arg{i}"), part
        key = ARG_ALIASES.get(key, key)
        try:
            args[key] = int(value)
        except ValueError:
            args[key] = value
    return family, args


def list_benchmarks(exe):
    out = subprocess.run([str(exe), "--benchmark_list_tests=true"], capture_output=True, text=True, check=True)
    return [line.strip() for line in out.stdout.splitlines() if line.strip()]


def select_benchmarks(names, quick):
    """The benchmark instances a run measures."""
    parsed = [(name, *parse_name(name)) for name in names]
    smallest = {}  # per Rk4 family: the fewest particles per axis registered
    for _, family, args in parsed:
        if family.startswith("Rk4"):
            smallest[family] = min(smallest.get(family, args.get("per_axis", 0)), args.get("per_axis", 0))
    chosen, per_family = [], {}
    for name, family, args in parsed:
        if family.startswith("Rk4"):
            # Full: every instance. Quick: the first two with the family's fewest particles.
            if quick and args.get("per_axis", 0) != smallest[family]:
                continue
            per_family[family] = per_family.get(family, 0) + 1
            if not quick or per_family[family] <= 2:
                chosen.append(name)
        elif family.startswith("ReconstructMls"):
            # The consistent orders take tens of seconds onto 128^3 nodes; docs/accuracy.md
            # gives their command and figures.
            continue
        elif family.startswith("Reconstruct"):
            # Full: 10^6 particles onto 128^3 nodes for every method and kernel, and 10^7
            # particles for plain M4 only (the cost per node does not depend on the particle
            # count at fixed eps / h). Quick: 10^6 particles onto 32^3 nodes.
            if quick:
                keep = args.get("per_axis") == 100 and args.get("nodes") == 32
            else:
                keep = args.get("nodes") == 128 and (args.get("per_axis") == 100 or family == "ReconstructPlainM4")
            if keep:
                chosen.append(name)
        else:
            chosen.append(name)
    return chosen


def run_partrans_bench(exe, names, quick, raw_dir):
    out = raw_dir / "partrans_bench.json"
    regex = "^(" + "|".join(re.escape(n) for n in names) + ")$"
    cmd = [str(exe), f"--benchmark_filter={regex}", f"--benchmark_out={out}", "--benchmark_out_format=json",
           f"--benchmark_repetitions={1 if quick else 3}"]
    if quick:
        cmd.append("--benchmark_min_time=0.01")
    print(f"run_bench: partrans_bench, {len(names)} benchmarks", flush=True)
    subprocess.run(cmd, check=True, stdout=sys.stdout, stderr=subprocess.STDOUT)
    return read_benchmark_json(out)


def read_benchmark_json(path):
    """One entry per benchmark instance: the median of each quantity over its repetitions."""
    def last_wins(pairs):  # a counter named like a standard field (threads) comes last
        return dict(pairs)

    data = json.loads(Path(path).read_text(), object_pairs_hook=last_wins)
    runs = {}
    for b in data["benchmarks"]:
        if b.get("run_type") != "iteration" or b.get("error_occurred"):
            continue
        runs.setdefault(b["run_name"], []).append(b)
    entries = []
    for run_name, reps in runs.items():
        family, args = parse_name(run_name)
        scale = TIME_UNITS[reps[0]["time_unit"]]
        times = [r["real_time"] * scale for r in reps]
        quantities = {}
        for key in reps[0]:
            if key not in STANDARD_KEYS and isinstance(reps[0][key], (int, float)):  # rates and counters
                quantities[key] = statistics.median(r[key] for r in reps)
        entries.append({"run_name": run_name, "family": family, "args": args, "s_per_iteration": statistics.median(times),
                        "spread": max(times) / min(times) - 1, "repetitions": len(reps), "quantities": quantities})
    return entries, data.get("context", {})


# ---------------------------------------------------------------------------------------------
# Figures.

def figure(name, value, unit, machine_info, **parameters):
    return {"name": name, "value": value, "unit": unit, "parameters": parameters, "machine": machine_info}


def bench_figures(entries, m):
    figures = []
    for e in entries:
        q, a, fam = e["quantities"], e["args"], e["family"]
        threads = int(q.get("threads", a.get("threads", 1)))
        common = {"benchmark": e["run_name"], "family": fam, **a, "threads": threads,
                  "repetitions": e["repetitions"], "spread": round(e["spread"], 4)}
        if fam.startswith("Rk4"):
            particles = int(q.get("particles", 0))
            rate = q.get("items_per_second", particles / e["s_per_iteration"])
            params = {"per_axis": round(particles ** (1 / 3)), **common, "particles": particles,
                      "particle_bytes_per_particle_step": ADVECTION_BYTES_PER_PARTICLE_STEP,
                      "field_bytes_per_particle_step": q.get("field_bytes", 0) / max(particles, 1)}
            params["bytes_per_particle_step"] = (params["particle_bytes_per_particle_step"] +
                                                 params["field_bytes_per_particle_step"])
            if "Trilinear" in fam:
                params["flops_per_particle_step"] = rk4_flops_per_particle_step()
            figures.append(figure("advection.particle_steps_per_s", rate, "particle-steps/s", m, **params))
            figures.append(figure("advection.s_per_step", e["s_per_iteration"], "s", m, **params))
            if "Trilinear" in fam:
                figures.append(figure("advection.flops_per_s", rate * rk4_flops_per_particle_step(), "flop/s", m,
                                      **params))
        elif fam.startswith("Reconstruct"):
            match = re.match(r"Reconstruct(Plain|Rsf)(\w+)", fam)
            method = match.group(1).lower() if match else fam
            kernel = re.sub(r"(?<!^)(?=[A-Z])", "_", match.group(2)).lower() if match else ""
            params = {**common, "method": method, "kernel": kernel, "particles": int(q.get("particles", 0)),
                      "nodes": int(q.get("nodes", 0)), "eps_over_h": q.get("eps_over_h"),
                      "kernel_evals": q.get("kernel_evals"), "candidates": q.get("candidates"),
                      "flops_per_kernel_eval": FLOPS_PER_KERNEL_EVAL, "bytes_per_kernel_eval": BYTES_PER_KERNEL_EVAL}
            figures.append(figure("reconstruction.s_per_reconstruction", e["s_per_iteration"], "s", m, **params))
            figures.append(figure("reconstruction.kernel_evals_per_s", q["kernel_evals_per_s"], "kernel evaluations/s",
                                  m, **params))
            candidates_per_s = q["kernel_evals_per_s"] * (q.get("candidates") or 0) / (q.get("kernel_evals") or 1)
            figures.append(figure("reconstruction.flops_per_s", candidates_per_s * FLOPS_PER_KERNEL_EVAL,
                                  "flop/s", m, **params))
        elif fam.startswith("RandomWalk"):
            particles = int(q.get("particles", 0))
            params = {**common, "particles": particles, "dimension": 3,
                      "normals_per_particle_step": 3, "libm_calls_per_particle_step": "2 log, 1 sincos, 1 cos"}
            figures.append(figure("diffusion.random_walk_particle_steps_per_s",
                                  q.get("items_per_second", particles / e["s_per_iteration"]), "particle-steps/s", m,
                                  **params))
            figures.append(figure("diffusion.random_walk_s_per_step", e["s_per_iteration"], "s", m, **params))
        elif fam.startswith("PeakArithmetic"):
            fused = bool(q.get("fused", a.get("fused", 0)))
            params = {**common, "fused": fused, "lanes": int(q.get("lanes", 0))}
            figures.append(figure("peak.flops_per_s", q["flops_per_s"], "flop/s", m, **params))
        elif fam.startswith("StreamTriad"):
            params = {**common, "array_bytes": q.get("array_bytes"), "arrays": 3}
            figures.append(figure("stream.triad_bytes_per_s", q["bytes_per_s"], "B/s", m, bytes_per_element=24,
                                  **params))
            figures.append(figure("stream.triad_bytes_per_s_write_allocate", q["bytes_per_s_write_allocate"], "B/s", m,
                                  bytes_per_element=32, **params))
        elif fam.startswith("ScatteredLines"):
            params = {**common, "array_bytes": q.get("array_bytes"), "bytes_per_line": 64}
            figures.append(figure("lines.scattered_lines_per_s", q["lines_per_s"], "lines/s", m, **params))
        elif fam.startswith("LinesBesideArithmetic"):
            work = LINES_BESIDE_ARITHMETIC_MODES[int(q.get("mode", a.get("mode", 0)))]
            params = {**common, "work": work, "lines_per_item": q.get("lines_per_item"),
                      "flops_per_item": q.get("flops_per_item"), "array_bytes": q.get("array_bytes")}
            figures.append(figure("lines.beside_arithmetic_s_per_item", 1e-9 * q["ns_per_item"], "s", m, **params))
        else:
            figures.append(figure(f"other.{fam}.s_per_iteration", e["s_per_iteration"], "s", m, **common))
    return figures


# bench_lines.cpp's LinesBesideArithmetic modes.
LINES_BESIDE_ARITHMETIC_MODES = {0: "arithmetic", 1: "reads", 2: "both"}


def stream_by_threads(figures):
    return {f["parameters"]["threads"]: f["value"] for f in figures if f["name"] == "stream.triad_bytes_per_s"}


def peak_by_threads(figures, fused):
    """Per thread count, the rate of fused vector multiply-adds (fused=True: the gridded RK4
    step forms its sums with them) or of separate multiplies and adds (the scatter's kernel)."""
    return {f["parameters"]["threads"]: f["value"] for f in figures
            if f["name"] == "peak.flops_per_s" and f["parameters"]["fused"] == fused}


def derived_figures(figures, m):
    """Shares of STREAM bandwidth and of the arithmetic peak, and partrans's speed over each
    peer's on the same problem."""
    out = []
    stream = stream_by_threads(figures)
    peak = {"advection": peak_by_threads(figures, True), "reconstruction": peak_by_threads(figures, False)}
    for f in figures:
        p = f["parameters"]
        if f["name"] == "advection.particle_steps_per_s" and p["threads"] in stream:
            out.append(figure("advection.stream_fraction", f["value"] * p["bytes_per_particle_step"] /
                              stream[p["threads"]], "fraction of STREAM triad bandwidth", m, **p,
                              stream_bytes_per_s=stream[p["threads"]]))
        kind = f["name"].split(".")[0]
        if f["name"] in ("advection.flops_per_s", "reconstruction.flops_per_s") and p["threads"] in peak[kind]:
            out.append(figure(kind + ".peak_fraction", f["value"] / peak[kind][p["threads"]],
                              "fraction of the peak rate of " +
                              ("fused multiply-adds" if kind == "advection" else "separate multiplies and adds"),
                              m, **p, peak_flops_per_s=peak[kind][p["threads"]]))
    out += memory_line_figures(figures, m)
    for peer in (f for f in figures if f["name"] == "advection.scipy.particle_steps_per_s"):
        pp = peer["parameters"]
        for f in figures:
            p = f["parameters"]
            # The SciPy peer runs on the uniform grid only.
            if (f["name"] == "advection.particle_steps_per_s" and p["family"].startswith("Rk4Grid")
                    and "Rectilinear" not in p["family"]
                    and p.get("per_axis") == pp["per_axis"] and p.get("grid") == pp["grid"]):
                out.append(figure("advection.partrans_over_scipy", f["value"] / peer["value"],
                                  "speed ratio (partrans / SciPy)", m, **p, scipy_particle_steps_per_s=peer["value"],
                                  scipy_threads=pp["threads"]))
    for peer in (f for f in figures if f["name"] == "reconstruction.pysph.s_per_reconstruction"):
        pp = peer["parameters"]
        for f in figures:
            p = f["parameters"]
            if (f["name"] == "reconstruction.s_per_reconstruction" and p["method"] == pp["method"]
                    and p["kernel"] == pp["kernel"] and p["particles"] == pp["particles"]
                    and p["nodes"] == pp["nodes"] and p["threads"] == pp["threads"]):
                out.append(figure("reconstruction.partrans_over_pysph", peer["value"] / f["value"],
                                  "speed ratio (partrans / PySPH)", m, **p, pysph_s_per_reconstruction=peer["value"]))
    return out


def memory_line_figures(figures, m):
    """How much of the scattered reads' time the arithmetic hides (LinesBesideArithmetic), and
    the gridded step's time as the sum of its in-cache part and its field lines at the
    scattered-line rate: the bound of a core that does not overlap the two."""
    out = []
    item = {f["parameters"]["work"]: f["value"] for f in figures if f["name"] == "lines.beside_arithmetic_s_per_item"}
    if len(item) == 3:
        p = next(f["parameters"] for f in figures if f["name"] == "lines.beside_arithmetic_s_per_item")
        hidden = (item["arithmetic"] + item["reads"] - item["both"]) / item["reads"]
        out.append(figure("lines.hidden_fraction", hidden, "fraction of the reads' time hidden by arithmetic", m,
                          lines_per_item=p["lines_per_item"], flops_per_item=p["flops_per_item"],
                          **{f"s_per_item_{k}": v for k, v in item.items()}))
    line_rate = {f["parameters"]["threads"]: f["value"] for f in figures if f["name"] == "lines.scattered_lines_per_s"}
    step = [f for f in figures if f["name"] == "advection.s_per_step" and f["parameters"]["family"] == "Rk4GridTrilinear"
            and f["parameters"].get("precision") == 64]
    for threads, rate in line_rate.items():
        in_cache = [f for f in step if f["parameters"]["threads"] == threads and f["parameters"].get("grid") == 32]
        if not in_cache:
            continue
        per_particle = in_cache[0]["value"] / in_cache[0]["parameters"]["particles"]
        for f in step:
            p = f["parameters"]
            if p["threads"] != threads or p.get("grid") != 128:
                continue
            lines = p["field_bytes_per_particle_step"] * p["particles"] / 64
            compute, fetch = per_particle * p["particles"], lines / rate
            out.append(figure("advection.line_bound_s_per_step", compute + fetch, "s", m, benchmark=p["benchmark"],
                              threads=threads, particles=p["particles"], grid=p["grid"], precision=p["precision"],
                              field_lines_per_step=lines, in_cache_s=compute, lines_s=fetch,
                              in_cache_benchmark=in_cache[0]["parameters"]["benchmark"], lines_per_s=rate,
                              measured_s=f["value"]))
    return out


# ---------------------------------------------------------------------------------------------
# Memory and the peers.

def run_json(cmd, env=None, timeout=1800):
    """Runs a command whose last line of stdout is JSON; returns (exit status, parsed or None)."""
    print("run_bench: " + " ".join(str(c) for c in cmd), flush=True)
    res = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, env=env, timeout=timeout, check=False)
    lines = res.stdout.strip().splitlines()
    try:
        parsed = json.loads(lines[-1]) if lines else None
    except json.JSONDecodeError:
        parsed = None
    if res.returncode != 0 or parsed is None:
        sys.stderr.write(res.stderr[-2000:])
    return res.returncode, parsed


def memory_figures(exe, quick, m):
    size = (40, 32, 2, 32) if quick else (215, 128, 3, 128)
    status, r = run_json([exe, *size])
    if status != 0 or r is None:
        raise RuntimeError("partrans_memory failed")
    params = {"particles": r["particles"], "field_nodes_per_axis": r["field_nodes"], "rk4_steps": r["steps"],
              "output_nodes_per_axis": r["output_nodes"], "arrays": r["arrays"], "peak_rss_after": r["peak_rss_after"]}
    return [
        figure("memory.store_bytes_per_particle", r["store_bytes_per_particle"], "B/particle", m, **params),
        figure("memory.peak_rss_bytes", r["peak_rss_bytes"], "B", m, **params),
        figure("memory.peak_rss_bytes_per_particle", r["peak_rss_bytes"] / r["particles"], "B/particle", m, **params),
    ]


JET_DIR = ROOT / "examples" / "04_jet_in_crossflow"
JET_CASE = JET_DIR / "jet.toml"
JET_REFERENCE = JET_DIR / "data" / "jet_openfoam.vti"   # OpenFOAM, the finest mesh of run_reference.sh
JET_MAKE_CASES = ("examples/04_jet_in_crossflow/openfoam/run_reference.sh (the reference meshes, reference_cN) and "
                  "examples/04_jet_in_crossflow/openfoam/run_meshes.sh (the coarser meshes, openfoam_cN)")
JET_ERRORS = ("cross_planes_mean", "symmetry_plane")


def cells_across_exit(block_mesh_dict):
    """Cells across the jet exit: the x count of the middle block (make_case.py's 3 x 3 blocks)."""
    counts = re.findall(r"hex\s*\([^)]*\)\s*\((\d+)\s+\d+\s+\d+\)", block_mesh_dict.read_text())
    return int(counts[4]) if len(counts) == 9 else None


def openfoam_jet_cases(build):
    """The OpenFOAM tracer cases (D = 0.01) of the jet in crossflow in their default build folders:
    the meshes of openfoam/run_reference.sh (reference_cN/) and of openfoam/run_meshes.sh
    (openfoam_cN/), each sampled as jet_openfoam.vti there. The reference mesh is the one whose
    sampled file is the shipped data/jet_openfoam.vti, byte for byte; of two cases of one mesh the
    run_reference.sh one is kept."""
    base = build / "examples" / "04_jet_in_crossflow"
    by_mesh = {}
    for work in sorted(base.glob("reference_c*")) + sorted(base.glob("openfoam_c*")):
        if not re.fullmatch(r"(reference|openfoam)_c\d+", work.name):
            continue
        case = work / "tracer_D0.01"
        sampled = work / "jet_openfoam.vti"
        if not (case / "0" / "phi").exists() or not sampled.exists():
            continue
        info_path = work / "run_openfoam.json"
        info = json.loads(info_path.read_text()) if info_path.exists() else {}
        log = work / "flow" / "log.simpleFoam"
        if "simpleFoam_iterations" not in info and log.exists():   # a case from before run_openfoam.json
            times = [float(d.name) for d in (work / "flow").iterdir() if re.fullmatch(r"[0-9.]+", d.name)]
            info.update(simpleFoam_iterations=int(max(times)),
                        simpleFoam_converged="SIMPLE solution converged" in log.read_text())
        block_mesh = work / "flow" / "system" / "blockMeshDict"
        cells_per_d = info.get("cells_per_d") or (cells_across_exit(block_mesh) if block_mesh.exists() else None)
        if cells_per_d in by_mesh:
            continue
        by_mesh[cells_per_d] = dict(work=work, case=case, sampled=sampled, cells_per_d=cells_per_d, info=info,
                                    reference=filecmp.cmp(sampled, JET_REFERENCE, shallow=False))
    return sorted(by_mesh.values(), key=lambda c: c["cells_per_d"] or 0)


def jet_plane_errors(runs, fields, tmp):
    """compare.py's relative L2 plane errors against the reference tracer (data/jet_openfoam.vti,
    c_D0.01), the fields evaluated at the nodes of the first run's output grid: {label: row}."""
    cmd = [PYTHON, str(JET_DIR / "compare.py"), "--openfoam", str(JET_REFERENCE), "--tracer", "c_D0.01",
           "--out", str(tmp / "jet_compare"), "--no-figures"]
    cmd += [f"{label}={path}" for label, path in runs]
    for label, path in fields:
        cmd += ["--field", f"{label}={path}"]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        print(f"run_bench: compare.py failed, no plane errors: {done.stderr.strip()[-1000:]}", file=sys.stderr)
        return {}
    print(done.stdout.strip())
    with open(tmp / "jet_compare" / "planes.csv") as f:
        return {row["run"]: {k: float(v) for k, v in row.items() if k not in ("run", "array", "grid_spacing")}
                for row in csv.DictReader(f)}


def whole_run_figures(bindir, build, quick, m, tmp):
    """The jet-in-crossflow demo case (plain) run to its steady criterion, 1 and 2 threads, and
    OpenFOAM's scalarTransportFoam on the same tracer for every OpenFOAM case found in the build
    folder (openfoam_jet_cases: the reference mesh and the coarser ones). Each gets its plane errors
    against the reference tracer (compare.py, at partrans' output nodes), and each partrans run the
    ratio of its wall time to the OpenFOAM time at matched error: the coarsest mesh whose error is
    at most partrans', for the mean cross-plane error and for the symmetry plane."""
    figures = []
    settings = []   # the case as shipped: the recommended settings (docs/jet-in-crossflow.md)
    if quick:
        settings += ["--set", "time.end=4", "--set", "average.start=2"]
    runs = []
    for threads in (1, 2):
        out = tmp / f"jet_{threads}"
        start = time.monotonic()
        done = subprocess.run([str(bindir / "partrans"), "run", str(JET_CASE), "--output", str(out), "--threads",
                               str(threads), *settings], capture_output=True, text=True)
        wall = time.monotonic() - start
        if done.returncode != 0:
            raise RuntimeError(f"partrans run {JET_CASE} failed: {done.stderr.strip()}")
        steady = re.search(r"steady at t = ([0-9.eE+-]+)", done.stdout)
        head = re.search(r"(\d+) steps of ([0-9.eE+-]+), (\d+) particles at the end", done.stdout)
        figures.append(figure("whole_run.jet_seconds", wall, "s", m, case="examples/04_jet_in_crossflow/jet.toml",
                              method="jet.toml as shipped (projected field, plain, ε = 0.75 h)", threads=threads, steady_time=float(steady.group(1)) if steady else None,
                              steps=int(head.group(1)), dt=float(head.group(2)), particles=int(head.group(3))))
        runs.append((f"partrans {threads}", out))

    cases = []
    if quick:
        print("run_bench: whole_run: --quick, OpenFOAM skipped")
    elif not shutil.which("scalarTransportFoam"):
        print("run_bench: whole_run: scalarTransportFoam not on PATH (Debian's openfoam), OpenFOAM skipped")
    else:
        cases = openfoam_jet_cases(build)
        if cases:
            print("run_bench: whole_run: OpenFOAM cases found: " +
                  ", ".join(f"{c['work'].relative_to(build)} ({c['cells_per_d'] or '?'} cells across the exit)"
                            for c in cases))
        else:
            print(f"run_bench: whole_run: no OpenFOAM case under {build / 'examples' / '04_jet_in_crossflow'}; "
                  f"make them with {JET_MAKE_CASES}")
    env = dict(os.environ, WM_PROJECT_DIR=os.environ.get("WM_PROJECT_DIR", "/usr/share/openfoam"))
    openfoam = []
    for i, c in enumerate(cases):
        work = tmp / f"openfoam_tracer_{i}"
        for part in ("0", "constant", "system"):
            shutil.copytree(c["case"] / part, work / part)
        start = time.monotonic()
        done = subprocess.run(["scalarTransportFoam"], cwd=work, capture_output=True, text=True, env=env)
        wall = time.monotonic() - start
        cells = re.search(r"^\s*cells:\s*(\d+)", subprocess.run(["checkMesh"], cwd=work, capture_output=True, text=True,
                                                              env=env).stdout, re.M)
        if done.returncode != 0:
            print(f"run_bench: whole_run: scalarTransportFoam failed in a copy of {c['case']}", file=sys.stderr)
            continue
        iterations = len(re.findall(r"^Time = ", done.stdout, re.M))
        info = c["info"]
        figures.append(figure("whole_run.openfoam_scalar_transport_seconds", wall, "s", m,
                              solver="scalarTransportFoam (steady, frozen flux)", diffusivity=0.01, threads=1,
                              cells=int(cells.group(1)) if cells else None, cells_per_d=c["cells_per_d"],
                              reference_mesh=c["reference"], iterations=iterations,
                              case=str(c["case"].relative_to(build)),
                              simple_foam_iterations=info.get("simpleFoam_iterations"),
                              simple_foam_converged=info.get("simpleFoam_converged"),
                              simple_foam_seconds=info.get("simpleFoam_seconds")))
        openfoam.append((f"openfoam {i}", c["sampled"], figures[-1]))

    errors = jet_plane_errors(runs, [(label, path) for label, path, _ in openfoam], tmp)
    for f, (label, _) in zip((f for f in figures if f["name"] == "whole_run.jet_seconds"), runs):
        f["parameters"].update({name: errors.get(label, {}).get(name) for name in JET_ERRORS},
                               plane_errors=errors.get(label))
    for label, _, f in openfoam:
        f["parameters"].update({name: errors.get(label, {}).get(name) for name in JET_ERRORS},
                               plane_errors=errors.get(label))

    # partrans' time over OpenFOAM's at matched error.
    of_figs = sorted((f for _, _, f in openfoam if f["parameters"].get("cells")), key=lambda f: f["parameters"]["cells"])
    for f in [f for f in figures if f["name"] == "whole_run.jet_seconds"]:
        for measure in JET_ERRORS:
            e = f["parameters"].get(measure)
            usable = [g for g in of_figs if g["parameters"].get(measure) is not None]
            matched = [g for g in usable if g["parameters"][measure] <= e] if e is not None else []
            if not matched:
                continue
            g = matched[0]
            coarser = [h for h in usable if h["parameters"]["cells"] < g["parameters"]["cells"]]
            gp = g["parameters"]
            figures.append(figure(
                "whole_run.partrans_over_openfoam_at_matched_error", f["value"] / g["value"], "x", m,
                threads=f["parameters"]["threads"], error_measure=measure, partrans_error=e,
                partrans_seconds=f["value"], openfoam_seconds=g["value"], openfoam_cells=gp["cells"],
                openfoam_cells_per_d=gp["cells_per_d"], openfoam_error=gp[measure],
                openfoam_reference_mesh=gp["reference_mesh"],
                # bracketed: a coarser mesh was run and its error is above partrans', and the mesh
                # matched is not the reference itself (whose error is 0 by definition). Else a
                # mesh between those run might match at less cost, and the ratio is a lower bound.
                bracketed=bool(coarser) and not gp["reference_mesh"],
                next_coarser_cells_per_d=coarser[-1]["parameters"]["cells_per_d"] if coarser else None,
                next_coarser_error=coarser[-1]["parameters"][measure] if coarser else None))
    return figures


def peer_env(threads):
    env = dict(os.environ, OMP_NUM_THREADS=str(threads), OPENBLAS_NUM_THREADS=str(threads))
    return env


def scipy_figures(check_exe, listed, quick, m, tmp):
    """The agreement check, then the timing on each (per_axis, grid) of the gridded Rk4 benchmarks."""
    figures = []
    ref = tmp / "advect.txt"
    check = dict(per_axis=10, grid=16, steps=10, dt=0.05)
    subprocess.run([str(check_exe), "advect", str(check["per_axis"]), str(check["grid"]), str(check["steps"]),
                    str(check["dt"]), str(ref)], check=True)
    status, r = run_json([PYTHON, PEERS / "scipy_advection.py", "check", "--reference", ref, "--per-axis",
                          check["per_axis"], "--grid", check["grid"], "--steps", check["steps"], "--dt", check["dt"]],
                         env=peer_env(1))
    if r is None:
        raise RuntimeError("scipy_advection.py check failed to run")
    figures.append(figure("advection.scipy.check_max_abs_diff", r["max_abs_diff"], "length", m, **check,
                          max_displacement=r["max_displacement"], tolerance=r["tolerance"], ok=r["ok"]))
    if not r["ok"]:
        print("run_bench: SciPy's positions differ from partrans's; not timing SciPy", file=sys.stderr)
        return figures, False
    sizes = sorted({(a["per_axis"], a["grid"]) for fam, a in map(parse_name, listed)
                    if fam.startswith("Rk4Grid") and "grid" in a and a.get("per_axis", 0) <= SCIPY_MAX_PER_AXIS})
    if quick:
        sizes = sizes[:1]
    for per_axis, grid in sizes:
        status, r = run_json([PYTHON, PEERS / "scipy_advection.py", "time", "--per-axis", per_axis, "--grid", grid,
                              "--steps", 1 if quick else 3, "--dt", 1e-3], env=peer_env(1))
        if status != 0 or r is None:
            raise RuntimeError("scipy_advection.py time failed")
        params = {"per_axis": per_axis, "grid": grid, "particles": r["particles"], "threads": r["threads"],
                  "steps": r["steps"], "OMP_NUM_THREADS": r["OMP_NUM_THREADS"], "numpy": r["numpy"],
                  "scipy": r["scipy"], "interpolator": "scipy.interpolate.RegularGridInterpolator (linear)",
                  "computes_divergence": False}
        figures.append(figure("advection.scipy.particle_steps_per_s", r["particle_steps_per_s"], "particle-steps/s",
                              m, **params))
        figures.append(figure("advection.scipy.s_per_step", r["s_per_step"], "s", m, **params))
    return figures, True


# The headline comparison timed round by round: partrans's step, then SciPy's, again and again,
# so that a slow spell of the machine (minutes long on a shared VM) falls on both programs.
INTERLEAVED = dict(per_axis=100, grid=128, precision=64, rounds=5)


def interleaved_advection_figures(bench_exe, quick, m):
    """advection.interleaved.*: partrans's gridded RK4 step (lattice order, float64, 1 and 2
    threads) and SciPy's step on the same particles and grid, alternated for a few rounds; the
    ratio of their medians, and each round's own ratios."""
    c = INTERLEAVED
    rounds = 1 if quick else c["rounds"]
    regex = rf"^Rk4GridTrilinear/per_axis:{c['per_axis']}/threads:[12]/grid:{c['grid']}/precision:{c['precision']}/real_time$"
    partrans, scipy_s = {}, []
    for r in range(rounds):
        with tempfile.NamedTemporaryFile(suffix=".json") as out:
            subprocess.run([str(bench_exe), f"--benchmark_filter={regex}", f"--benchmark_out={out.name}",
                            "--benchmark_out_format=json", f"--benchmark_min_time={0.01 if quick else 0.5}"],
                           check=True, stdout=subprocess.DEVNULL)
            entries, _ = read_benchmark_json(out.name)
        if len(entries) != 2:
            raise RuntimeError(f"interleaved advection: {len(entries)} partrans benchmarks matched {regex}, expected 2")
        for e in entries:
            partrans.setdefault(int(e["args"]["threads"]), []).append(e["s_per_iteration"])
        status, res = run_json([PYTHON, PEERS / "scipy_advection.py", "time", "--per-axis", c["per_axis"], "--grid",
                                c["grid"], "--steps", 1 if quick else 3, "--dt", 1e-3], env=peer_env(1))
        if status != 0 or res is None:
            raise RuntimeError("scipy_advection.py time failed")
        scipy_s.append(res["s_per_step"])
        print(f"run_bench: interleaved round {r + 1}: SciPy {res['s_per_step']:.3g} s, partrans "
              + ", ".join(f"{t} thread(s) {partrans[t][-1] * 1e3:.3g} ms" for t in sorted(partrans)), flush=True)
    figures = []
    particles = res["particles"]
    base = dict(family="Rk4GridTrilinear", per_axis=c["per_axis"], grid=c["grid"], precision=c["precision"],
                particles=particles, rounds=rounds)
    figures.append(figure("advection.interleaved.scipy_s_per_step", statistics.median(scipy_s), "s", m, **base,
                          threads=1, all_rounds=scipy_s))
    for threads, times in sorted(partrans.items()):
        per_round = [s / t for s, t in zip(scipy_s, times)]
        figures.append(figure("advection.interleaved.s_per_step", statistics.median(times), "s", m, **base,
                              threads=threads, all_rounds=times))
        figures.append(figure("advection.interleaved.partrans_over_scipy",
                              statistics.median(scipy_s) / statistics.median(times), "speed ratio (partrans / SciPy)",
                              m, **base, threads=threads, lowest_round=min(per_round), highest_round=max(per_round),
                              all_rounds=per_round))
    return figures


def pysph_figures(check_exe, quick, m, tmp):
    figures, all_ok = [], True
    combos = [(k, meth) for k in ("m4", "wendland_c2") for meth in ("plain", "rsf")]
    agreed = []
    for kernel, method in combos:
        ref = tmp / f"reconstruct_{kernel}_{method}.txt"
        subprocess.run([str(check_exe), "reconstruct", "20", "16", kernel, method, str(ref)], check=True)
        status, r = run_json([PYTHON, PEERS / "pysph_interpolate.py", "check", "--reference", ref, "--per-axis", 20,
                              "--nodes", 16, "--kernel", kernel, "--method", method], env=peer_env(1))
        if r is None:
            raise RuntimeError("pysph_interpolate.py check failed to run (is python3-pysph installed?)")
        figures.append(figure("reconstruction.pysph.check_max_rel_diff", r["max_rel_diff"], "relative", m,
                              kernel=kernel, method=method, pysph_method=r["pysph_method"], per_axis=20,
                              nodes_per_axis=16, tolerance=r["tolerance"], ok=r["ok"]))
        if r["ok"]:
            agreed.append((kernel, method))
        else:
            all_ok = False
            print(f"run_bench: PySPH disagrees with partrans ({kernel}, {method}); not timing it", file=sys.stderr)
    # Timed: every agreeing kernel and method on one thread, and plain M4 on two as well.
    runs = [(k, meth, 1) for k, meth in agreed] + [(k, meth, 2) for k, meth in agreed if (k, meth) == ("m4", "plain")]
    nodes, reps = (32, 1) if quick else (128, 2)
    for kernel, method, threads in runs:
        status, r = run_json([PYTHON, PEERS / "pysph_interpolate.py", "time", "--per-axis", 100, "--nodes", nodes,
                              "--kernel", kernel, "--method", method, "--threads", threads, "--reps", reps],
                             env=peer_env(threads))
        if status != 0 or r is None:
            raise RuntimeError("pysph_interpolate.py time failed")
        figures.append(figure("reconstruction.pysph.s_per_reconstruction", r["s_per_reconstruction"], "s", m,
                              kernel=kernel, method=method, pysph_method=r["pysph_method"], particles=r["particles"],
                              nodes=r["nodes"], threads=threads, reps=reps, pysph=r["pysph"],
                              openmp=threads > 1))
    return figures, all_ok


# ---------------------------------------------------------------------------------------------
# Tables for docs/performance.md, from results.json alone.

SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def sci(x, digits=3):
    if x is None:
        return "–"
    if x == 0:
        return "0"
    exponent = int(f"{x:e}".split("e")[1])
    if -2 <= exponent < 4:
        return f"{x:.{max(digits - 1 - exponent, 0)}f}"
    return f"{x / 10**exponent:.{digits - 1}f} × 10{str(exponent).translate(SUPERSCRIPT)}"


def seconds(x):
    for unit, scale in (("s", 1), ("ms", 1e-3), ("µs", 1e-6)):
        if x >= scale:
            return f"{x / scale:.3g} {unit}"
    return f"{x * 1e9:.3g} ns"


def gib(x):
    return f"{x / 2**30:.2f} GiB" if x >= 2**30 else f"{x / 2**20:.0f} MiB"


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def whole_run_table(find):
    """The jet in crossflow: partrans' whole run and OpenFOAM's scalarTransportFoam on each mesh
    found, with their plane errors against the reference tracer and the time ratio at matched error."""
    def err(p, measure):
        v = p.get(measure)
        return "–" if v is None else f"{v:.3f}"

    def mesh(rp):
        return (f"{rp['openfoam_cells_per_d']} cells/D" if rp.get("openfoam_cells_per_d")
                else f"{rp['openfoam_cells']:,} cells".replace(",", " "))

    def measure_name(measure):
        return "cross planes" if measure == "cross_planes_mean" else "y = 0"

    rows = []
    ratios = find("whole_run.partrans_over_openfoam_at_matched_error")
    for f in sorted(find("whole_run.jet_seconds"), key=lambda f: f["parameters"]["threads"]):
        p = f["parameters"]
        steady = f"steady at t = {p['steady_time']:g}" if p["steady_time"] else "not steady"
        matched = []
        for r in (r for r in ratios if r["parameters"]["threads"] == p["threads"]):
            rp = r["parameters"]
            bound = "" if rp["bracketed"] else "≥ "
            matched.append(f"{bound}{r['value']:.2g}× ({measure_name(rp['error_measure'])}: OpenFOAM {mesh(rp)})")
        rows.append([f"partrans, {p['method']} ({p['steps']} steps of {p['dt']:g}, {steady})", p["threads"],
                     f"{p['particles']:,} particles".replace(",", " "), err(p, "cross_planes_mean"),
                     err(p, "symmetry_plane"), f"{f['value']:.1f} s", "; ".join(matched) or "–"])
    simple = []
    for f in sorted(find("whole_run.openfoam_scalar_transport_seconds"), key=lambda f: f["parameters"].get("cells") or 0):
        p = f["parameters"]
        cells = f"{p['cells']:,} cells".replace(",", " ") if p.get("cells") else "–"
        across = f", {p['cells_per_d']} cells across the exit" if p.get("cells_per_d") else ""
        reference = p.get("reference_mesh")
        matches = sorted({measure_name(r["parameters"]["error_measure"]) for r in ratios
                          if r["parameters"]["openfoam_cells"] == p.get("cells")})
        note = ("reference (errors 0 by definition)" if reference else "") + \
               ("; " if reference and matches else "") + \
               (f"matched to partrans ({', '.join(matches)})" if matches else "")
        rows.append([f"OpenFOAM {p['solver']}{across}", p["threads"], cells, err(p, "cross_planes_mean"),
                     err(p, "symmetry_plane"), f"{f['value']:.1f} s", note or "–"])
        if p.get("simple_foam_iterations") is not None:
            took = f"{p['simple_foam_seconds']:.0f} s, " if p.get("simple_foam_seconds") is not None else ""
            simple.append(f"{p['cells_per_d']} cells/D: {took}{p['simple_foam_iterations']} iterations" +
                          ("" if p.get("simple_foam_converged") else " (not converged)"))
    if not rows:
        return "_Not measured._"
    text = table(["run", "threads", "particles or cells", "error, mean of x/D = 2…10", "error, y = 0", "wall time",
                  "partrans time over OpenFOAM's at matched error"], rows)
    reference = [f["parameters"]["cells_per_d"] for f in find("whole_run.openfoam_scalar_transport_seconds")
                 if f["parameters"].get("reference_mesh")]
    mesh_text = f"the {reference[0]}-cell mesh" if reference else "the reference mesh"
    text += ("\n\nErrors: relative L2 `‖c − c_ref‖ / ‖c_ref‖` against OpenFOAM's tracer on " + mesh_text +
             " (`data/jet_openfoam.vti`, `c_D0.01`; its own estimated error in docs/jet-in-crossflow.md) at partrans' "
             "output nodes (spacing 1/3), mean over the cross planes x/D = 2, 4, 6, 8, 10 and in the symmetry plane. "
             "Matched error: the coarsest OpenFOAM mesh whose error is at most partrans' (≥: no coarser mesh was run, "
             "or the mesh matched is the reference itself, so a mesh between those run might match at less cost and "
             "the ratio is a lower bound). OpenFOAM's time is scalarTransportFoam alone, on the frozen flux of the "
             "mesh's own simpleFoam flow")
    text += (f" (simpleFoam, timed by run_openfoam.sh: {'; '.join(simple)})." if simple else ".")
    return text


def render_tables(results):
    """The tables of docs/performance.md, one per <!-- bench:NAME --> marker there. The machine's bounds
    (stream.*, peak.*, lines.*), the random walk alone (diffusion.*) and the interleaved advection rounds
    stay in results.json only; the summary table shows the interleaved medians."""
    def find(name, **match):
        return [f for f in results if f["name"] == name and all(f["parameters"].get(k) == v for k, v in match.items())]

    def one(name, **match):
        found = find(name, **match)
        return found[0]["value"] if found else None

    tables = {}
    m = results[0]["machine"] if results else {}
    mem_gib = f"{m['memory_bytes'] / 2**30:.0f} GiB" if m.get("memory_bytes") else "unknown memory"
    cores = f"{m.get('cores') or m.get('logical_cpus')} cores ({m.get('logical_cpus')} logical CPUs)"
    def load(key):
        return ", ".join(str(x) for x in m.get(key, [])) or "?"

    mhz = f" at {m['mhz_per_cpu']} MHz" if m.get("mhz_per_cpu") else ""
    tables["machine"] = (f"Measured {m.get('date', '?')} on {m.get('cpu_model', '?')}{mhz}, {cores}, {mem_gib}, "
                         f"{m.get('os', '?')}, {m.get('compiler', '?')} ({m.get('build_type', '?')}, "
                         f"`{m.get('cxx_flags', '')}`), Python {m.get('python', '?')}; load average (1, 5, 15 min) "
                         f"{load('load_average_at_start')} at the start, {load('load_average_at_end')} at the end.")

    rows = []
    for f in sorted(find("advection.particle_steps_per_s"),
                    key=lambda f: (f["parameters"]["family"], f["parameters"]["particles"],
                                   f["parameters"].get("grid", 0), f["parameters"].get("precision", 64),
                                   f["parameters"]["threads"])):
        p = f["parameters"]
        key = {"benchmark": p["benchmark"]}
        ratio = one("advection.partrans_over_scipy", **key)
        share = one("advection.stream_fraction", **key)
        arithmetic = one("advection.peak_fraction", **key)
        rows.append([p["family"], sci(p["particles"], 2), f"{p['grid']}³" if "grid" in p else "–",
                     f"float{p['precision']}" if "precision" in p else "–", p["threads"],
                     seconds(one("advection.s_per_step", **key)), sci(f["value"]),
                     f"{ratio:.1f}×" if ratio else "–",
                     f"{p['particle_bytes_per_particle_step']:.0f} + {p['field_bytes_per_particle_step']:.3g}",
                     f"{100 * share:.2g} %" if share else "–",
                     f"{100 * arithmetic:.2g} %" if arithmetic else "–"])
    for f in find("advection.scipy.particle_steps_per_s"):
        p = f["parameters"]
        rows.append(["SciPy RegularGridInterpolator (velocity only)", sci(p["particles"], 2), f"{p['grid']}³",
                     "float64", p["threads"], seconds(one("advection.scipy.s_per_step", grid=p["grid"], per_axis=p["per_axis"])),
                     sci(f["value"]), "1×", "–", "–", "–"])
    check = find("advection.scipy.check_max_abs_diff")
    tables["advection"] = table(
        ["benchmark", "particles", "grid", "field values", "threads", "time per step", "particle-steps per second",
         "speed over SciPy", "bytes per particle-step (particles + field)", "share of STREAM",
         "share of arithmetic peak"], rows)
    if check:
        c = check[0]
        tables["advection"] += (f"\n\nSciPy against partrans: largest position difference "
                                f"{c['value']:.1e} after {c['parameters']['steps']} steps of {c['parameters']['dt']} "
                                f"({c['parameters']['per_axis']}³ particles, {c['parameters']['grid']}³ grid; "
                                f"largest displacement {c['parameters']['max_displacement']:.2f}).")

    rows = []
    for f in sorted(find("reconstruction.s_per_reconstruction"),
                    key=lambda f: (f["parameters"]["particles"], f["parameters"]["method"], f["parameters"]["kernel"],
                                   f["parameters"]["threads"])):
        p = f["parameters"]
        key = {"benchmark": p["benchmark"]}
        peer = find("reconstruction.partrans_over_pysph", **key)
        arithmetic = one("reconstruction.peak_fraction", **key)
        rows.append([p["method"], p["kernel"], sci(p["particles"], 2), f"{round(p['nodes'] ** (1 / 3))}³", p["threads"],
                     seconds(f["value"]), sci(one("reconstruction.kernel_evals_per_s", **key)),
                     seconds(peer[0]["parameters"]["pysph_s_per_reconstruction"]) if peer else "–",
                     f"{peer[0]['value']:.1f}×" if peer else "–",
                     f"{100 * arithmetic:.2g} %" if arithmetic else "–"])
    tables["reconstruction"] = table(
        ["method", "kernel", "particles", "nodes", "threads", "time per reconstruction",
         "kernel evaluations per second", "PySPH time", "speed over PySPH", "share of arithmetic peak"], rows)
    checks = find("reconstruction.pysph.check_max_rel_diff")
    if checks:
        worst = max(checks, key=lambda f: f["value"])
        tables["reconstruction"] += (
            f"\n\nPySPH against partrans before timing ({checks[0]['parameters']['per_axis']}³ particles, "
            f"{checks[0]['parameters']['nodes_per_axis']}³ nodes, both kernels, both methods): largest difference "
            f"{worst['value']:.1e} of the largest value.")

    store = find("memory.store_bytes_per_particle")
    if store:
        p = store[0]["parameters"]
        rows = [[a["name"], f"{a['bytes_per_particle']:.0f}"] for a in p["arrays"]]
        rows.append(["**particle store**", f"**{store[0]['value']:.0f}**"])
        peak = one("memory.peak_rss_bytes")
        phases = ", ".join(f"{k} {gib(v)}" for k, v in p["peak_rss_after"].items())
        tables["memory"] = (table(["array", "bytes per particle"], rows) +
                            f"\n\nPeak resident memory of a run with {sci(p['particles'], 3)} particles, "
                            f"{p['rk4_steps']} RK4 steps in a {p['field_nodes_per_axis']}³ gridded field and one "
                            f"reconstruction onto {p['output_nodes_per_axis']}³ nodes: {gib(peak)}, "
                            f"{one('memory.peak_rss_bytes_per_particle'):.0f} bytes per particle "
                            f"(peak after each phase: {phases}).")
    else:
        tables["memory"] = "_Not measured._"

    tables["whole_run"] = whole_run_table(find)
    tables["summary"] = summary_table(find, one)
    return tables


def summary_table(find, one):
    """partrans against what a user would run instead, one row per comparison and thread count,
    from the figures of the tables below it and of the interleaved advection rounds."""
    def span(values, fmt):
        """lo–hi with the unit once ("529–616 ms"), or one value when they print the same."""
        lo, hi = fmt(min(values)), fmt(max(values))
        if lo == hi:
            return lo
        (a, unit_a), (b, unit_b) = (re.match(r"([0-9.]+)(.*)", x).groups() for x in (lo, hi))
        return f"{a}–{b}{unit_a}" if unit_a == unit_b else f"{lo}–{hi}"

    rows = []
    for f in sorted(find("advection.interleaved.partrans_over_scipy"), key=lambda f: f["parameters"]["threads"]):
        p = f["parameters"]
        rows.append(["RK4 step with `ln V`, trilinear, against a NumPy/SciPy script (`RegularGridInterpolator`, "
                     "velocity only)", f"{sci(p['particles'], 2)} particles, {p['grid']}³ float{p['precision']} field",
                     p["threads"], seconds(one("advection.interleaved.s_per_step", threads=p["threads"])),
                     seconds(one("advection.interleaved.scipy_s_per_step")) + " (1 thread)", f"{f['value']:.1f}×"])
    pysph = find("reconstruction.partrans_over_pysph")
    for threads in sorted({f["parameters"]["threads"] for f in pysph}):
        fs = [f for f in pysph if f["parameters"]["threads"] == threads]
        kinds = ", ".join(sorted({f"{f['parameters']['method']} {f['parameters']['kernel']}" for f in fs}))
        p = fs[0]["parameters"]
        mine = [one("reconstruction.s_per_reconstruction", benchmark=f["parameters"]["benchmark"]) for f in fs]
        rows.append([f"Reconstruction onto a grid against PySPH's `Interpolator` ({kinds})",
                     f"{sci(p['particles'], 2)} particles, {round(p['nodes'] ** (1 / 3))}³ nodes", threads,
                     span(mine, seconds), span([f["parameters"]["pysph_s_per_reconstruction"] for f in fs], seconds),
                     span([f["value"] for f in fs], lambda v: f"{v:.1f}×")])
    for f in sorted(find("whole_run.partrans_over_openfoam_at_matched_error", error_measure="cross_planes_mean"),
                    key=lambda f: f["parameters"]["threads"]):
        p = f["parameters"]
        bound = "" if p["bracketed"] else "≥ "
        run = find("whole_run.jet_seconds", threads=p["threads"])
        particles = f"{run[0]['parameters']['particles']:,} particles".replace(",", " ") if run else "partrans"
        cells = f"{p['openfoam_cells']:,}".replace(",", " ")
        rows.append(["The jet in crossflow to steady state against OpenFOAM's `scalarTransportFoam` at the mesh "
                     "whose cross-plane error matches",
                     f"{particles}; OpenFOAM {p['openfoam_cells_per_d']} cells across the exit ({cells} cells)",
                     p["threads"], seconds(p["partrans_seconds"]), seconds(p["openfoam_seconds"]) + " (1 thread)",
                     f"{bound}{1 / f['value']:.2f}× " + (f"(OpenFOAM {f['value']:.1f}× faster)" if f["value"] > 1
                                                         else f"(partrans {1 / f['value']:.1f}× faster)")])
    if not rows:
        return "_Not measured._"
    return table(["comparison", "problem", "threads", "partrans", "the other", "speed over the other"], rows)


def update_docs(results, path):
    text = path.read_text()
    for name, body in render_tables(results).items():
        pattern = re.compile(rf"(<!-- bench:{name} -->\n).*?(\n<!-- /bench:{name} -->)", re.S)
        if not pattern.search(text):
            raise RuntimeError(f"{path}: no <!-- bench:{name} --> ... <!-- /bench:{name} --> markers")
        text = pattern.sub(lambda mt: mt.group(1) + body + mt.group(2), text)
    path.write_text(text)
    print(f"run_bench: tables in {path.relative_to(ROOT)} regenerated from results.json")


# ---------------------------------------------------------------------------------------------

def summary(results):
    print("\nrun_bench: summary")
    for f in results:
        p = f["parameters"]
        shown = {k: p[k] for k in ("family", "method", "kernel", "particles", "nodes", "grid", "threads") if k in p}
        value = f["value"]
        text = f"{value:.4g}" if isinstance(value, float) else str(value)
        print(f"  {f['name']:<45} {text:>12} {f['unit']:<36} {shown}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small sizes, to check the pipeline; docs untouched")
    parser.add_argument("--no-docs", action="store_true", help="do not regenerate docs/performance.md")
    parser.add_argument("--docs-only", action="store_true", help="only regenerate the docs from results.json")
    parser.add_argument("--filter", help="regular expression over benchmark names; the memory run and the peers "
                                         "are named memory, scipy and pysph (implies --no-docs)")
    parser.add_argument("--build-dir", default=str(ROOT / "build"))
    args = parser.parse_args()

    build = Path(args.build_dir).resolve()
    out_dir = build / "bench"
    partial = args.quick or bool(args.filter)
    results_path = out_dir / ("results-partial.json" if partial and not args.docs_only else "results.json")
    if args.docs_only:
        results = json.loads(results_path.read_text())
        if any(f["parameters"].get("quick") or f["parameters"].get("filter") for f in results):
            sys.exit("run_bench: results.json is from a --quick or --filter run; not putting it into the docs")
        update_docs(results, DOCS)
        return

    bindir = build / "bin"
    exes = {n: bindir / n for n in ("partrans_bench", "partrans_memory", "partrans_bench_check")}
    for name, exe in exes.items():
        if not exe.exists():
            sys.exit(f"run_bench: {exe} not found; build first (make build)")
    raw_dir = out_dir / "raw"
    raw_dir.mkdir(parents=True, exist_ok=True)
    wanted = re.compile(args.filter) if args.filter else None

    def selected(name):
        return wanted is None or wanted.search(name) is not None

    started = datetime.datetime.now()
    m = machine(build)
    listed = list_benchmarks(exes["partrans_bench"])
    names = [n for n in select_benchmarks(listed, args.quick) if selected(n)]
    results, checks_ok = [], True
    entries, context = run_partrans_bench(exes["partrans_bench"], names, args.quick, raw_dir) if names else ([], {})
    m.update(mhz_per_cpu=context.get("mhz_per_cpu"), benchmark_library_build_type=context.get("library_build_type"))
    results += bench_figures(entries, m)
    if selected("memory"):
        results += memory_figures(exes["partrans_memory"], args.quick, m)
    with tempfile.TemporaryDirectory() as tmp:
        if selected("scipy"):
            figs, ok = scipy_figures(exes["partrans_bench_check"], listed, args.quick, m, Path(tmp))
            results += figs
            checks_ok &= ok
            if ok:
                results += interleaved_advection_figures(exes["partrans_bench"], args.quick, m)
        if selected("pysph"):
            figs, ok = pysph_figures(exes["partrans_bench_check"], args.quick, m, Path(tmp))
            results += figs
            checks_ok &= ok
        if selected("whole_run"):
            results += whole_run_figures(bindir, build, args.quick, m, Path(tmp))
    results += derived_figures(results, m)
    m["load_average_at_end"] = [round(x, 2) for x in os.getloadavg()]
    for f in results:
        f["parameters"].update(quick=args.quick, filter=args.filter)
    results_path.write_text(json.dumps(results, indent=1) + "\n")
    summary(results)
    minutes = (datetime.datetime.now() - started).total_seconds() / 60
    print(f"run_bench: {len(results)} figures in {results_path} ({minutes:.1f} min)")

    if args.quick or args.no_docs or args.filter:
        print("run_bench: docs/performance.md left as it is" +
              (" (--quick)" if args.quick else " (--filter)" if args.filter else ""))
    else:
        update_docs(json.loads(results_path.read_text()), DOCS)
    if not checks_ok:
        sys.exit("run_bench: a peer disagreed with partrans (see above); its timings are missing")


if __name__ == "__main__":
    main()
