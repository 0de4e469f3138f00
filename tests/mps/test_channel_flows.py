"""Transient Couette and Poiseuille flow with implicit viscosity at diffusion numbers 1, 10, 100.

Gap L = 20 l0, nu = 1e-3 m^2/s. Two checks per case, with the L-infinity error over all particles:

* against the exact series at t = L^2 / nu (the transient has decayed by e^-pi^2 in the first mode but
  backward Euler's lag is still visible at D = 100): error < 1 % of the velocity scale;
* against the same series with every mode decayed by backward Euler, (1 + dt nu k^2)^-n, at
  t = L^2 / (4 nu) (mid-transient): error < 1 % — the spatial error of the particle operators, with the
  time-discretisation error taken out.
"""

import numpy as np
import pytest
from mps_factory import scene_dict

from mps.fluid import analytic
from runout.adapters.mps.build import build_simulation
from runout.scene.load import validate

L0 = 1e-3
GAP = 20 * L0
NU = 1e-3
U0 = 1e-3
F = 0.01


def run(kind: str, diffusion: float, t_end: float):
    case = {"kind": kind, "gap_m": GAP, "length_m": 10 * L0}
    effects = {"viscosity": {}}
    if kind == "couette":
        case["wall_speed_m_per_s"] = U0
    else:
        effects["gravity"] = {"acceleration_m_per_s2": F}
    dt = diffusion * L0 ** 2 / NU
    scene = validate(scene_dict(case, effects=effects, fluid={"density_kg_per_m3": 1000.0, "viscosity_pa_s": 1.0},
                                numerics={"l0_m": L0, "t_end_s": t_end, "dt_max_s": dt, "viscosity": "implicit"}))
    sim, _ = build_simulation(scene)
    sim.run(t_end)
    assert sim.dt == pytest.approx(dt)  # the Courant number never limited the step
    x, u = sim.particles.x[:sim.n_fluid], sim.particles.u[:sim.n_fluid]
    return sim, x[:, 1], u[:, 0], dt


def scale(kind):
    return U0 if kind == "couette" else F * GAP ** 2 / (8 * NU)


@pytest.mark.parametrize("kind", ["couette", "poiseuille"])
@pytest.mark.parametrize("diffusion", [1.0, 10.0, 100.0])
def test_against_the_series_solution(kind, diffusion):
    t_end = GAP ** 2 / NU
    sim, y, u, dt = run(kind, diffusion, t_end)
    amplitude = U0 if kind == "couette" else F
    exact = getattr(analytic, kind)(y, sim.t, GAP, amplitude, NU)
    error = np.max(np.abs(u - exact)) / scale(kind)
    print(f"{kind} D={diffusion}: L-inf error {error:.5f}")
    assert error < 0.01, f"{kind} D={diffusion}: L-inf error {error:.4f} of the velocity scale"


@pytest.mark.parametrize("kind", ["couette", "poiseuille"])
@pytest.mark.parametrize("diffusion", [1.0, 10.0, 100.0])
def test_mid_transient_against_the_backward_euler_series(kind, diffusion):
    t_end = 0.25 * GAP ** 2 / NU
    sim, y, u, dt = run(kind, diffusion, t_end)
    amplitude = U0 if kind == "couette" else F
    steps = sim.step_count
    assert steps * dt == pytest.approx(t_end)
    reference = analytic.backward_euler_series(kind, y, steps, dt, GAP, amplitude, NU)
    error = np.max(np.abs(u - reference)) / scale(kind)
    print(f"{kind} D={diffusion}: L-inf error {error:.5f} against backward Euler")
    assert error < 0.01, f"{kind} D={diffusion}: L-inf error {error:.4f} against backward Euler"
    # and the transient is really there: 5 % (Couette) to 9 % (Poiseuille) away from the steady profile
    steady = getattr(analytic, kind)(y, 1e9, GAP, amplitude, NU)
    assert np.max(np.abs(u - steady)) / scale(kind) > 0.04
