"""Peer benchmark: MPS-Basic (github MPS-Basic/MPS-Basic, C++/Eigen, implicit MPS) and runout's MPS solver
on MPS-Basic's stock 2-D dam break, interleaved.

The set-up is MPS-Basic's own (``generator/generate_dambreak.cpp``, ``input/dambreak/settings.yml``): a
water column 0.25 m x 0.5 m at the left wall of a tank 1.0 m long with walls 0.6 m high, spacing
``l0 = 0.025 m / k`` (stock k = 1), time step ``dt = 1e-3 s / k`` (the stock dt, scaled with l0 to keep
the Courant number), kinematic viscosity 1e-6 m^2/s. :func:`dam_break_particles` rebuilds the
generator's particles (2 wall and 2 dummy layers; at k = 1 the ``.prof`` equals the stock
``input.prof``) and :func:`write_settings` the stock settings with l0, dt, the end time and no output
but the initial file. runout runs its ``dam_break`` scene on the same geometry (same l0, dt_max = dt;
its own wall layers, radii 2.1/3.1 l0, pressure tolerance 1e-8; MPS-Basic solves its PPE by BiCGSTAB
to Eigen's default tolerance). Both run the same number of steps from rest; the figure is the time
loop's wall time per step (MPS-Basic's own ``ave`` s/step times its steps; runout's loop around
``Simulation.step``) and the CPU time (MPS-Basic: the whole process from ``wait4``).

The binary comes from ``--mpsbasic PATH`` or the environment variable ``RUNOUT_MPSBASIC`` (the product
holds no machine paths); how to build it: benchmarks/README.md. The 3-D rows run the same tank
:data:`DEPTH_3D` deep with the column across the whole depth (MPS-Basic with ``dim: 3``, its walls
closing the two sides as the others; runout with ``case.dimension = 3``). Peer interface (issue 15):
:data:`NAME`, :func:`available`, :func:`side_by_side`, :func:`own_figures`.
"""

from __future__ import annotations

import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

NAME = "mpsbasic"
#: environment variable naming the MPS-Basic executable
ENV = "RUNOUT_MPSBASIC"
#: MPS-Basic's stock spacing (m) and time step (s)
L0_STOCK = 0.025
DT_STOCK = 1e-3
#: refinements k (l0 = L0_STOCK / k) and steps per run: full and quick
SIZES = {2: 100, 4: 50, 8: 20, 16: 8}
QUICK_SIZES = {1: 100, 2: 50}
#: the 3-D dam break: tank depth (m) across the flow, the column filling it; refinements and steps
DEPTH_3D = 0.25
SIZES_3D = {1: 10, 2: 4}
QUICK_SIZES_3D = {1: 4}
THREADS = (1, 2)
REPEATS = 3
#: particle types of MPS-Basic's ``.prof`` (``ParticleType``)
FLUID, WALL, DUMMY = 1, 2, 3

#: one step line of MPS-Basic's stdout (``Simulation::timeStepReport``)
STEP_LINE = re.compile(r"^(\d+): dt=\S+\s+t=([0-9.eE+-]+)s.*ave=([0-9.eE+-]+)s/step\s+last=([0-9.eE+-]+)s/step")


def binary(options) -> str | None:
    return getattr(options, "mpsbasic", None) or os.environ.get(ENV) or None


def available(options) -> str | None:
    """None when the MPS-Basic binary is given and executable, else why not (one line)."""
    path = binary(options)
    if path is None:
        return (f"not installed: give --mpsbasic PATH or set {ENV} to the MPS-Basic executable "
                "(build steps: benchmarks/README.md)")
    if not (os.path.isfile(path) and os.access(path, os.X_OK)):
        return f"not installed: {path!r} (from --mpsbasic or {ENV}) is not an executable file"
    return None


