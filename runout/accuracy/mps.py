r"""Accuracy ladders of the MPS model (``mps``), against the references of benchmarks.md.

* **Film, particle spacing**: the paper's regime, an unyielded Bingham film (τ_y = 1000 Pa, μ_p = 20 Pa s,
  r = 0.01, so μ_0 = 2000 Pa s) of h = 20 mm on 30° with Navier slip β_s = 2e5 Pa s/m, steady after 40 s
  of creep (Δt = 2 s): :math:`u = u_b + (G/\mu_0)(h y - y^2/2)`, :math:`u_b = G h/\beta_s`.
  Error: :math:`\max_i |u_i - u(y_i)| / u(h)` (L∞ of u/u_surface) at h/l0 = 5, 10, 20, 40.
* **Poiseuille, particle spacing**: body-force channel flow, gap L = 20 mm, ν = 1e-3 m²/s, F = 0.01 m/s²,
  backward-Euler viscosity at Δt = L²/(4ν) for 20 steps (every mode decayed below 1e-10):
  steady :math:`u = F y (L - y)/(2\nu)`. Error: L∞ / u_max at L/l0 = 5, 10, 20, 40.
* **Poiseuille, time step**: the transient at t = 0.32 L²/ν at L/l0 = 20 with diffusion numbers
  ν Δt/l0² = 128 ... 2 (1 to 64 steps), against the exact series (benchmarks.md). Error: L∞ / u_max.
  The spatial error of the operators (about 0.45 % here) is the floor the ladder reaches; the
  difference from a run at ν Δt/l0² = 1 (the time-discretisation error alone) is reported too.
* **Dam break, particle spacing**: the front Z = x/a against T = t sqrt(2g/a) at a/l0 = 10, 20, 40,
  against Martin & Moyce (1952) and Koshizuka & Oka's MPS (1996). This does **not** converge to the
  experiment: the experiment's gate-opening lag keeps simulated fronts ahead at T ≈ 1-2.5 whatever the
  spacing. The error reported is the largest relative difference to Martin & Moyce for 1 ≤ T ≤ 2.5;
  the differences to Koshizuka & Oka and to the finest rung (convergence between spacings) come with it.

Wall time: building the case and running it (the kernels compiled by a warm-up run first).
"""

from __future__ import annotations

import math
import time

import numpy as np

from mps.fluid import analytic
from runout.accuracy.ladder import Ladder, Rung
from runout.adapters.mps.build import build_simulation
from runout.adapters.mps.references import film_reference
from runout.scene.load import load_scene, validate

FILM_H = 0.02
FILM_BINGHAM = {"yield_stress_pa": 1000.0, "plastic_viscosity_pa_s": 20.0, "yield_point_r": 0.01}
FILM_SLIP = 2e5
GAP, NU, FORCE = 0.02, 1e-3, 0.01
DAM_A = 0.146

FILM_LADDER = (5, 10, 20, 40)
POISEUILLE_LADDER = (5, 10, 20, 40)
DIFFUSION_LADDER = (128.0, 64.0, 32.0, 16.0, 8.0, 4.0, 2.0)
DAM_LADDER = (10, 20, 40)


def mps_scene(case: dict, effects: dict, numerics: dict, fluid: dict | None = None):
    """A validated MPS scene (products off)."""
    return validate({"model": "mps", "case": case, "effects": effects, "numerics": numerics,
                     "fluid": fluid or {"density_kg_per_m3": 1000.0},
                     "output": {"figures": False, "frames": False, "snapshots": 0}})


def _run(scene, t_end: float, callback=None):
    start = time.perf_counter()
    sim, _ = build_simulation(scene)
    sim.run(t_end, callback)
    return sim, time.perf_counter() - start


# -- film --------------------------------------------------------------------------------------------
def film_scene(ratio: float, t_end: float = 40.0, dt: float = 2.0):
    l0 = FILM_H / ratio
    effects = {"gravity": {}, "pressure": {}, "viscosity": {}, "bingham": dict(FILM_BINGHAM),
               "wall_slip": {"beta_pa_s_per_m": FILM_SLIP}}
    return mps_scene({"kind": "film", "thickness_m": FILM_H, "length_m": max(10 * l0, 0.01), "slope_deg": 30.0},
                     effects, {"l0_m": l0, "t_end_s": t_end, "dt_max_s": dt})


def film_error(ratio: float) -> tuple[float, float, dict]:
    """(L∞ error of u/u_surface, wall s, extras) of the unyielded film at h/l0 = ``ratio``."""
    scene = film_scene(ratio)
    sim, wall = _run(scene, scene.numerics.t_end_s)
    y, u = sim.particles.x[:sim.n_fluid, 1], sim.particles.u[:sim.n_fluid, 0]
    ref = film_reference(scene, y)
    e = np.abs(u - ref) / ref.max()
    k = int(np.argmax(e))
    return float(e[k]), wall, {"particles": len(sim.particles), "steps": sim.step_count,
                               "rms_error": float(np.sqrt(np.mean(e ** 2))), "y_of_max_over_h": float(y[k] / FILM_H)}


