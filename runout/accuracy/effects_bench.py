"""``runout bench effects [MODEL]``: the cost of a step with every effect and with each effect off.

For each model the scene of :mod:`runout.accuracy.effect_probes` with all the model's effects, and the
same scene with one effect removed (with the effects that require it), is built as a plain production
run (no counters) and its step timed after a warm-up (compilation excluded):

* **pointmass**: the kernel on a batch of 100 identical members (serial), per member and per point-step
  (sub-points of spreading included; 10 s on the valley, no point stops);
* **mps**: 5 steps of a Bingham film with slip and collisions (h/l0 = 20, 20 l0 long), per particle-step;
* **granular**: 10 steps of a collapsing column of ~3000 spheres of 1 mm (3-D), per particle-step.

Printed: per variant the time and the ratio ``time(all effects) / time(variant)`` (> 1: switching the
effect off makes the step cheaper). Removing an effect also changes the motion (a point-mass run
without friction branches into more sub-points, a film without viscosity is inviscid), so the
per-step figures are the comparable ones. The variants are timed in interleaved rounds, each keeping
its fastest (load from other processes on a shared machine otherwise moves single timings by 2x).
"""

from __future__ import annotations

import time

import numpy as np

from runout.accuracy import effect_probes as P
from runout.adapters.granular.simulation import Simulation
from runout.adapters.mps.build import build_simulation
from runout.errors import InputError
from runout.pointmass import layout as L
from runout.pointmass.simulation import run_path


def variants(model: str) -> list[tuple[str, tuple[str, ...]]]:
    """``("all", every effect)`` and ``("without X", remaining effects)`` for each effect X."""
    full = P.all_effects(model)
    return [("all effects", full)] + [(f"without {e}", P.without(model, e)) for e in full]


def prepare_pointmass(effects, batch: int = 100):
    """A call running ``batch`` copies of the member (serial kernel), and its figures."""
    run = run_path(P.pointmass_scene(effects))
    rows = np.repeat(run.start.row()[None, :], batch, axis=0)
    out = run.model.run(rows, record=False, parallel=False).out       # compiles, if needed
    steps = int(out[:, L.O_STEPS].sum())

    def call():
        run.model.run(rows, record=False, parallel=False)

    def figures(wall):
        # the ratio is taken per point-step: without friction (say) a member branches into more sub-points
        return {"us_per_member": 1e6 * wall / batch, "ns_per_point_step": 1e9 * wall / max(steps, 1),
                "points_per_member": float(out[:, L.O_POINTS].mean()), "time": wall / max(steps, 1)}
    return call, figures


def prepare_mps(effects, steps: int = 5, ratio: int = 20):
    """A call advancing the film ``steps`` steps, and its figures."""
    sim, _ = build_simulation(P.mps_scene(effects, ratio=ratio, length_ratio=20, t_end_s=1e9))
    for _ in range(3):                                   # compilation and the first steps
        sim.step()
    n = len(sim.particles)

    def call():
        for _ in range(steps):
            sim.step()

    def figures(wall):
        per = wall / steps
        return {"ms_per_step": 1e3 * per, "us_per_particle_step": 1e6 * per / n, "particles": n, "time": per}
    return call, figures


def prepare_granular(effects, steps: int = 10):
    """A call advancing a collapsing column of ~3000 spheres ``steps`` steps, and its figures."""
    sim = Simulation(P.granular_scene(effects, width_m=0.012, height_m=0.02, t_end_s=1.0))
    sim.advance(3)
    n = int(sim.solver.p.n)

    def call():
        sim.advance(steps)

    def figures(wall):
        per = wall / steps
        return {"ms_per_step": 1e3 * per, "us_per_particle_step": 1e6 * per / n, "particles": n, "time": per,
                "kernel": sim.solver.kernel_name}
    return call, figures


PREPARE = {"pointmass": prepare_pointmass, "mps": prepare_mps, "granular": prepare_granular}
UNITS = {"pointmass": ("ns_per_point_step", "ns per point-step"), "mps": ("us_per_particle_step", "µs per particle-step"),
         "granular": ("us_per_particle_step", "µs per particle-step")}


def bench_model(model: str, quick: bool = False, rounds: int | None = None) -> list[dict]:
    """Time every variant of ``model``; return rows with the ratio to the all-effects step.

    The variants are timed in interleaved rounds and each keeps its fastest round, so that load from
    other processes (which comes and goes) falls on all of them alike and is mostly filtered out.
    """
    rounds = rounds or (3 if quick else 7)
    prepared = [(label, effects, *PREPARE[model](effects)) for label, effects in variants(model)]
    best = [float("inf")] * len(prepared)
    for _ in range(rounds):
        for k, (_, _, call, _) in enumerate(prepared):
            start = time.perf_counter()
            call()
            best[k] = min(best[k], time.perf_counter() - start)
    rows = [{"variant": label, "effects": list(effects), **figures(wall)}
            for (label, effects, _, figures), wall in zip(prepared, best)]
    base = rows[0]["time"]
    for row in rows:
        row["cost_ratio_all_over_this"] = base / row["time"]
    return rows


def print_rows(model: str, rows: list[dict]) -> None:
    key, unit = UNITS[model]
    print(f"\n[{model}] cost of a step by effect set ({unit}; ratio = all effects / this variant)")
    width = max(len(r["variant"]) for r in rows)
    for r in rows:
        extra = ""
        if model == "pointmass":
            extra = f"  {r['us_per_member']:.1f} µs per member, {r['points_per_member']:.0f} points"
        elif "kernel" in r:
            extra = f"  kernel {r['kernel']}"
        print(f"  {r['variant']:<{width}}  {r[key]:10.4g}  x{r['cost_ratio_all_over_this']:5.2f}{extra}")


def run_benchmark(args) -> dict:
    target = getattr(args, "target", None)
    if target is not None and target not in P.MODELS:
        raise InputError(f"runout bench effects: model {target!r}: allowed: {', '.join(P.MODELS)} (or none: all)")
    models = [target] if target else list(P.MODELS)
    out = {}
    for model in models:
        rows = bench_model(model, quick=bool(getattr(args, "quick", False)))
        print_rows(model, rows)
        out[model] = rows
    return out