def dam_break_particles(l0: float, depth: float | None = None) -> list[tuple]:
    """``(type, x, y)`` (2-D) or ``(type, x, y, z)`` (3-D: ``depth`` across the tank) of MPS-Basic's dam
    break at spacing ``l0``, in its generator's order.

    Lattice points ``(i l0, j l0[, m l0])`` for ``i, j, m`` from 4 cells outside the tank: dummy walls
    within 4 l0 of the tank (up to y = 0.6), walls within 2 l0 (and the top 2 l0 of the outer columns),
    nothing in the tank [0, 1] x [0, 0.6] (x [0, depth]) except the fluid column [0, 0.25] x [0, 0.5]
    (x [0, depth]); bounds widened by 0.01 l0. The 3-D walls close the two sides across the tank the
    same way (MPS-Basic's generator is 2-D only; this extends it along z).
    """
    eps = 0.01 * l0
    dims = 2 if depth is None else 3

    def inside(p, lo, hi):
        return all(lo[a] - eps < p[a] < hi[a] + eps for a in range(dims))

    far = 0.0 if depth is None else depth
    out = []
    for ix in range(round(0.0 / l0) - 4, round(1.0 / l0) + 4 + 1):
        for iy in range(round(0.0 / l0) - 4, round(0.6 / l0) + 4 + 1):
            for iz in ([0] if depth is None else range(-4, round(depth / l0) + 4 + 1)):
                p = (ix * l0, iy * l0, iz * l0)
                kind = 0
                if inside(p, (-4 * l0, -4 * l0, -4 * l0), (1 + 4 * l0, 0.6, far + 4 * l0)):
                    kind = DUMMY
                if inside(p, (-2 * l0, -2 * l0, -2 * l0), (1 + 2 * l0, 0.6, far + 2 * l0)):
                    kind = WALL
                if inside(p, (-4 * l0, 0.6 - 2 * l0, -4 * l0), (1 + 4 * l0, 0.6, far + 4 * l0)):
                    kind = WALL
                if inside(p, (0.0, 0.0, 0.0), (1.0, 0.6, far)):
                    kind = 0
                if inside(p, (0.0, 0.0, 0.0), (0.25, 0.5, far)):
                    kind = FLUID
                if kind:
                    out.append((kind, *p[:dims]))
    return out


def write_prof(path: Path, l0: float, depth: float | None = None) -> dict:
    """Write the ``.prof`` particle file of the dam break (3-D with ``depth``); return the counts by type."""
    parts = dam_break_particles(l0, depth)
    lines = ["0", str(len(parts))] + [f"{p[0]} {p[1]:g} {p[2]:g} {p[3] if len(p) > 3 else 0:g} 0 0 0" for p in parts]
    Path(path).write_text("\n".join(lines) + "\n")
    counts = {"fluid": 0, "wall": 0, "dummy": 0}
    for p in parts:
        counts[{FLUID: "fluid", WALL: "wall", DUMMY: "dummy"}[p[0]]] += 1
    counts["total"] = len(parts)
    return counts


def write_settings(path: Path, l0: float, dt: float, steps: int, prof: str = "input.prof",
                   depth: float | None = None) -> None:
    """MPS-Basic's stock ``settings.yml`` with ``l0``, ``dt``, an end time of ``steps`` steps, output off
    (3-D with ``depth``: ``dim: 3`` and the domain widened across the tank)."""
    end = (steps - 0.5) * dt  # the code steps while t < endTime, t accumulated in floating point
    dim, z_lo, z_hi = (2, 0.0, 0.0) if depth is None else (3, -0.1, depth + 0.1)
    Path(path).write_text(f"""dim: {dim}
particleDistance: {l0!r}
dt: {dt!r}
endTime: {end!r}
outputPeriod: 1000.0
cflCondition: 0.3
numPhysicalCores: 1
domainMin: [-0.1, -0.1, {z_lo!r}]
domainMax: [1.1, 2.0, {z_hi!r}]
defaultDensity: 1000.0
kinematicViscosity: 1.0e-06
xyz-input: true
gravity: [0.0, -9.8, 0.0]
gravity-norm: 9.8
gravity-angle: 0
surfaceDetection-numberDensity-threshold: 0.97
surfaceDetection-particleDistribution: true
surfaceDetection-particleDistribution-threshold: 1.0
pressureCalculationMethod: Implicit
compressibility: 0.45e-09
relaxationCoefficientForPressure: 0.2
soundSpeed: 17.1
collisionDistanceRatio: 0.5
coefficientOfRestitution: 0.2
radiusRatioForNumberDensity: 3.1
radiusRatioForGradient: 2.1
radiusRatioForLaplacian: 3.1
particlesPath: ./{prof}
outputVtkInBinary: true
""")