def film_spacing(ratios=FILM_LADDER) -> Ladder:
    """Particle-spacing ladder of the unyielded film with slip (the paper's regime)."""
    ladder = Ladder("mps", "film_spacing", "particle spacing, unyielded Bingham film with Navier slip",
                    "spacing l0/h", "-", "L-inf |u - u_exact| / u_surface",
                    "benchmarks.md film closed form (unyielded, u_b = G h/beta_s)", (1.0, 2.0),
                    targets=(0.02, 0.01))
    film_error(5)  # warm-up: compilation
    for ratio in ratios:
        err, wall, extra = film_error(ratio)
        ladder.rungs.append(Rung(1.0 / ratio, err, wall, extra={"h_over_l0": ratio, **extra}))
    # a halving of l0 that gains less than 1.5x (order < 0.58) has stalled: the surface-layer floor
    ladder.mark_floor(min_ratio=1.5)
    stalled = [r for r in ladder.rungs if not r.fit]
    if stalled:
        where = ", ".join(f"{r.extra['y_of_max_over_h']:.2f} at h/l0 = {r.extra['h_over_l0']}" for r in ladder.rungs)
        ladder.notes.append(
            f"from h/l0 = {stalled[0].extra['h_over_l0']} on the error stalls at about {stalled[-1].error:.2%} "
            f"(orders between consecutive rungs {', '.join(f'{x:.2f}' for x in ladder.pairwise_orders())}); "
            f"the RMS error stalls too ({stalled[-1].extra['rms_error']:.2%}); the largest error sits at y/h = {where}: "
            "in the top particle layer up to h/l0 = 20 (the free-surface particles, pressure 0 and no neighbours "
            "above, truncate the viscous Laplacian), inside the film at finer spacing; the order is fitted over "
            "the rungs before the floor")
    return ladder


# -- Poiseuille --------------------------------------------------------------------------------------
def poiseuille_scene(ratio: float, dt: float, t_end: float):
    l0 = GAP / ratio
    return mps_scene({"kind": "poiseuille", "gap_m": GAP, "length_m": max(10 * l0, 0.01)},
                     {"viscosity": {}, "gravity": {"acceleration_m_per_s2": FORCE}},
                     {"l0_m": l0, "t_end_s": t_end, "dt_max_s": dt, "viscosity": "implicit"},
                     fluid={"density_kg_per_m3": 1000.0, "viscosity_pa_s": NU * 1000.0})


def _poiseuille(ratio: float, dt: float, t_end: float):
    sim, wall = _run(poiseuille_scene(ratio, dt, t_end), t_end)
    order = np.argsort(sim.particles.x[:sim.n_fluid, 1], kind="stable")
    y, u = sim.particles.x[:sim.n_fluid, 1][order], sim.particles.u[:sim.n_fluid, 0][order]
    return sim, y, u, wall


def poiseuille_spacing(ratios=POISEUILLE_LADDER) -> Ladder:
    """Particle-spacing ladder of the steady Poiseuille flow."""
    umax = FORCE * GAP ** 2 / (8 * NU)
    dt = 0.25 * GAP ** 2 / NU
    ladder = Ladder("mps", "poiseuille_spacing", "particle spacing, steady body-force Poiseuille flow",
                    "spacing l0/L", "-", "L-inf |u - u_exact| / u_max",
                    "benchmarks.md Poiseuille series (steady)", (1.0, 2.5), targets=(0.05, 0.01))
    _poiseuille(5, dt, dt)  # warm-up
    for ratio in ratios:
        sim, y, u, wall = _poiseuille(ratio, dt, 20 * dt)
        err = float(np.max(np.abs(u - analytic.poiseuille(y, 1e9, GAP, FORCE, NU))) / umax)
        ladder.rungs.append(Rung(1.0 / ratio, err, wall, extra={"L_over_l0": ratio, "particles": len(sim.particles),
                                                                "diffusion_number": NU * dt / (GAP / ratio) ** 2}))
    return ladder.mark_floor()


