"""Collective behaviour: the two-layer slope of the paper (Fig. 7/9) and the angle of repose."""

from __future__ import annotations

import numpy as np
import pytest
from granular_factory import friction_effects, granular_scene

from mps.granular.measure import repose_angle
from runout.adapters.granular.simulation import Simulation
from runout.scene.load import load_scene


def test_rolling_resistance_keeps_the_settled_layer_on_the_slope():
    """The embedded rolling_check scene (the paper's box, 30 degrees) coarsened to 2 mm spheres
    (2.4e3 instead of 2e4, time step 1/12.5 of the shortest contact time): at 0.2 s the settled layer
    stays (median displacement below half a diameter) while the new snow slides over it; without
    rolling resistance the whole settled layer is on the move already at 0.1 s."""
    scene = load_scene("rolling_check").with_values({"materials.settled.diameter_m": 0.002,
                                                      "materials.new.diameter_m": 0.002,
                                                      "case.settle_time_s": 0.02,
                                                      "numerics.time_step_fraction": 0.08})
    with_rr = Simulation(scene)
    with_rr.advance(with_rr.total_steps)
    assert with_rr.solver.time == pytest.approx(0.2, abs=with_rr.dt)
    figures = with_rr.layer_figures()
    assert figures["settled"]["median_displacement_diameters"] < 0.5
    assert figures["new"]["median_displacement_diameters"] > 3.0
    without = Simulation(scene.with_values({"numerics.t_end_s": 0.1}), drop_effects=("rolling_resistance",))
    without.advance(without.total_steps)
    figures = without.layer_figures()
    assert figures["settled"]["fraction_moved_over_half_diameter"] > 0.9
    assert figures["settled"]["median_displacement_diameters"] > 3.0


def pile_angle(beta: float, seed: int) -> tuple[float, float]:
    """Pile angle (degrees) after a 12 mm x 12 mm column of ~180 disks collapsed for 0.3 s, and the
    fraction of grains still faster than 1 mm/s."""
    rolling = {"shape_beta": beta, "critical_angle_zeta": 1.0}
    scene = granular_scene({"kind": "repose", "material": "g", "column_width_m": 0.012, "column_height_m": 0.012},
                           friction_effects(mu=0.5, tc=5e-4, e=0.3, rolling=rolling), dimension=2,
                           materials={"g": {"diameter_m": 1e-3, "density_kg_per_m3": 400.0, "diameter_spread": 0.1}},
                           numerics={"t_end_s": 0.3}, seed=seed)
    sim = Simulation(scene)
    sim.advance(sim.main_steps)
    p = sim.solver.p
    return repose_angle(p.x, p.radius, 2), float(np.mean(np.linalg.norm(p.v, axis=1) > 1e-3))


def test_angle_of_repose_rises_with_the_shape_parameter():
    """2-D piles at fixed friction (mu = 0.5, zeta = 1): steeper with larger beta. The angle after a
    collapse on a smooth floor scatters by about 3 degrees between packings, so two seeds are
    averaged and each step in beta must raise the mean by 2 degrees."""
    means = []
    for beta in (0.25, 0.5, 1.0):
        runs = [pile_angle(beta, seed) for seed in (1, 2)]
        assert all(moving < 0.1 for _, moving in runs)       # the piles have come to rest
        means.append(float(np.mean([angle for angle, _ in runs])))
    assert means[0] + 2.0 < means[1] and means[1] + 2.0 < means[2], means
    assert 3.0 < means[0] and means[2] < 45.0, means
