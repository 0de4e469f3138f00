"""Rolling: slip-to-roll transition, rolling resistance deceleration, the critical slope (physics.md §3).

Closed forms (Coulomb friction mu at the floor, no slip after t*):
sphere t* = 2 v0 / (7 mu g), then v = 5/7 v0; disk t* = v0 / (3 mu g), then v = 2/3 v0. With rolling
resistance the rolling grain decelerates at (5/7) mu_r g (sphere) or (2/3) mu_r g (disk), and a grain
that cannot slide rests on a slope iff tan(theta) <= mu_r = zeta beta / 2 (3-D) or / 3 (2-D).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from granular_factory import friction_effects, granular_scene

from runout.adapters.granular.simulation import Simulation

G = 9.81
V0 = 0.1
MU = 0.3
SHAPE = {3: (2.0 / 7.0, 5.0 / 7.0), 2: (1.0 / 3.0, 2.0 / 3.0)}  # t* mu g / v0, v_roll / v0


def roll(dimension: int, rolling=None, t_end=0.07):
    """(t, v, omega * lever) of a grain launched along the floor without spin."""
    scene = granular_scene({"kind": "single_particle", "material": "g", "speed_along_slope_m_per_s": V0},
                           friction_effects(mu=MU, rolling=rolling), dimension=dimension,
                           numerics={"t_end_s": t_end, "time_step_fraction": 0.02})
    sim = Simulation(scene)
    rows = []
    while sim.steps < sim.total_steps:
        sim.advance(5)
        p = sim.solver.p
        spin = p.w[0, 1] if dimension == 3 else -p.w[0, 2]
        lever = p.x[0, dimension - 1]          # centre to contact point: R minus the overlap
        rows.append((sim.solver.time, p.v[0, 0], spin * lever))
    return np.array(rows)


@pytest.mark.parametrize("dimension", [3, 2])
def test_slip_to_roll_without_rolling_resistance(dimension):
    t_factor, v_factor = SHAPE[dimension]
    t_star = t_factor * V0 / (MU * G)
    data = roll(dimension)
    t, v, rim = data.T
    slip = v - rim
    sliding = (t > 0.2 * t_star) & (t < 0.8 * t_star)
    slope, intercept = np.polyfit(t[sliding], slip[sliding], 1)
    assert -intercept / slope == pytest.approx(t_star, rel=1e-2)       # slip reaches 0 at t*
    rolling = t > 1.5 * t_star
    assert np.max(np.abs(slip[rolling])) < 1e-3 * V0                    # then it rolls without slip
    assert np.mean(v[rolling]) == pytest.approx(v_factor * V0, rel=3e-3)
    # ... and keeps rolling: the energy does not decay without rolling resistance
    assert v[-1] == pytest.approx(v[rolling][0], rel=1e-3)


@pytest.mark.parametrize("dimension", [3, 2])
def test_rolling_resistance_decelerates_a_rolling_grain(dimension):
    t_factor, v_factor = SHAPE[dimension]
    t_star = t_factor * V0 / (MU * G)
    beta, zeta = 0.5, 0.2
    mu_r = zeta * beta / (2.0 if dimension == 3 else 3.0)
    data = roll(dimension, rolling={"shape_beta": beta, "critical_angle_zeta": zeta})
    t, v, rim = data.T
    window = (t > 2 * t_star) & (t < 6 * t_star)
    assert np.max(np.abs((v - rim)[window])) < 1e-3 * V0                # rolling, not sliding
    decel = -np.polyfit(t[window], v[window], 1)[0]
    assert decel == pytest.approx(v_factor * mu_r * G, rel=2e-2)


def rest_displacement(dimension: int, zeta: float, tan_ratio: float, beta: float = 0.5) -> float:
    """Displacement (in radii) after 0.15 s of a grain that cannot slide, on tan(theta) = ratio * mu_r."""
    mu_r = zeta * beta / (2.0 if dimension == 3 else 3.0)
    slope = math.degrees(math.atan(tan_ratio * mu_r))
    scene = granular_scene({"kind": "single_particle", "material": "g", "slope_deg": slope},
                           friction_effects(mu=1.0, rolling={"shape_beta": beta, "critical_angle_zeta": zeta}),
                           dimension=dimension, numerics={"t_end_s": 0.15})
    sim = Simulation(scene)
    sim.advance(sim.main_steps)
    return float(sim.displacement()[0] / 0.5e-3)


@pytest.mark.parametrize("dimension", [3, 2])
@pytest.mark.parametrize("zeta", [0.6, 1.2])
def test_critical_slope_brackets_mu_r(dimension, zeta):
    """Below tan(theta) = mu_r (5 % margin) the grain stays; above it rolls away. The threshold moves
    linearly with zeta (two zeta values bracket their own mu_r)."""
    below = rest_displacement(dimension, zeta, 0.95)
    above = rest_displacement(dimension, zeta, 1.05)
    assert below < 0.1                 # elastic creep of the springs only
    assert above > 0.5                 # (5/7) g cos(theta) (tan - mu_r) t^2 / 2 is about 1 radius


def test_mu_r_input_fixes_zeta_for_each_pair():
    """mu_r = zeta beta / 2 (3-D) or / 3 (2-D); a pair that overrides beta keeps the scene's mu_r."""
    from mps.granular import materials as M

    effects = friction_effects(rolling={"shape_beta": 0.5, "mu_r": 0.1,
                                        "pairs": {"g-wall": {"shape_beta": 2.0}}})
    for dimension, factor in ((3, 0.5), (2, 1.0 / 3.0)):
        scene = granular_scene({"kind": "single_particle", "material": "g"}, effects, dimension=dimension)
        sim = Simulation(scene)
        table = sim.table
        gg, gw = table.values[0, 0], table.values[0, table.wall_index]
        assert factor * gg[M.ZETA] * gg[M.BETA] == pytest.approx(0.1)
        assert gw[M.BETA] == 2.0 and factor * gw[M.ZETA] * gw[M.BETA] == pytest.approx(0.1)


def test_twisting_resistance_stops_a_spinning_sphere():
    """A sphere spinning about the floor normal: without twisting resistance nothing resists (point
    contact); with it the spin decays at the yield rate mu_tw F_n rbar / I = 5 mu_tw g / R (rbar = 2R)."""
    spin0, mu_tw, radius = 20.0, 0.02, 0.5e-3
    rates = {}
    for twisting in (False, True):
        effects = friction_effects(mu=0.5, rolling={"shape_beta": 0.5, "critical_angle_zeta": 0.5})
        if twisting:
            effects["twisting_resistance"] = {"mu_twist": mu_tw}
        scene = granular_scene({"kind": "single_particle", "material": "g"}, effects,
                               numerics={"t_end_s": 0.006})
        sim = Simulation(scene)
        sim.solver.p.w[0] = (0.0, 0.0, spin0)
        sim.solver.recompute_forces()
        sim.advance(int(0.001 / sim.dt))
        t0, w0 = sim.solver.time, sim.solver.p.w[0, 2]
        sim.advance(sim.total_steps - sim.steps)
        rates[twisting] = (w0 - sim.solver.p.w[0, 2]) / (sim.solver.time - t0)
        if twisting:
            assert sim.solver.energies()["dissipated_twisting_J"] > 0.0
    assert abs(rates[False]) < 1e-9
    assert rates[True] == pytest.approx(5 * mu_tw * G / radius, rel=1e-2)
