r"""Accuracy ladders of the granular model (``mps.granular``), against the single-particle solutions.

* **Restitution, time step**: a 1 mm sphere (1000 kg/m³) thrown at a wall at 0.1 m/s without gravity,
  linear spring-dashpot with contact time t_c = 1 ms and target e = 0.5, time step f t_c with
  f = 0.2 ... 0.0125 (``numerics.time_step_fraction``; the speed limit of the step is lifted so that f
  alone sets it). Reference: the rebound ratio of the clipped spring-dashpot ODE (closed form,
  benchmarks.md: 0.550 for a target of 0.5). Error: :math:`|v_{out}/v_{in} - e_{clipped}|`.
  Velocity Verlet with the damping force taken at the half-step velocity and contacts that begin and
  end at step boundaries: first order (measured).
* **Slip to roll, time step**: a sphere launched along the floor at v0 = 0.1 m/s without spin, μ = 0.3,
  under gravity (resting at its equilibrium overlap): the slip v - ω ℓ falls linearly and rolling starts
  at :math:`t^* = 2 v_0/(7 \mu g)`, then the grain rolls at 5/7 v0. Errors: t* (the instant the slip falls
  below 1e-3 v0, interpolated between steps) and the rolling speed at 3 t*, both against the rigid-body
  closed forms. Finding: neither depends on the time step (to round-off): while sliding the forces are
  constant, which velocity Verlet integrates exactly, and the rolling speed follows from the angular
  momentum about the contact point, which the scheme conserves exactly. What is left is the soft-contact
  model error: the lever arm is R - δ (δ = m g/k_n, the equilibrium overlap), which gives
  :math:`v = v_0/(1 + I/(m (R-\delta)^2))`, reproduced to round-off (reported next to the closed form).
* **Two-layer slope, particle size** (the paper's Fig. 9 check): the ``rolling_check`` box in 3-D with
  grains of 3, 2, 1.5 and 1 mm (1 mm: the embedded scene), with and without rolling resistance: median
  displacement of the settled layer (in diameters) and the fraction that moved more than half a diameter
  at 0.2 s (0.1 s without rolling resistance). No reference exists: reported as figures, not as an error.
"""

from __future__ import annotations

import math
import time

import numpy as np

from mps.granular.materials import clipped_restitution
from runout.accuracy.ladder import Ladder, Rung
from runout.adapters.granular.simulation import Simulation
from runout.scene.load import load_scene, validate

G = 9.81
V0, MU = 0.1, 0.3
CONTACT_TIME = 1e-3
RESTITUTION_LADDER = (0.2, 0.1, 0.05, 0.025, 0.0125)
ROLL_LADDER = (0.2, 0.1, 0.05, 0.025)
SIZE_LADDER = (0.003, 0.002, 0.0015, 0.001)
MATERIAL = {"diameter_m": 1e-3, "density_kg_per_m3": 1000.0}


def granular_scene(case: dict, effects: dict, numerics: dict, *, dimension: int = 3, seed: int = 12345):
    """A validated granular scene with material ``g`` (1 mm, 1000 kg/m³)."""
    return validate({"model": "granular", "seed": seed, "case": case, "materials": {"g": dict(MATERIAL)},
                     "effects": effects, "numerics": {"dimension": dimension, **numerics}})


def _fixed_step(fraction: float, t_end: float) -> dict:
    # the step is f times the contact time alone: the speed limit is lifted (0.2 radii at 0.01 m/s)
    return {"t_end_s": t_end, "time_step_fraction": fraction, "speed_step_fraction": 0.2,
            "max_speed_m_per_s": 0.01}


def restitution_rebound(fraction: float, e_target: float = 0.5) -> tuple[float, float, int]:
    """(rebound ratio, wall s, steps) of the wall impact at time-step fraction ``fraction``."""
    scene = granular_scene({"kind": "single_particle", "material": "g", "height_m": 0.5e-3,
                            "speed_normal_m_per_s": -V0},
                           {"contact": {"contact_time_s": CONTACT_TIME, "restitution": e_target}},
                           _fixed_step(fraction, 3 * CONTACT_TIME))
    start = time.perf_counter()
    sim = Simulation(scene)
    sim.advance(sim.main_steps)
    return float(sim.solver.p.v[0, 2] / V0), time.perf_counter() - start, sim.main_steps


def restitution_dt(fractions=RESTITUTION_LADDER, e_target: float = 0.5) -> Ladder:
    """Time-step ladder of the wall restitution against the clipped spring-dashpot ODE."""
    ref = clipped_restitution(e_target)
    ladder = Ladder("granular", "restitution_dt", f"time step, wall restitution (target e = {e_target})",
                    "time step / contact time", "-", "|v_out/v_in - e_clipped|",
                    f"clipped spring-dashpot ODE, closed form (e = {ref:.5f})", (0.8, 1.3), targets=(1e-2, 1e-3))
    restitution_rebound(0.2)  # warm-up: compilation
    for f in fractions:
        e, wall, steps = restitution_rebound(f, e_target)
        ladder.rungs.append(Rung(f, abs(e - ref), wall, extra={"rebound_ratio": e, "steps": steps}))
    return ladder.mark_floor(floor=1e-12)


