"""Particles on a terrain height field (a Landlab grid window through runout.scene.terrain)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from runout.adapters.granular.simulation import Simulation
from runout.scene.load import load_scene, validate


def test_grains_slide_down_an_inclined_terrain_at_the_coulomb_rate():
    """Grains that cannot roll (huge rolling resistance) slide on a 30 degree plane terrain with
    a = g (sin 30 - mu cos 30) along the fall line (within 2 %), and stay on the surface."""
    mu = 0.3
    scene = validate({
        "model": "granular",
        "terrain": {"kind": "inclined_plane", "length_m": 200.0, "width_m": 40.0, "slope_deg": 30.0,
                    "spacing_m": 10.0, "z0_m": 100.0},
        "case": {"kind": "terrain", "material": "g", "window_m": [0.0, 200.0, -20.0, 20.0],
                 "release_m": [20.0, 21.2, -0.6, 0.6], "release_thickness_m": 1.2},
        "materials": {"g": {"diameter_m": 1.0, "density_kg_per_m3": 300.0}},
        "effects": {"contact": {"contact_time_s": 0.01, "restitution": 0.3}, "sliding_friction": {"mu": mu},
                    "rolling_resistance": {"shape_beta": 1.0, "mu_r": 5.0}, "gravity": {}},
        "numerics": {"t_end_s": 1.0},
    })
    sim = Simulation(scene)
    assert sim.solver.runner.names[3] == "terrain"
    p = sim.solver.p
    assert p.n == 1
    sim.advance(int(0.3 / sim.dt))
    t0, v0 = sim.solver.time, p.v[0].copy()
    sim.advance(sim.total_steps - sim.steps)
    t1, v1 = sim.solver.time, p.v[0].copy()
    theta = math.radians(30.0)
    fall_line = np.array([math.cos(theta), 0.0, -math.sin(theta)])
    accel = (v1 - v0) @ fall_line / (t1 - t0)
    assert accel == pytest.approx(9.81 * (math.sin(theta) - mu * math.cos(theta)), rel=2e-2)
    height = (p.x[0, 2] - (100.0 - p.x[0, 0] * math.tan(theta))) * math.cos(theta)
    assert height == pytest.approx(0.5, abs=0.01)          # centre one radius above the surface


def test_embedded_terrain_scene_builds():
    scene = load_scene("granular_terrain").with_values({"numerics.t_end_s": 0.05})
    sim = Simulation(scene)
    assert sim.solver.p.n > 1000
    sim.advance(sim.total_steps)
    assert np.isfinite(sim.solver.p.x).all()
    assert sim.solver.runner.effect_calls()["rolling_resistance"] == sim.total_steps