def parse_output(text: str) -> dict:
    """Steps, simulated time and time-loop seconds from MPS-Basic's stdout (its last step line).

    ``ave`` is the wall time since the start of the loop divided by the step count (ms resolution),
    so the loop time is ``ave * steps``.
    """
    last = None
    for line in text.splitlines():
        m = STEP_LINE.match(line.strip())
        if m:
            last = m
    if last is None:
        raise ValueError("no step line in the MPS-Basic output")
    steps = int(last.group(1))
    return {"steps": steps, "t_s": float(last.group(2)), "loop_wall_s": float(last.group(3)) * steps}


def run_peer(exe: str, k: int, steps: int, threads: int, work: Path, depth: float | None = None) -> dict:
    """One MPS-Basic run of the dam break at l0 = L0_STOCK / k (3-D with ``depth``); wall and CPU figures."""
    l0, dt = L0_STOCK / k, DT_STOCK / k
    case = work / (f"k{k}" if depth is None else f"k{k}-3d")
    shutil.rmtree(case / "out", ignore_errors=True)  # MPS-Basic refuses an output folder with a settings.yml
    (case / "out").mkdir(parents=True)
    counts = write_prof(case / "input.prof", l0, depth)
    write_settings(case / "settings.yml", l0, dt, steps, depth=depth)
    env = {**os.environ, "OMP_NUM_THREADS": str(threads)}
    with open(case / "stdout.txt", "w") as out, open(case / "stderr.txt", "w") as err:
        start = time.perf_counter()
        proc = subprocess.Popen([exe, "--setting", str(case / "settings.yml"), "--output", str(case / "out")],
                                stdout=out, stderr=err, env=env, cwd=case)
        _, status, usage = os.wait4(proc.pid, 0)
        proc.returncode = os.waitstatus_to_exitcode(status)
        wall = time.perf_counter() - start
    text = (case / "stdout.txt").read_text()
    if proc.returncode != 0:
        errors = (case / "stderr.txt").read_text()
        raise RuntimeError(f"MPS-Basic exited with {proc.returncode} at k = {k}: {(text + errors)[-300:]}")
    figures = parse_output(text)
    figures.update({"process_wall_s": wall, "cpu_s": usage.ru_utime + usage.ru_stime, "particles": counts})
    return figures


def _scene_values(k: int, depth: float | None = None) -> dict:
    l0, dt = L0_STOCK / k, DT_STOCK / k
    shape = {} if depth is None else {"case.dimension": 3, "case.tank_depth_m": depth}
    return {**shape, "output.figures": False, "output.frames": False, "output.snapshots": 0,
            "case.column_width_m": 0.25, "case.column_height_m": 0.5, "case.tank_length_m": 1.0,
            "case.tank_height_m": 0.6, "fluid.viscosity_pa_s": 1.0e-3, "numerics.l0_m": l0,
            "numerics.dt_max_s": dt, "numerics.t_end_s": 10.0}


