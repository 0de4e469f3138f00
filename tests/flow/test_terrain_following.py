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


def v_channel_front(angle_deg, curvature=False):
    """Front (m along the channel) after 40 s in a straight V channel (32-degree thalweg, 30-degree walls)
    at ``angle_deg`` to the grid, 5 m cells, samosAT small (with the ``curvature`` effect if asked), a 2 m
    release."""
    dx, n = 5.0, 260
    y, x = np.mgrid[0:n, 0:n] * dx
    a = math.radians(angle_deg)
    along = (x - 100) * math.cos(a) + (y - 100) * math.sin(a)
    across = -(x - 100) * math.sin(a) + (y - 100) * math.cos(a)
    z = 2000 - math.tan(math.radians(32)) * along + math.tan(math.radians(30)) * np.abs(across)
    rel = np.where((along > 0) & (along < 60) & (np.abs(across) < 20), 2.0, 0.0).reshape(-1)
    effects = {"samosat": {"parameter_set": "small"}, **({"curvature": {}} if curvature else {})}
    res = model(terrain_from_array(z, dx), effects, t_max_s=40.0, stop_kinetic_energy_fraction=0.0).run(rel)
    return along.reshape(-1)[res.final_thickness_m > 0.01].max()


def test_a_channel_at_45_degrees_to_the_grid_runs_as_one_along_it():
    # measured: 817 m at 45 degrees, 875 m along the grid (with the bed as reconstructed face steps for
    # moving layers too: 562 m and 1195 m, the oblique channel a staircase of banks that dammed its flow)
    along, oblique = v_channel_front(0.0), v_channel_front(45.0)
    assert abs(oblique / along - 1) < 0.12


def test_the_centrifugal_term_does_not_depend_on_the_channel_direction():
    # measured: 875 m along the grid, 817 m at 45 degrees with the directional second differences; with
    # the bicubic surface's Hessian 590 m at 45 degrees (its cross curvature leaked into the direction
    # along the oblique gully: 0.25 1/m on the thalweg, ten times g in the normal stress at 20 m/s)
    along, oblique = v_channel_front(0.0, curvature=True), v_channel_front(45.0, curvature=True)
    assert abs(oblique / along - 1) < 0.12


def _geometry(z, dx):
    from runout.flow import kernels as K
    from runout.flow.geometry import cell_geometry

    geo, _ = cell_geometry(terrain_from_array(z, dx))
    return K, geo


def test_bed_hessian_of_a_quadratic_bed_is_exact():
    # z = a x^2 + b x y + c y^2: Hessian (2a, b; b, 2c) at every inner node, both diagonal quadrants,
    # to round-off (the three-point differences are exact for quadratics)
    dx, n = 5.0, 24
    y, x = np.mgrid[0:n, 0:n] * dx
    a, b, c = 2e-3, -1.5e-3, 0.8e-3
    K, geo = _geometry(1000.0 + a * x * x + b * x * y + c * y * y, dx)
    inner = (slice(2, -2), slice(2, -2))
    np.testing.assert_allclose(geo[K.G_HXX][inner], 2 * a, atol=1e-9)
    np.testing.assert_allclose(geo[K.G_HYY][inner], 2 * c, atol=1e-9)
    np.testing.assert_allclose(geo[K.G_HXY][inner], b, atol=1e-9)
    np.testing.assert_allclose(geo[K.G_HXYM][inner], b, atol=1e-9)


def test_no_curvature_along_the_thalweg_of_an_oblique_v_gully():
    # a straight V (30-degree walls) along the grid diagonal: along (1, 1)/sqrt(2) the bed is a straight
    # line on the thalweg, so u.Hz.u / |u|^2 = (hxx + 2 hxy + hyy) / 2 = 0 there (to round-off)
    dx, n = 5.0, 40
    y, x = np.mgrid[0:n, 0:n] * dx
    across = (y - x) / math.sqrt(2.0)
    K, geo = _geometry(2000.0 - 0.3 * (x + y) + math.tan(math.radians(30)) * np.abs(across), dx)
    k = np.arange(3, n - 3)
    kappa = 0.5 * (geo[K.G_HXX, k, k] + 2.0 * geo[K.G_HXY, k, k] + geo[K.G_HYY, k, k])
    assert np.abs(kappa).max() < 1e-9
