"""``runout bench granular``: speed of the granular solver and the wall time of the paper's scene.

1. Particle-steps per second in 3-D at about 2e4 particles in a dense flow: the paper's Fig. 7 box
   (1 mm spheres, 1.95e4 particles), settled for 0.02 s, then tilted; timed over the first steps of
   the slide (target >= 5e6 on 2 cores), with one thread and with all threads, and per stage.
2. The full paper scene (``surface_avalanche`` to 1.3 s, 3-D) run through the framework with its
   products; its wall time is printed. ``--quick`` runs the 2-D slice of the scene instead.
"""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path

import numba

from runout.adapters.granular.simulation import Simulation
from runout.run import run_scene
from runout.scene.load import load_scene

TARGET_PARTICLE_STEPS_PER_S = 5e6


def _timed_steps(sim, steps: int) -> tuple[float, dict]:
    """Run ``steps`` steps stage by stage; wall time and seconds per stage."""
    runner = sim.solver.runner
    before = dict(runner.seconds)
    start = time.perf_counter()
    for _ in range(steps):
        runner.run()
    return time.perf_counter() - start, {k: runner.seconds[k] - before[k] for k in runner.seconds}


def dense_flow_speed(steps: int, settle_s: float = 0.02) -> dict:
    """Particle-steps per second of the 3-D paper box sliding (see the module docstring)."""
    scene = load_scene("surface_avalanche").with_values({"case.settle_time_s": settle_s})
    t0 = time.perf_counter()
    sim = Simulation(scene)
    setup_s = time.perf_counter() - t0
    sim.advance(sim.settle_steps + 20)            # settled, tilted, compiled
    n = sim.solver.p.n
    contacts = sim.solver.contacts.contacts()
    threads = numba.get_num_threads()
    out = {"particles": n, "contacts_per_particle": 2.0 * contacts / n, "steps_timed": steps,
           "dt_s": sim.dt, "setup_s": setup_s, "threads": threads,
           "omp_wait_policy": os.environ.get("OMP_WAIT_POLICY", "(unset)")}
    results = {}
    for count in sorted({1, threads}):
        numba.set_num_threads(count)
        try:
            _timed_steps(sim, 5)
            wall, stages = _timed_steps(sim, steps)
        finally:
            numba.set_num_threads(threads)
        results[count] = (n * steps / wall, {k: 1e3 * v / steps for k, v in stages.items()})
    out["particle_steps_per_s_1_thread"] = results[1][0]
    out["particle_steps_per_s"] = results[threads][0]
    out["parallel_speedup"] = results[threads][0] / results[1][0]
    out["ms_per_step_by_stage"] = results[threads][1]
    out["target_particle_steps_per_s"] = TARGET_PARTICLE_STEPS_PER_S
    out["meets_target"] = bool(results[threads][0] >= TARGET_PARTICLE_STEPS_PER_S)
    return out


def paper_scene_wall_time(out_dir: Path, dimension: int) -> dict:
    """Run ``surface_avalanche`` (t_end 1.3 s) with products; wall time and key figures."""
    scene = load_scene("surface_avalanche").with_values({"numerics.dimension": dimension})
    start = time.perf_counter()
    summary, _ = run_scene(scene, out_dir=out_dir, progress=False)
    wall = time.perf_counter() - start
    layers = summary["layers"]
    return {"dimension": dimension, "particles": summary["particles"], "t_end_s": summary["time_s"],
            "steps": summary["steps_settling"] + summary["steps_main"], "dt_s": summary["dt_s"],
            "wall_time_s": wall,
            "particle_steps_per_s": summary["particles"] * (summary["steps_settling"] + summary["steps_main"]) / wall,
            "settled_median_displacement_diameters": layers["settled"]["median_displacement_diameters"],
            "settled_fraction_moved_over_half_diameter": layers["settled"]["fraction_moved_over_half_diameter"],
            "new_fraction_past_lip": layers["new"]["fraction_past_lip"],
            "energy_balance_relative_error": summary["energy_balance_relative_error"],
            "products": str(out_dir)}


def run_benchmark(args) -> dict:
    quick = bool(getattr(args, "quick", False))
    out = getattr(args, "out", None)
    figures = {"dense_flow": dense_flow_speed(200 if quick else 1000)}
    d = figures["dense_flow"]
    print(f"granular dense flow, 3-D, {d['particles']} particles, {d['contacts_per_particle']:.1f} contacts each, "
          f"dt {d['dt_s']:.3g} s, OMP_WAIT_POLICY={d['omp_wait_policy']}")
    print(f"  particle-steps/s: {d['particle_steps_per_s']:.3e} with {d['threads']} threads "
          f"(target {TARGET_PARTICLE_STEPS_PER_S:.1e}: {'met' if d['meets_target'] else 'NOT met'}), "
          f"{d['particle_steps_per_s_1_thread']:.3e} with 1 thread (speed-up {d['parallel_speedup']:.2f})")
    print("  ms per step by stage: " + ", ".join(f"{k} {v:.3f}" for k, v in d["ms_per_step_by_stage"].items()))
    base = Path(out) if out is not None else Path(tempfile.mkdtemp(prefix="granular-bench-"))
    dimension = 2 if quick else 3
    paper = paper_scene_wall_time(base / f"surface_avalanche_{dimension}d", dimension)
    figures["paper_scene"] = paper
    print(f"paper scene surface_avalanche ({dimension}-D, {paper['particles']} particles, to {paper['t_end_s']:.2f} s, "
          f"{paper['steps']} steps): wall time {paper['wall_time_s']:.1f} s "
          f"({paper['particle_steps_per_s']:.3e} particle-steps/s with products)")
    print(f"  settled snow: median displacement {paper['settled_median_displacement_diameters']:.2f} d, "
          f"{100 * paper['settled_fraction_moved_over_half_diameter']:.0f} % moved > d/2; "
          f"new snow past the lip: {100 * paper['new_fraction_past_lip']:.0f} %; "
          f"energy balance error {100 * paper['energy_balance_relative_error']:.2f} %")
    if quick:
        print("  (--quick: the 2-D slice; the full 3-D scene runs without --quick)")
    return figures
