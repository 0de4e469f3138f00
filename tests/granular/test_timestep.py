"""The automatic time step: stiffest contact mode (the rolling mode included) and fastest particle."""

from __future__ import annotations

import math

import pytest
from granular_factory import friction_effects, granular_scene

from mps.granular import materials as M
from mps.granular.timestep import choose_time_step
from runout.adapters.granular.effects import EFFECTS, fill_table, modes


def table_for(effects: dict, dimension=3):
    scene = granular_scene({"kind": "single_particle", "material": "g"}, effects, dimension=dimension)
    built = EFFECTS.build(scene.effects)
    mats = (M.Material("g", 1000.0, 1e-3),)
    return fill_table(built, M.PairTable(mats), dimension), built


def test_undamped_normal_mode_gives_the_contact_time_fraction():
    """e = 1, no friction: omega = pi / t_c for particle pairs and walls alike, dt = f t_c."""
    table, built = table_for({"contact": {"contact_time_s": 1e-3, "restitution": 1.0}})
    ts = choose_time_step(table, 3, "linear", modes(built), fraction=0.05, speed_scale=0.01)
    assert ts.dt_contact_s == pytest.approx(0.05e-3, rel=1e-12)
    assert ts.dt_s == ts.dt_contact_s
    assert ts.stiffest_mode.startswith("normal")


@pytest.mark.parametrize("beta, mode", [(0.3, "normal"), (2.0, "rolling g-wall")])
def test_rolling_mode_limits_the_step_for_large_shape_parameters(beta, mode):
    """k_r = k_n (2 beta R)^2 / 4 at a wall and I = 2/5 m R^2: omega_r^2 = 2.5 beta^2 k_n / m."""
    effects = friction_effects(e=1.0, rolling={"shape_beta": beta, "critical_angle_zeta": 1.0})
    effects["sliding_friction"]["damping_ratio"] = 0.0
    table, built = table_for(effects)
    ts = choose_time_step(table, 3, "linear", modes(built), fraction=0.05, speed_scale=0.01)
    assert ts.stiffest_mode.startswith(mode)
    if mode.startswith("rolling"):
        omega_n = math.pi / 1e-3
        assert ts.max_rate_per_s == pytest.approx(math.sqrt(2.5) * beta * omega_n, rel=1e-9)


def test_fast_particles_limit_the_step():
    table, built = table_for({"contact": {"contact_time_s": 1e-3, "restitution": 0.5}})
    ts = choose_time_step(table, 3, "linear", modes(built), fraction=0.05, speed_scale=10.0, speed_fraction=0.05)
    assert ts.dt_s == ts.dt_speed_s == pytest.approx(0.05 * 0.5e-3 / 10.0)
