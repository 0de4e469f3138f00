"""Hard cases: every run ends with a reason, never with NaN or negative thickness."""

import numpy as np
import pytest

from flowcase import model
from runout.flow.testing import plane, terrain_from_array

REASONS = {"at_rest", "kinetic_energy_below_fraction", "end_time", "no_flowing_mass", "all_mass_left_the_grid",
           "time_step_collapsed"}


def check(res):
    assert res.summary["end_reason"] in REASONS
    for a in (res.peak_thickness_m, res.peak_speed_mps, res.peak_pressure_kpa, res.final_thickness_m):
        assert np.all(np.isfinite(a)) and a.min() >= 0.0
    assert abs(res.summary["mass_balance_relative_error"]) < 1e-12


def test_walls_of_60_to_80_degrees():
    n, dx = 40, 4.0
    x = np.arange(n) * dx
    z = np.where(x < 60, 400 - np.tan(np.radians(80)) * x, 400 - np.tan(np.radians(80)) * 60
                 - np.tan(np.radians(60)) * (x - 60))
    z = np.maximum(z, z.min() + 0 * x)[None, :].repeat(16, 0) + np.linspace(0, 3, 16)[:, None]
    z = np.maximum(z, 0.0)
    t = terrain_from_array(z, dx)
    h = np.zeros(z.shape)
    h[5:11, 1:4] = 2.0
    check(model(t, {"voellmy": {"mu": 0.3, "xi_m_per_s2": 1000.0}}, t_max_s=30.0).run(h.reshape(-1)))


def test_front_thinner_than_a_micrometre():
    t = terrain_from_array(plane(20, 60, 5.0, 30.0), 5.0)
    h = np.zeros((20, 60))
    h[8:12, 5:10] = 5e-7
    check(model(t, {"coulomb_friction": {"mu": 0.2}}, t_max_s=20.0).run(h.reshape(-1)))


def test_mu_above_the_slope_everywhere_nothing_moves():
    t = terrain_from_array(plane(30, 30, 5.0, 25.0) + np.random.default_rng(1).normal(0, 0.05, (30, 30)), 5.0)
    h = np.zeros((30, 30))
    h[10:20, 10:20] = 1.0
    res = model(t, {"coulomb_friction": {"mu": 1.2}}, t_max_s=10.0).run(h.reshape(-1))
    check(res)
    assert res.summary["end_reason"] == "at_rest" and res.peak_speed_mps.max() == 0.0


@pytest.mark.parametrize("xi", [100.0, 1e6])
def test_voellmy_xi_from_100_to_a_million(xi):
    t = terrain_from_array(plane(20, 60, 5.0, 30.0), 5.0)
    h = np.zeros((20, 60))
    h[6:14, 4:10] = 1.0
    res = model(t, {"voellmy": {"mu": 0.15, "xi_m_per_s2": xi}}, t_max_s=8.0).run(h.reshape(-1))
    check(res)
    vmax = res.peak_speed_mps.max()
    assert vmax < np.sqrt(2 * 9.81 * 300)           # below free fall over the whole drop


def test_release_touching_the_grid_edge_and_a_one_cell_release():
    t = terrain_from_array(plane(20, 40, 5.0, 30.0), 5.0)
    h = np.zeros((20, 40))
    h[0:5, 0:5] = 1.0                                # touches two edges
    h[15, 20] = 2.0                                  # one cell
    check(model(t, {"samosat": {"parameter_set": "small"}}, t_max_s=20.0).run(h.reshape(-1)))


def test_long_run_with_nodata_islands():
    rng = np.random.default_rng(5)
    z = plane(30, 60, 5.0, 25.0) + rng.normal(0, 0.2, (30, 60))
    nodata = np.zeros((30, 60), bool)
    nodata[10:13, 20:23] = nodata[18:20, 35:38] = True
    t = terrain_from_array(z, 5.0, nodata=nodata)
    h = np.zeros((30, 60))
    h[12:18, 3:9] = 1.5
    res = model(t, {"voellmy": {"mu": 0.35, "xi_m_per_s2": 500.0}}, t_max_s=600.0,
                stop_kinetic_energy_fraction=0.0).run(h.reshape(-1))
    check(res)
