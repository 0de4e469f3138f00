"""Bicubic sampler: exact on quadratics, C¹ across cell edges, status codes, agreement with analytic."""

from __future__ import annotations

import numpy as np
import pytest
from landlab import RasterModelGrid

from dem_terrains import BicubicSampler, Bowl, ParabolicValley
from dem_terrains.sampler import bicubic_kernel, pad_table
from runout.errors import InputError


def quadratic(rng):
    c = rng.uniform(-1, 1, 6) * np.array([1e-2, 1e-2, 1e-2, 1.0, 1.0, 100.0])

    def f(x, y):
        return c[0] * x * x + c[1] * x * y + c[2] * y * y + c[3] * x + c[4] * y + c[5]

    def derivs(x, y):
        return (2 * c[0] * x + c[1] * y + c[3], c[1] * x + 2 * c[2] * y + c[4], 2 * c[0], c[1], 2 * c[2])

    return f, derivs


def sampler_of(f, nrows, ncols, dx, x0, y0):
    x = x0 + dx * np.arange(ncols)
    y = y0 + dx * np.arange(nrows)
    X, Y = np.meshgrid(x, y)
    return BicubicSampler(f(X, Y), x0_m=x0, y0_m=y0, spacing_m=dx)


def test_exact_on_quadratics_up_to_the_edges():
    rng = np.random.default_rng(10)
    f, derivs = quadratic(rng)
    s = sampler_of(f, 7, 9, 2.5, 100.0, -50.0)
    xmin, xmax, ymin, ymax = s.bounds
    assert (xmin, xmax, ymin, ymax) == (100.0, 120.0, -50.0, -35.0)
    x = np.concatenate([rng.uniform(xmin, xmax, 2000), [xmin, xmax, xmin, xmax]])
    y = np.concatenate([rng.uniform(ymin, ymax, 2000), [ymin, ymin, ymax, ymax]])
    got = s.evaluate(x, y)
    assert np.all(got.status == 0)
    expected = (f(x, y), *derivs(x, y))
    for value, ref in zip(got[:6], expected):
        scale = max(np.max(np.abs(ref)), 1.0)
        np.testing.assert_allclose(value, np.broadcast_to(ref, value.shape), rtol=0, atol=1e-9 * scale)


def test_gradient_continuous_across_cell_edges():
    rng = np.random.default_rng(11)
    x = 5.0 * np.arange(12)
    X, Y = np.meshgrid(x, x)
    table = 50 * np.sin(X / 9.0) * np.cos(Y / 13.0) + rng.normal(0.0, 1.0, X.shape)
    s = BicubicSampler(table, x0_m=0.0, y0_m=0.0, spacing_m=5.0)
    eps = 1e-9
    edges = 5.0 * np.arange(1, 11)
    y = rng.uniform(1.0, 54.0, edges.size)
    left, right = s.evaluate(edges - eps, y), s.evaluate(edges + eps, y)
    below, above = s.evaluate(y, edges - eps), s.evaluate(y, edges + eps)
    for a, b in ((left, right), (below, above)):
        for k in range(3):  # z, zx, zy
            np.testing.assert_allclose(a[k], b[k], rtol=0, atol=1e-6)
        for k in range(3, 6):
            assert np.all(np.isfinite(a[k])) and np.all(np.isfinite(b[k]))
    # the second derivative does jump across an edge (C¹, not C²): a sanity check that the test can fail
    assert np.max(np.abs(left.zxx - right.zxx)) > 1e-3


def test_outside_gives_status_1_and_nan():
    s = sampler_of(lambda x, y: x + y, 4, 5, 1.0, 0.0, 0.0)
    got = s.evaluate([-0.01, 4.01, 2.0, 2.0, np.nan, 4.0], [1.0, 1.0, -0.01, 3.01, 1.0, 3.0])
    np.testing.assert_array_equal(got.status, [1, 1, 1, 1, 1, 0])
    assert np.all(np.isnan(got.z[:5])) and got.z[5] == pytest.approx(7.0)


def test_nodata_gives_status_2_and_never_nan_with_status_0():
    rng = np.random.default_rng(12)
    f, derivs = quadratic(rng)
    x = np.arange(10.0)
    X, Y = np.meshgrid(x, x)
    table = f(X, Y)
    table[5, 4] = np.nan  # node (i=4, j=5)
    s = BicubicSampler(table, x0_m=0.0, y0_m=0.0, spacing_m=1.0)
    # the four cells around the nodata node
    got = s.evaluate([3.5, 4.5, 3.5, 4.5], [4.5, 4.5, 5.5, 5.5])
    np.testing.assert_array_equal(got.status, 2)
    assert np.all(np.isnan(got.z))
    # everywhere else: valid, finite and (quadratic-preserving fill) still exact
    px, py = rng.uniform(0, 9, 5000), rng.uniform(0, 9, 5000)
    got = s.evaluate(px, py)
    in_nodata_cells = (np.abs(px - 4.0) < 1.0) & (np.abs(py - 5.0) < 1.0)
    assert np.array_equal(got.status == 2, in_nodata_cells)
    ok = got.status == 0
    for value in got[:6]:
        assert np.all(np.isfinite(value[ok]))
    np.testing.assert_allclose(got.z[ok], f(px[ok], py[ok]), atol=1e-9 * 100)
    np.testing.assert_allclose(got.zx[ok], derivs(px[ok], py[ok])[0], atol=1e-9 * 100)