def poiseuille_dt(diffusion=DIFFUSION_LADDER, ratio: int = 20) -> Ladder:
    """Time-step ladder (diffusion numbers) of the transient Poiseuille flow, backward Euler."""
    l0 = GAP / ratio
    umax = FORCE * GAP ** 2 / (8 * NU)
    t_end = 0.32 * GAP ** 2 / NU
    ladder = Ladder("mps", "poiseuille_dt", f"time step, transient Poiseuille flow at L/l0 = {ratio} (implicit)",
                    "diffusion number nu dt / l0^2", "-", "L-inf |u - u_exact(t)| / u_max at t = 0.32 L^2/nu",
                    "benchmarks.md Poiseuille series (transient)", (0.8, 1.2), targets=(0.05, 0.02))
    _poiseuille(ratio, l0 ** 2 / NU, l0 ** 2 / NU)  # warm-up
    _, _, fine, _ = _poiseuille(ratio, l0 ** 2 / NU, t_end)
    for d in diffusion:
        sim, y, u, wall = _poiseuille(ratio, d * l0 ** 2 / NU, t_end)
        exact = analytic.poiseuille(y, sim.t, GAP, FORCE, NU)
        err = float(np.max(np.abs(u - exact)) / umax)
        ladder.rungs.append(Rung(d, err, wall, extra={
            "steps": sim.step_count, "time_error_vs_dt1": float(np.max(np.abs(u - fine)) / umax)}))
    ladder.mark_floor()
    floor = [r for r in ladder.rungs if not r.fit]
    if floor:
        ladder.notes.append(f"at ν Δt/l0² ≤ {floor[0].setting:g} the error reaches the spatial error of the "
                            f"particle operators ({floor[-1].error:.2%}); the time error alone (against the run "
                            f"at ν Δt/l0² = 1) keeps falling: {floor[-1].extra['time_error_vs_dt1']:.2%} there")
    return ladder


# -- dam break ---------------------------------------------------------------------------------------
def dam_break_front(ratio: int, t_end: float = 0.34):
    """(T, Z, wall s, sim) of the 2-D dam break at a/l0 = ``ratio`` up to T = t_end sqrt(2g/a)."""
    scene = load_scene("dam_break").with_values({"numerics.l0_m": DAM_A / ratio, "numerics.t_end_s": t_end,
                                                 "output.figures": False, "output.frames": False,
                                                 "output.snapshots": 0})
    scale = math.sqrt(2 * 9.81 / DAM_A)
    rows = []
    sim, wall = _run(scene, t_end, lambda s, dt: rows.append((s.t * scale, s.front_position() / DAM_A)))
    rows = np.array([(0.0, 1.0)] + rows)
    return rows[:, 0], rows[:, 1], wall, sim


def dam_break_spacing(ratios=DAM_LADDER) -> Ladder:
    """Dam-break fronts at several spacings against the experiment and Koshizuka & Oka's MPS."""
    ladder = Ladder("mps", "dam_break_spacing", "particle spacing, 2-D dam-break front",
                    "spacing l0/a", "-", "max |Z - Z_MM| / Z_MM over 1 <= T <= 2.5",
                    "Martin & Moyce 1952 (experiment); does not converge to it", targets=())
    dam_break_front(5, t_end=0.02)  # warm-up
    fronts = {}
    for ratio in ratios:
        T, Z, wall, sim = dam_break_front(ratio)
        fronts[ratio] = (T, Z)
        mm = analytic.MARTIN_MOYCE_FRONT
        mm = mm[(mm[:, 0] >= 1.0) & (mm[:, 0] <= 2.5)]
        ko = analytic.KOSHIZUKA_OKA_MPS
        ko = ko[ko[:, 0] <= 2.5]
        rel_mm = (np.interp(mm[:, 0], T, Z) - mm[:, 1]) / mm[:, 1]
        rel_ko = (np.interp(ko[:, 0], T, Z) - ko[:, 1]) / ko[:, 1]
        ladder.rungs.append(Rung(1.0 / ratio, float(np.max(np.abs(rel_mm))), wall, fit=False, extra={
            "a_over_l0": ratio, "particles": len(sim.particles), "steps": sim.step_count,
            "mean_ahead_of_MM": float(np.mean(rel_mm)), "max_rel_diff_to_KO": float(np.max(np.abs(rel_ko)))}))
    finest = max(ratios)
    tf, zf = fronts[finest]
    grid = np.linspace(0.0, 2.5, 126)
    for r in ladder.rungs:
        T, Z = fronts[r.extra["a_over_l0"]]
        r.extra["max_diff_to_finest_Z"] = float(np.max(np.abs(np.interp(grid, T, Z) - np.interp(grid, tf, zf))))
    ladder.notes.append("the fronts run ahead of Martin & Moyce at every spacing (the experiment's gate "
                        "opening delays its front); refining moves the simulation towards its own converged "
                        "front (max_diff_to_finest_Z), not towards the experiment")
    return ladder


def ladders(quick: bool = False) -> list[Ladder]:
    """Every MPS ladder (``quick``: fewer rungs)."""
    if quick:
        return [film_spacing((5, 10, 20)), poiseuille_spacing((5, 10, 20)), poiseuille_dt((128.0, 64.0, 32.0, 16.0)),
                dam_break_spacing((10, 20))]
    return [film_spacing(), poiseuille_spacing(), poiseuille_dt(), dam_break_spacing()]