def run_runout(k: int, steps: int, threads: int, extra: dict | None = None, depth: float | None = None) -> dict:
    """runout's MPS dam break on the same geometry (3-D with ``depth``): the time loop of ``steps`` steps
    from rest (``extra``: further scene values)."""
    # lazy: the solver (numba, scipy) loads only when a benchmark runs
    from runout.adapters.mps.build import build_simulation
    from runout.scene.load import load_scene

    start = time.perf_counter()
    scene = load_scene("dam_break").with_values({**_scene_values(k, depth), "numerics.threads": threads,
                                                 **(extra or {})})
    sim, _ = build_simulation(scene)
    setup = time.perf_counter() - start
    iterations = 0
    cpu, start = time.process_time(), time.perf_counter()
    for _ in range(steps):
        sim.step()
        iterations += sim.step_stats.get("pressure_iterations", 0)
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    return {"steps": steps, "loop_wall_s": wall, "cpu_s": cpu, "setup_s": setup, "particles": len(sim.particles),
            "fluid_particles": sim.n_fluid, "threads": sim.threads(),
            "pressure_share": sim.runner.seconds.get("pressure", 0.0) / sim.step_seconds,
            "amg_setup_share": getattr(getattr(sim.runner.get("pressure"), "solver", None), "setup_seconds", 0.0)
            / sim.step_seconds,
            "pressure_iterations": iterations / steps}


def startup_seconds() -> dict:
    """Start-up of a fresh process: interpreter start to the first step of the stock-size dam break.

    A subprocess imports the solver, builds the case (k = 1) and times its first step; start-up is the
    process's wall (and CPU) time less that step (compiled kernels come from numba's cache after the
    first run).
    """
    code = f"from {__name__} import {first_step.__name__}; print('STEP', {first_step.__name__}())"
    walls, cpus = [], []
    for _ in range(REPEATS):
        start = time.perf_counter()
        proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
        out = proc.stdout.read()
        _, status, usage = os.wait4(proc.pid, 0)
        proc.returncode = os.waitstatus_to_exitcode(status)
        total = time.perf_counter() - start
        if proc.returncode != 0:
            raise RuntimeError(f"the start-up probe exited with {proc.returncode}")
        step = float(out.split("STEP")[-1])
        walls.append(total - step)
        cpus.append(usage.ru_utime + usage.ru_stime - step)
    return {"startup_s": statistics.median(walls), "startup_cpu_s": statistics.median(cpus), "runs_s": walls}


def first_step() -> float:
    """Build the stock-size case and return the seconds of its first step (for :func:`startup_seconds`)."""
    # lazy: measured as part of the start-up
    from runout.adapters.mps.build import build_simulation
    from runout.scene.load import load_scene

    sim, _ = build_simulation(load_scene("dam_break").with_values(_scene_values(1)))
    start = time.perf_counter()
    sim.step()
    return time.perf_counter() - start


def _median(runs: list[dict], key: str) -> float:
    return statistics.median(r[key] for r in runs)


def _sizes(options) -> dict:
    return QUICK_SIZES if getattr(options, "quick", False) else SIZES


def _sizes_3d(options) -> dict:
    return QUICK_SIZES_3D if getattr(options, "quick", False) else SIZES_3D


def _load() -> float:
    return os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")


