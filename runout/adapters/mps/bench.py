"""``runout bench mps``: speed and accuracy figures of the MPS solver, printed against the targets.

Speed (issue targets, 2 cores): the 2-D dam break at about 1e4 and 4e4 particles and the 3-D one at
about 5e4 — ms per step, microseconds per particle-step, the shares of neighbour search, pressure solve
and viscosity solve, and the growth of the cost per particle-step from 1e4 to 4e4 (target <= 1.5x,
<= 5 us per particle-step at 1e4) — and the glide-box 2-D slice at l0 = 1 mm through 600 s of creep
(target < 2 minutes). Accuracy at higher resolution than the tests: the yielded film at h/l0 = 10, 20,
40 and the dam-break front at a/l0 = 20 and 40 against Koshizuka & Oka, each with its wall time.
"""

from __future__ import annotations

import os
import time

import numpy as np

from mps.fluid import analytic
from mps.fluid.measure import tracer_displacements
from runout.adapters.mps.build import build_simulation
from runout.adapters.mps.references import film_reference
from runout.scene.load import load_scene

TARGET_US_PER_PARTICLE_STEP = 5.0
TARGET_GROWTH = 1.5
TARGET_GLIDE_S = 120.0


def _scene(name: str, values: dict):
    values = {"output.figures": False, "output.frames": False, "output.snapshots": 0, **values}
    return load_scene(name).with_values(values)


def dam_break_speed(dim: int, ratio: int, steps: int, warmup: int = 5, extra: dict | None = None) -> dict:
    """Time ``steps`` steps of the dam break with column width a = ratio * l0 (after ``warmup`` steps)."""
    a = 0.146
    l0 = a / ratio
    values = {"numerics.l0_m": l0, "numerics.t_end_s": 10.0, "case.dimension": dim, **(extra or {})}
    if dim == 3:
        values["case.tank_depth_m"] = a
    scene = _scene("dam_break", values)
    sim, _ = build_simulation(scene)
    for _ in range(warmup):  # compilation and the first, unrepresentative steps
        sim.step()
    for k in sim.runner.seconds:
        sim.runner.seconds[k] = 0.0
    sim.neighbor_seconds = sim.step_seconds = 0.0
    per_step = []
    for _ in range(steps):
        start = time.perf_counter()
        sim.step()
        per_step.append(time.perf_counter() - start)
    # the median step: robust against other work on a shared machine
    wall = float(np.median(per_step)) * steps
    n = len(sim.particles)
    sec = sim.runner.seconds
    total = sim.step_seconds
    return {
        "dimension": dim, "a_over_l0": ratio, "particles": n, "fluid_particles": sim.n_fluid, "steps": steps,
        "ms_per_step": 1e3 * wall / steps, "us_per_particle_step": 1e6 * wall / (steps * n),
        "share_neighbor_search": sim.neighbor_seconds / total,
        "share_pressure_solve": sec.get("pressure", 0.0) / total,
        "share_viscosity_solve": sec.get("viscosity", 0.0) / total,
        "stage_shares": {k: v / total for k, v in sec.items()},
        "mean_step_ms": 1e3 * float(np.mean(per_step)),
        "threads": sim.threads(), "neighbor_builds": int(sim.totals["neighbor_builds"]),
    }


def glide_speed(l0: float = 1e-3, t_end: float = 600.0) -> dict:
    """The glide-box 2-D slice through ``t_end`` of creep: wall time and the tracer displacements."""
    scene = _scene("glide_box", {"numerics.l0_m": l0, "numerics.t_end_s": t_end,
                                 "numerics.checkpoint_interval_steps": 0})
    start = time.perf_counter()
    sim, _ = build_simulation(scene)
    sim.settle(scene.numerics.settling_steps, scene.numerics.settling_dt_s)
    sim.run(t_end)
    wall = time.perf_counter() - start
    d = tracer_displacements(sim)
    return {"l0_m": l0, "t_end_s": t_end, "particles": len(sim.particles), "steps": sim.step_count,
            "wall_s": wall, "U_a_mm": 1e3 * d["U_a_m"], "U_g_mm": 1e3 * d["U_g_m"], "V_a_mm": 1e3 * d["V_a_m"]}


def film_accuracy(ratio: int) -> dict:
    """Yielded bi-viscosity film with slip at h/l0 = ratio: time-averaged L-inf of u/u_surface."""
    h = 0.02
    scene = _scene("film", {"numerics.l0_m": h / ratio, "numerics.t_end_s": 30.0,
                            "case.length_m": max(0.01, 10 * h / ratio)})
    start = time.perf_counter()
    sim, _ = build_simulation(scene)
    acc = {"u": 0.0, "y": 0.0, "n": 0}

    def accumulate(s, dt):
        if s.t >= 10.0:
            acc["u"] = acc["u"] + s.particles.u[:s.n_fluid, 0]
            acc["y"] = acc["y"] + s.particles.x[:s.n_fluid, 1]
            acc["n"] += 1

    sim.run(30.0, accumulate)
    y, u = acc["y"] / acc["n"], acc["u"] / acc["n"]
    ref = film_reference(scene, y)
    return {"h_over_l0": ratio, "linf_error": float(np.max(np.abs(u - ref)) / ref.max()),
            "wall_s": time.perf_counter() - start}


