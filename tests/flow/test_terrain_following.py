"""Moving layers feel the bed as the gravity of their cell's surface (docs/flow.md, Numerics): a thin layer
reaches its steady speed on a coarse grid, and a channel oblique to the grid runs as one along it."""

import math

import numpy as np

from flowcase import model
from runout.flow.testing import plane, terrain_from_array


def test_thin_layer_on_a_plane_reaches_the_voellmy_steady_speed():
    # 0.1 m on a 30-degree plane, 5 m cells (a bed step of 2.9 m per cell, 29 times the layer), Voellmy
    # mu 0.2, xi 1000: U = sqrt(xi h (sin - mu cos)) = 5.72 m/s. Measured 100.0 %; 86 % with the friction
    # linearised at the accelerated speed (1 / (1 + dt b |U|)), 82 % reported before that at 400 s.
    dx, h0, mu, xi = 5.0, 0.1, 0.2, 1000.0
    nc = 300
    t = terrain_from_array(plane(5, nc, dx, 30.0), dx)
    x = np.arange(nc) * dx
    rel = np.tile(np.where((x > 100) & (x < 1000), h0, 0.0), (5, 1)).reshape(-1)
    res = model(t, {"voellmy": {"mu": mu, "xi_m_per_s2": xi}}, t_max_s=30.0,
                stop_kinetic_energy_fraction=0.0).run(rel)
    steady = math.sqrt(xi * h0 * (math.sin(math.radians(30.0)) - mu * math.cos(math.radians(30.0))))
    speed = res.final_speed_mps.reshape(5, nc)[2, nc // 2]
    assert abs(speed / steady - 1) < 0.01


def v_channel_front(angle_deg):
    """Front (m along the channel) after 40 s in a straight V channel (32-degree thalweg, 30-degree walls)
    at ``angle_deg`` to the grid, 5 m cells, samosAT small, a 2 m release."""
    dx, n = 5.0, 260
    y, x = np.mgrid[0:n, 0:n] * dx
    a = math.radians(angle_deg)
    along = (x - 100) * math.cos(a) + (y - 100) * math.sin(a)
    across = -(x - 100) * math.sin(a) + (y - 100) * math.cos(a)
    z = 2000 - math.tan(math.radians(32)) * along + math.tan(math.radians(30)) * np.abs(across)
    rel = np.where((along > 0) & (along < 60) & (np.abs(across) < 20), 2.0, 0.0).reshape(-1)
    res = model(terrain_from_array(z, dx), {"samosat": {"parameter_set": "small"}}, t_max_s=40.0,
                stop_kinetic_energy_fraction=0.0).run(rel)
    return along.reshape(-1)[res.final_thickness_m > 0.01].max()


def test_a_channel_at_45_degrees_to_the_grid_runs_as_one_along_it():
    # measured: 817 m at 45 degrees, 875 m along the grid (with the bed as reconstructed face steps for
    # moving layers too: 562 m and 1195 m, the oblique channel a staircase of banks that dammed its flow)
    along, oblique = v_channel_front(0.0), v_channel_front(45.0)
    assert abs(oblique / along - 1) < 0.12
