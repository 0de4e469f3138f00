"""Creeping flow of the glide box (2-D slice, l0 = 2 mm): scaling and time-step convergence.

In creeping flow (Re ~ 1e-9) inertia is negligible: multiplying the viscosity and the slip
coefficient by F and time by F must give the same displacements, and the displacements must converge
as the time step decreases (the step is limited by accuracy, not by the Courant number).
"""

import numpy as np
import pytest

from mps.fluid.measure import tracer_displacements
from runout.adapters.mps.build import build_simulation
from runout.scene.load import load_scene

L0 = 0.002


def glide(factor: float = 1.0, dt: float = 4.0, t_end: float = 240.0, mu_p: float = 250.0):
    scene = load_scene("glide_box").with_values({
        "numerics.l0_m": L0, "numerics.t_end_s": t_end * factor, "numerics.dt_max_s": dt * factor,
        "numerics.settling_dt_s": 1e-2 * factor, "numerics.checkpoint_interval_steps": 0,
        "effects.bingham.plastic_viscosity_pa_s": mu_p * factor,
        "effects.wall_slip.beta_pa_s_per_m": 3.7e6 * factor,
        "output.figures": False, "output.frames": False})
    sim, _ = build_simulation(scene)
    sim.settle(scene.numerics.settling_steps, scene.numerics.settling_dt_s)
    sim.run(scene.numerics.t_end_s)
    d = tracer_displacements(sim)
    return np.array([d["U_a_m"], d["U_g_m"], d["V_a_m"]]), sim


def test_creeping_flow_scaling():
    """mu, beta_s and t (steps, settling) times 10: the displacements U_a, U_g, V_a agree to 1e-6 of U_a."""
    base, sim = glide(1.0)
    scaled, _ = glide(10.0)
    print("creep scaling: U_a U_g V_a (mm)", np.round(base * 1e3, 5), "scaled", np.round(scaled * 1e3, 5))
    assert np.max(np.abs(base - scaled)) < 1e-6 * abs(base[0])
    # it is creep: nothing yielded and the Reynolds number is tiny
    assert np.all(sim.mu == pytest.approx(250.0 / 0.01))
    reynolds = 350.0 * sim.max_speed() * 0.012 / 2.5e4
    assert reynolds < 1e-8
    # glide and creep both matter here: the base slides about half as far as the surface
    assert 0.3 < base[1] / base[0] < 0.8


def test_displacements_converge_as_the_time_step_decreases():
    """dt = 16, 8, 4 s against 2 s: the difference falls with dt and is below 0.5 % of U_a at 4 s."""
    runs = {dt: glide(1.0, dt=dt)[0] for dt in (16.0, 8.0, 4.0, 2.0)}
    ref = runs[2.0]
    diffs = {dt: np.max(np.abs(runs[dt] - ref)) / abs(ref[0]) for dt in (16.0, 8.0, 4.0)}
    print("time-step convergence, max |d(dt) - d(2 s)| / U_a:", {k: round(v, 5) for k, v in diffs.items()})
    assert diffs[4.0] < 0.005
    assert diffs[4.0] <= diffs[8.0] <= diffs[16.0]