def dam_break_accuracy(ratio: int) -> dict:
    """Front against Koshizuka & Oka's MPS for T <= 2.5 at a/l0 = ratio."""
    a = 0.146
    scene = _scene("dam_break", {"numerics.l0_m": a / ratio, "numerics.t_end_s": 0.34})
    start = time.perf_counter()
    sim, _ = build_simulation(scene)
    T, Z = [0.0], [sim.front_position() / a]
    sim.run(0.34, lambda s, dt: (T.append(s.t * np.sqrt(2 * 9.81 / a)), Z.append(s.front_position() / a)))
    ko = analytic.KOSHIZUKA_OKA_MPS
    ko = ko[ko[:, 0] <= 2.5]
    rel = (np.interp(ko[:, 0], T, Z) - ko[:, 1]) / ko[:, 1]
    return {"a_over_l0": ratio, "max_rel_diff_to_KO": float(np.max(np.abs(rel))),
            "collisions": int(sim.totals["collisions"]), "wall_s": time.perf_counter() - start}


def _line(label: str, value: str, target: str = "", ok: bool | None = None) -> None:
    mark = "" if ok is None else ("  OK" if ok else "  MISSED")
    print(f"  {label:<46} {value:>18}   {target}{mark}")


def bench_header(name: str, args) -> tuple[bool, dict]:
    """Print the header of a particle benchmark (threads, load average) and start its figures.

    Returns ``(quick, figures)``; sets ``OMP_WAIT_POLICY=PASSIVE`` unless the caller chose a policy.
    """
    quick = bool(getattr(args, "quick", False))
    os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
    # lazy for start-up speed: numba loads only when this runs
    import numba

    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"{name} benchmark ({'quick' if quick else 'full'}), {numba.config.NUMBA_NUM_THREADS} threads, "
          f"load average at start {load:.2f} (other work on the machine inflates the times)")
    return quick, {"quick": quick, "load_average_at_start": load}


def run_benchmark(args) -> dict:
    quick, figures = bench_header("MPS", args)
    steps = 5 if quick else 40
    sizes = [(2, 20 if quick else 70), (2, 40 if quick else 140), (3, 8 if quick else 20)]
    runs = [dam_break_speed(dim, ratio, steps) for dim, ratio in sizes]
    figures["dam_break_speed"] = runs
    print("dam break (speed)")
    for r in runs:
        label = f"{r['dimension']}-D a/l0 = {r['a_over_l0']}: {r['particles']} particles"
        target = f"<= {TARGET_US_PER_PARTICLE_STEP} us (2-D, 1e4)" if r is runs[0] else ""
        _line(label, f"{r['ms_per_step']:.1f} ms/step", "")
        _line("  us per particle-step", f"{r['us_per_particle_step']:.2f}", target,
              r["us_per_particle_step"] <= TARGET_US_PER_PARTICLE_STEP if r is runs[0] and not quick else None)
        _line("  shares: neighbours / pressure / viscosity",
              f"{r['share_neighbor_search']:.2f} / {r['share_pressure_solve']:.2f} / "
              f"{r['share_viscosity_solve']:.2f}")
    growth = runs[1]["us_per_particle_step"] / runs[0]["us_per_particle_step"]
    figures["growth_4e4_over_1e4"] = growth
    _line(f"cost per particle-step, {runs[1]['particles']} / {runs[0]['particles']}", f"{growth:.2f}x",
          f"<= {TARGET_GROWTH}x (4e4 / 1e4)",
          growth <= TARGET_GROWTH if not quick else None)
    glide = glide_speed(2e-3 if quick else 1e-3, 60.0 if quick else 600.0)
    figures["glide_box"] = glide
    print("glide box, 2-D slice (creep)")
    _line(f"l0 = {glide['l0_m'] * 1e3:g} mm, {glide['t_end_s']:g} s, {glide['particles']} particles",
          f"{glide['wall_s']:.1f} s", f"< {TARGET_GLIDE_S:g} s (l0 = 1 mm, 600 s)",
          glide["wall_s"] < TARGET_GLIDE_S if not quick else None)
    _line("  U_a / U_g / V_a (mm)", f"{glide['U_a_mm']:.3f} / {glide['U_g_mm']:.3f} / {glide['V_a_mm']:.3f}")
    print("accuracy at resolution (with wall time)")
    films = [film_accuracy(r) for r in ((10,) if quick else (10, 20, 40))]
    figures["film_yielded"] = films
    for f in films:
        _line(f"yielded film h/l0 = {f['h_over_l0']}: L-inf u/u_s", f"{f['linf_error']:.4f}",
              f"({f['wall_s']:.1f} s)" + ("  target < 0.02 at h/l0 = 20" if f["h_over_l0"] == 20 else ""),
              f["linf_error"] < 0.02 if f["h_over_l0"] == 20 else None)
    fronts = [dam_break_accuracy(r) for r in ((10,) if quick else (20, 40))]
    figures["dam_break_accuracy"] = fronts
    for f in fronts:
        _line(f"dam break a/l0 = {f['a_over_l0']}: max |Z - Z_KO| / Z_KO", f"{f['max_rel_diff_to_KO']:.3f}",
              f"({f['wall_s']:.1f} s, {f['collisions']} collisions)")
    return figures
