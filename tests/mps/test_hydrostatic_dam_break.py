"""Hydrostatic tank and 2-D dam break (benchmarks.md, MPS)."""

import numpy as np
import pytest
from mps_factory import scene_dict

from mps.fluid import analytic
from runout.adapters.mps.build import build_simulation
from runout.scene.load import load_scene, validate

WATER = {"density_kg_per_m3": 1000.0, "viscosity_pa_s": 1e-3}
EFFECTS = {"gravity": {}, "pressure": {}, "viscosity": {}, "collision": {}}


def test_hydrostatic_mean_bottom_pressure_within_two_percent():
    """0.2 m of water, l0 = 1 cm, 1 s: time-averaged bottom pressure / rho g (H - y) within 2 %.

    Reported (printed): the oscillation (standard deviation / mean of the bottom pressure; baseline MPS
    is known for ~30 % instantaneous noise) and the volume drift, from the height of the centre of mass
    (H/2 for the incompressible column: a 1 % volume loss lowers it by 1 % of H/2).
    """
    H, l0 = 0.2, 0.01
    scene = validate(scene_dict({"kind": "hydrostatic", "tank_width_m": 0.2, "water_depth_m": H},
                                effects=EFFECTS, fluid=WATER,
                                numerics={"l0_m": l0, "t_end_s": 1.0, "dt_max_s": 1e-3}))
    sim, _ = build_simulation(scene)
    p = sim.particles
    bottom = np.flatnonzero(p.x[:sim.n_fluid, 1] < l0)
    ref = analytic.hydrostatic_pressure(p.x[bottom, 1], H, 1000.0).mean()
    history, heights = [], []
    sim.run(1.0, lambda s, dt: (history.append(s.particles.p[bottom].mean()),
                                heights.append(s.particles.x[:s.n_fluid, 1].mean())))
    history = np.array(history[len(history) // 2:])
    ratio = history.mean() / ref
    oscillation = history.std() / history.mean()
    drift = (np.mean(heights[len(heights) // 2:]) - H / 2) / (H / 2)
    print(f"hydrostatic: mean bottom p / rho g (H - y) = {ratio:.4f}, oscillation {oscillation:.3f}, "
          f"volume drift {drift:+.4f}")
    assert abs(ratio - 1) < 0.02
    assert oscillation < 0.3
    assert abs(drift) < 0.03
    assert sim.totals["collisions"] < 0.01 * sim.step_count * sim.n_fluid  # a safety net, rarely used


def front_history(l0: float):
    scene = load_scene("dam_break").with_values({"numerics.l0_m": l0, "numerics.t_end_s": 0.34,
                                                "output.figures": False, "output.frames": False})
    sim, _ = build_simulation(scene)
    a = scene.case.column_width_m
    T, Z = [0.0], [sim.front_position() / a]
    sim.run(scene.numerics.t_end_s, lambda s, dt: (T.append(s.t * np.sqrt(2 * 9.81 / a)),
                                                 Z.append(s.front_position() / a)))
    return np.array(T), np.array(Z), sim


@pytest.fixture(scope="module")
def fronts():
    return {n: front_history(0.146 / n) for n in (10, 20)}


def test_dam_break_front_against_koshizuka_oka_and_martin_moyce(fronts):
    """a/l0 = 20: within 10 % of Koshizuka & Oka's MPS for T <= 2.5; ahead of Martin & Moyce's
    experiment (gate-opening lag) by less than 25 % for 1 <= T <= 2.5 and never behind by more than 5 %."""
    T, Z, sim = fronts[20]
    ko = analytic.KOSHIZUKA_OKA_MPS
    ko = ko[ko[:, 0] <= 2.5]
    ours = np.interp(ko[:, 0], T, Z)
    rel = (ours - ko[:, 1]) / ko[:, 1]
    print("dam break a/l0 = 20, relative difference to K&O MPS:", np.round(rel, 3))
    assert np.max(np.abs(rel)) < 0.10
    mm = analytic.MARTIN_MOYCE_FRONT
    mm = mm[(mm[:, 0] >= 1.0) & (mm[:, 0] <= 2.5)]
    ahead = (np.interp(mm[:, 0], T, Z) - mm[:, 1]) / mm[:, 1]
    print("relative lead over Martin & Moyce:", np.round(ahead, 3))
    assert np.all(ahead < 0.25) and np.all(ahead > -0.05)


def test_dam_break_two_spacings_converge(fronts):
    """The fronts at a/l0 = 10 and 20 agree within 0.2 a (5 % of the tank length 4a) for T <= 2.5."""
    (T1, Z1, _), (T2, Z2, _) = fronts[10], fronts[20]
    grid = np.linspace(0.3, 2.5, 23)
    diff = np.abs(np.interp(grid, T1, Z1) - np.interp(grid, T2, Z2))
    print(f"dam break: largest front difference a/l0 = 10 vs 20: {diff.max():.3f} a")
    assert diff.max() < 0.2