def _own_row(k: int, threads: int, runs: list[dict], peer: list[dict] | None, depth: float | None = None) -> dict:
    r = runs[0]
    ms = 1e3 * _median(runs, "loop_wall_s") / r["steps"]
    across = "" if depth is None else f", {depth:g} m deep"
    row = {"case": f"MPS dam break {'2' if depth is None else '3'}-D",
           "setup": f"l0 = {L0_STOCK / k:g} m{across}, {r['particles']} particles",
           "threads": threads, "unit": "ms/step (wall)", "runout": ms,
           "runout_cpu_ms_per_step": 1e3 * _median(runs, "cpu_s") / r["steps"],
           "pressure_share": _median(runs, "pressure_share"),
           "pressure_iterations": _median(runs, "pressure_iterations"),
           "amg_setup_share": _median(runs, "amg_setup_share"),
           "fluid_particles": r["fluid_particles"], "steps": r["steps"], "dt_s": DT_STOCK / k,
           "load": _median(runs, "load"), "peer": float("nan"), "ratio": float("nan")}
    note = (f"pressure {100 * row['pressure_share']:.0f} % of the step (AMG set-up "
            f"{100 * row['amg_setup_share']:.0f} %), {row['pressure_iterations']:.1f} iterations; runout cpu "
            f"{row['runout_cpu_ms_per_step']:.3g} ms/step")
    if peer:
        p = peer[0]
        row["peer"] = 1e3 * _median(peer, "loop_wall_s") / p["steps"]
        row["peer_cpu_s"] = _median(peer, "cpu_s")
        row["peer_particles"] = p["particles"]
        row["ratio"] = row["peer"] / ms
        note += (f"; MPS-Basic {p['particles']['total']} particles ({p['particles']['fluid']} fluid), "
                 f"process cpu {1e3 * row['peer_cpu_s'] / p['steps']:.3g} ms/step")
    row["note"] = note
    return row


def _measure(options, with_peer: bool) -> list[dict]:
    exe = binary(options) if with_peer else None
    sizes = _sizes(options)
    # loads the compiled kernels (numba cache; the AMG ones too) before any timing
    run_runout(1, 2, 1, {"numerics.solver": "amg"})
    rows = []
    with tempfile.TemporaryDirectory(prefix="runout-mpsbasic-") as tmp:
        cases = [(k, steps, None) for k, steps in sizes.items()]
        cases += [(k, steps, DEPTH_3D) for k, steps in _sizes_3d(options).items()]
        for k, steps, depth in cases:
            for threads in THREADS:
                ours, theirs = [], []
                for _ in range(REPEATS):  # interleaved: one of ours, one of theirs
                    ours.append({**run_runout(k, steps, threads, depth=depth), "load": _load()})
                    if exe is not None:
                        theirs.append(run_peer(exe, k, steps, threads, Path(tmp), depth))
                rows.append(_own_row(k, threads, ours, theirs, depth))
                print(_progress(rows[-1]), flush=True)
    start = startup_seconds()
    rows.append({"case": "start-up (fresh process)", "setup": "imports + build, l0 = 0.025 m", "threads": 1,
                 "unit": "s", "runout": start["startup_s"], "peer": float("nan"), "ratio": float("nan"),
                 "load": _load(), "startup_cpu_s": start["startup_cpu_s"],
                 "note": f"target < 1 s; cpu {start['startup_cpu_s']:.2f} s; wall runs "
                         + ", ".join(f"{s:.2f}" for s in start["runs_s"])})
    return rows


def _progress(row: dict) -> str:
    return f"    measured {row['setup']}, {row['threads']} thread(s)"


def side_by_side(options) -> list[dict]:
    """Rows at each size and thread count: runout vs MPS-Basic, medians of interleaved runs."""
    rows = _measure(options, with_peer=True)
    _add_speedups(rows)
    return rows


def own_figures(options) -> list[dict]:
    """This project's rows on the same set-up when MPS-Basic is absent."""
    rows = _measure(options, with_peer=False)
    _add_speedups(rows)
    return rows


def _add_speedups(rows: list[dict]) -> None:
    """Note the 2-thread speed-up (1-thread time / 2-thread time) of both codes on each size's 2-thread row."""
    by_setup = {}
    for row in rows:
        by_setup.setdefault(row["setup"], {})[row["threads"]] = row
    for pair in by_setup.values():
        if 1 in pair and 2 in pair:
            one, two = pair[1], pair[2]
            two["runout_speedup"] = one["runout"] / two["runout"]
            text = f"; 2-thread speed-up runout {two['runout_speedup']:.2f}x"
            if one["peer"] == one["peer"] and two["peer"] == two["peer"]:
                two["peer_speedup"] = one["peer"] / two["peer"]
                text += f", MPS-Basic {two['peer_speedup']:.2f}x"
            two["note"] += text