def test_random_nodata_never_returns_nan_with_status_0():
    rng = np.random.default_rng(13)
    table = rng.normal(0, 10, (30, 40))
    table[rng.random(table.shape) < 0.2] = np.nan
    s = BicubicSampler(table, x0_m=0.0, y0_m=0.0, spacing_m=2.0)
    got = s.evaluate(rng.uniform(-2, 80, 20000), rng.uniform(-2, 60, 20000))
    ok = got.status == 0
    assert ok.any() and (got.status == 2).any() and (got.status == 1).any()
    for value in got[:6]:
        assert np.all(np.isfinite(value[ok]))
        assert np.all(np.isnan(value[~ok]))


def test_agrees_with_the_analytic_valley():
    v = ParabolicValley()
    s = BicubicSampler.from_grid(v.to_grid())
    rng = np.random.default_rng(14)
    x, y = rng.uniform(0, 500, 3000), rng.uniform(0, 300, 3000)
    a, b = v.evaluate(x, y), s.evaluate(x, y)
    for k in range(6):  # quadratic in y, linear in x: reproduced exactly
        np.testing.assert_allclose(b[k], a[k], rtol=0, atol=1e-9 * 1000)


def test_interpolation_accuracy_on_the_bowl():
    bowl = Bowl(spacing_m=25.0)
    s = BicubicSampler.from_grid(bowl.to_grid())
    rng = np.random.default_rng(15)
    rho, phi = rng.uniform(0, 1500, 2000), rng.uniform(0, 2 * np.pi, 2000)
    x, y = rho * np.cos(phi), rho * np.sin(phi)
    a, b = bowl.evaluate(x, y), s.evaluate(x, y)
    assert np.max(np.abs(b.z - a.z)) < 1e-3          # third-order: dx³ z''' ~ 1e-4 m
    assert np.max(np.abs(b.zx - a.zx)) < 2e-4
    assert np.max(np.abs(b.zxx - a.zxx)) < 4e-5      # vs. z_xx ~ 4e-4..8e-4 1/m


def test_kernel_and_evaluate_agree_bit_for_bit():
    rng = np.random.default_rng(16)
    table = rng.normal(0, 5, (8, 9))
    table[3, 3] = np.nan
    s = BicubicSampler(table, x0_m=10.0, y0_m=20.0, spacing_m=3.0)
    x, y = rng.uniform(5, 40, 500), rng.uniform(15, 45, 500)
    got = s.evaluate(x, y)
    assert s.kernel is bicubic_kernel
    for k in range(x.size):
        ref = bicubic_kernel(s.fparams, s.table, x[k], y[k])
        np.testing.assert_array_equal(np.array([float(a[k]) for a in got[:6]]), np.array(ref[:6]))
        assert int(got.status[k]) == ref[6]


def test_fparams_and_table_layout():
    table = np.arange(12.0).reshape(3, 4)
    s = BicubicSampler(table, x0_m=1.0, y0_m=2.0, spacing_m=0.5)
    np.testing.assert_array_equal(s.fparams[:5], [1.0, 2.0, 0.5, 4.0, 3.0])
    assert s.table.shape == (5, 6)
    np.testing.assert_array_equal(s.nodes, table)
    padded = pad_table(table)
    np.testing.assert_allclose(padded[1:-1, 0], 2 * table[:, 0] - table[:, 1] + 0 * table[:, 2])  # linear data
    assert float(s.elevation(1.0 + 0.5 * 2, 2.0 + 0.5 * 1)) == 6.0  # node (i=2, j=1)


def test_from_grid_closed_nodes_are_nodata():
    grid = RasterModelGrid((5, 6), xy_spacing=2.0, xy_of_lower_left=(10.0, 20.0))
    grid.add_field("topographic__elevation", grid.x_of_node + grid.y_of_node, at="node")
    grid.status_at_node[14] = grid.BC_NODE_IS_CLOSED  # row 2, col 2: (14, 24)
    s = BicubicSampler.from_grid(grid)
    assert int(s.evaluate(15.0, 25.0).status) == 2
    assert float(s.elevation(19.0, 27.0)) == pytest.approx(46.0, abs=1e-12)
    assert int(BicubicSampler.from_grid(grid, closed_as_nodata=False).evaluate(15.0, 25.0).status) == 0


def test_bad_input():
    with pytest.raises(InputError, match=r"shape \(1, 5\)"):
        BicubicSampler(np.zeros((1, 5)), x0_m=0.0, y0_m=0.0, spacing_m=1.0)
    with pytest.raises(InputError, match="spacing_m=0"):
        BicubicSampler(np.zeros((3, 3)), x0_m=0.0, y0_m=0.0, spacing_m=0)
    grid = RasterModelGrid((3, 3))
    with pytest.raises(InputError, match="'topographic__elevation' is not a node field"):
        BicubicSampler.from_grid(grid)
    grid = RasterModelGrid((3, 3), xy_spacing=(1.0, 2.0))
    grid.add_zeros("topographic__elevation", at="node")
    with pytest.raises(InputError, match="square cells"):
        BicubicSampler.from_grid(grid)