def slip_to_roll(fraction: float) -> dict:
    """Slip-to-roll run of a sphere at time-step fraction ``fraction``: t*, rolling speed, overlap."""
    t_star = 2.0 * V0 / (7.0 * MU * G)
    scene = granular_scene({"kind": "single_particle", "material": "g", "speed_along_slope_m_per_s": V0},
                           {"contact": {"contact_time_s": CONTACT_TIME, "restitution": 0.5},
                            "sliding_friction": {"mu": MU}, "gravity": {}}, _fixed_step(fraction, 3.0 * t_star))
    start = time.perf_counter()
    sim = Simulation(scene)
    times, slips = [sim.solver.time], [V0]
    p = sim.solver.p
    while sim.steps < sim.total_steps:
        sim.advance(1)
        times.append(sim.solver.time)
        slips.append(p.v[0, 0] - p.w[0, 1] * p.x[0, 2])     # rim speed: spin times the lever R - delta
    wall = time.perf_counter() - start
    times, slips = np.array(times), np.array(slips)
    threshold = 1e-3 * V0
    k = int(np.argmax(slips < threshold))
    t_roll = times[k - 1] + (slips[k - 1] - threshold) * (times[k] - times[k - 1]) / (slips[k - 1] - slips[k])
    radius = float(p.radius[0])
    lever = float(p.x[0, 2])                                 # R - delta at the end (at rest vertically)
    return {"t_star_s": float(t_roll), "rolling_speed_mps": float(p.v[0, 0]), "wall_s": wall,
            "steps": sim.main_steps, "overlap_over_radius": 1.0 - lever / radius,
            "soft_contact_speed_mps": V0 / (1.0 + 0.4 * radius ** 2 / lever ** 2)}


def slip_to_roll_dt(fractions=ROLL_LADDER) -> Ladder:
    """Time-step ladder of the slip-to-roll transition (rigid closed forms; soft-contact model floor)."""
    t_star = 2.0 * V0 / (7.0 * MU * G)
    ladder = Ladder("granular", "slip_to_roll_dt", "time step, slip to roll of a sphere (v0 = 0.1 m/s, mu = 0.3)",
                    "time step / contact time", "-", "|t*_measured - 2 v0/(7 mu g)| / t*",
                    "rigid-body closed forms t* = 2 v0/(7 mu g), v = 5/7 v0 (benchmarks.md)", targets=())
    slip_to_roll(0.2)  # warm-up
    for f in fractions:
        r = slip_to_roll(f)
        ladder.rungs.append(Rung(f, abs(r["t_star_s"] - t_star) / t_star, r["wall_s"], fit=False, extra={
            "steps": r["steps"], "rolling_speed_error_vs_5_7": r["rolling_speed_mps"] / V0 - 5.0 / 7.0,
            "rolling_speed_error_vs_soft_contact": (r["rolling_speed_mps"] - r["soft_contact_speed_mps"]) / V0,
            "overlap_over_radius": r["overlap_over_radius"]}))
    spread = max(r.error for r in ladder.rungs) - min(r.error for r in ladder.rungs)
    ladder.notes.append(
        f"t* and the rolling speed do not depend on the time step (t* spread {spread:.1e} over the ladder): "
        "velocity Verlet is exact for the constant forces of sliding and conserves the angular momentum about "
        "the contact point; the difference to the rigid closed forms is the soft-contact lever arm R - delta "
        f"(delta/R = {ladder.rungs[-1].extra['overlap_over_radius']:.2e}), which the soft-contact formula "
        "v0/(1 + I/(m (R - delta)^2)) reproduces (rolling_speed_error_vs_soft_contact)")
    return ladder


def two_layer(diameter_m: float, *, rolling: bool) -> dict:
    """The 3-D rolling_check box with grains of ``diameter_m``: the layer figures at 0.2 s (0.1 s without)."""
    scene = load_scene("rolling_check").with_values({"materials.settled.diameter_m": diameter_m,
                                                      "materials.new.diameter_m": diameter_m,
                                                      "case.settle_time_s": 0.02,
                                                      "numerics.time_step_fraction": 0.08,
                                                      "numerics.t_end_s": 0.2 if rolling else 0.1})
    start = time.perf_counter()
    sim = Simulation(scene, drop_effects=() if rolling else ("rolling_resistance",))
    sim.advance(sim.total_steps)
    figures = sim.layer_figures()
    return {"wall_s": time.perf_counter() - start, "particles": len(sim.solver.p.x),
            "steps": sim.total_steps, "settled": figures["settled"], "new": figures["new"]}


def two_layer_size(diameters=SIZE_LADDER) -> Ladder:
    """Particle-size ladder of the two-layer slope, with and without rolling resistance (figures)."""
    ladder = Ladder("granular", "two_layer_size", "particle size, two-layer slope (paper Fig. 9), 3-D",
                    "grain diameter", "m", "none: median displacement of the settled layer (diameters)",
                    "no reference (paper: with rolling resistance the settled layer stays, < 0.5 d)", targets=())
    for d in diameters:
        with_rr = two_layer(d, rolling=True)
        without = two_layer(d, rolling=False)
        ladder.rungs.append(Rung(d, math.nan, with_rr["wall_s"] + without["wall_s"], fit=False, extra={
            "particles": with_rr["particles"],
            "settled_median_with_rolling_d": with_rr["settled"]["median_displacement_diameters"],
            "settled_moved_fraction_with_rolling": with_rr["settled"]["fraction_moved_over_half_diameter"],
            "new_median_with_rolling_d": with_rr["new"]["median_displacement_diameters"],
            "settled_median_without_rolling_d": without["settled"]["median_displacement_diameters"],
            "settled_moved_fraction_without_rolling": without["settled"]["fraction_moved_over_half_diameter"],
            "wall_with_s": with_rr["wall_s"], "wall_without_s": without["wall_s"]}))
    return ladder


def ladders(quick: bool = False) -> list[Ladder]:
    """Every granular ladder (``quick``: fewer rungs, coarser grains)."""
    if quick:
        return [restitution_dt((0.2, 0.1, 0.05, 0.025)), slip_to_roll_dt((0.2, 0.1, 0.05)),
                two_layer_size((0.003,))]
    return [restitution_dt(), slip_to_roll_dt(), two_layer_size()]
