"""Cell coefficient kernel: the same interpolant as the reference bicubic kernel, status for status.

The reference, :func:`dem_terrains.sampler.bicubic_kernel` (``BicubicSampler.kernel``), sums the Keys
weights over the padded node table (with the nodata fills) at every call; :func:`bicubic_coeff_kernel`
(``BicubicSampler.fast_evaluator``, used by the point-mass step) evaluates precomputed power-basis
coefficients per cell. Tolerance: 1e-12 of the scale of each
quantity (elevation range, range / dx, range / dx^2), i.e. rounding: both are evaluations of one
polynomial per cell with different operation orders.
"""

from __future__ import annotations

import numpy as np
import pytest

from dem_terrains import BicubicSampler
from dem_terrains.sampler import bicubic_coeff_kernel, bicubic_kernel, cell_coefficients, pad_table
from dem_terrains.surface import evaluate_points

RTOL = 1e-12


def both(s, x, y):
    fast = s.fast_evaluator
    assert fast.kernel is bicubic_coeff_kernel and fast.fparams is s.fparams
    ref = evaluate_points(bicubic_kernel, s.fparams, s.table, x, y)
    got = evaluate_points(bicubic_coeff_kernel, fast.fparams, fast.table, x, y)
    return ref, got


def assert_same(s, x, y, scale):
    ref, got = both(s, x, y)
    np.testing.assert_array_equal(got.status, ref.status)
    ok = ref.status == 0
    assert np.all(np.isnan(np.asarray(got.z)[~ok]))
    dx = s.spacing_m
    for name, sc in (("z", scale), ("zx", scale / dx), ("zy", scale / dx), ("zxx", scale / dx**2),
                     ("zxy", scale / dx**2), ("zyy", scale / dx**2)):
        a, b = np.asarray(getattr(ref, name))[ok], np.asarray(getattr(got, name))[ok]
        assert np.all(np.isfinite(b)), name
        err = np.max(np.abs(a - b)) / sc if a.size else 0.0
        assert err < RTOL, f"{name}: {err:.2e} of the scale"
    return ref


def rough_dem(rng, nrows, ncols, nodata_fraction):
    z = 1500.0 + np.cumsum(rng.normal(0, 3.0, (nrows, ncols)), axis=1) + rng.normal(0, 1.0, (nrows, ncols))
    z[rng.random((nrows, ncols)) < nodata_fraction] = np.nan
    return z


def test_random_points_nodes_and_cell_borders_with_nodata():
    rng = np.random.default_rng(31)
    z = rough_dem(rng, 23, 31, 0.08)
    z[0, :4] = np.nan                                   # nodata on the grid edge and in a corner
    z[-1, -1] = np.nan
    s = BicubicSampler(z, x0_m=1000.0, y0_m=-200.0, spacing_m=5.0)
    xmin, xmax, ymin, ymax = s.bounds
    scale = float(np.nanmax(z) - np.nanmin(z))
    # random points, a little beyond the extent too (status 1)
    x = rng.uniform(xmin - 3.0, xmax + 3.0, 6000)
    y = rng.uniform(ymin - 3.0, ymax + 3.0, 6000)
    ref = assert_same(s, x, y, scale)
    assert {0, 1, 2} <= set(np.unique(ref.status).tolist())
    # exactly on nodes and on cell borders (both cells give the same value: C0; the cell choice is the same)
    gx, gy = np.meshgrid(xmin + 5.0 * np.arange(31), ymin + 5.0 * np.arange(23))
    assert_same(s, gx.ravel(), gy.ravel(), scale)
    bx = np.repeat(xmin + 5.0 * np.arange(31), 7)
    by = rng.uniform(ymin, ymax, bx.size)
    assert_same(s, bx, by, scale)
    hy = np.repeat(ymin + 5.0 * np.arange(23), 9)
    assert_same(s, rng.uniform(xmin, xmax, hy.size), hy, scale)
    # the extent edges and the tolerance band (1e-9 cells) just outside them
    eps = 1e-10 * 5.0
    ex = np.array([xmin, xmax, xmin - eps, xmax + eps, xmin - 1e-7, xmax + 1e-7, 0.5 * (xmin + xmax)] * 2)
    ey = np.array([0.5 * (ymin + ymax)] * 7 + [ymin - eps, ymax + eps, ymin, ymax, ymin - 1e-7, ymax + 1e-7, ymin])
    r = assert_same(s, ex, ey, scale)
    assert r.status[4] == 1 and r.status[5] == 1


def test_points_next_to_every_nodata_node():
    rng = np.random.default_rng(32)
    z = rough_dem(rng, 15, 17, 0.15)
    s = BicubicSampler(z, x0_m=0.0, y0_m=0.0, spacing_m=2.0)
    jj, ii = np.nonzero(np.isnan(z))
    offsets = rng.uniform(-4.0, 4.0, (jj.size * 12, 2))
    x = np.repeat(ii * 2.0, 12) + offsets[:, 0]
    y = np.repeat(jj * 2.0, 12) + offsets[:, 1]
    assert_same(s, x, y, float(np.nanmax(z) - np.nanmin(z)))


@pytest.mark.parametrize("shape", [(2, 2), (2, 5), (3, 3)])
def test_small_grids(shape):
    rng = np.random.default_rng(33)
    z = rng.normal(100.0, 2.0, shape)
    s = BicubicSampler(z, x0_m=0.0, y0_m=0.0, spacing_m=1.0)
    x = rng.uniform(-0.2, shape[1] - 0.8, 500)
    y = rng.uniform(-0.2, shape[0] - 0.8, 500)
    assert_same(s, x, y, 10.0)


def test_reproduces_biquadratic_and_bicubic_in_x_surfaces():
    """Keys reproduces quadratics exactly; the coefficient kernel too (values and derivatives)."""
    rng = np.random.default_rng(34)
    c = rng.uniform(-1, 1, 6) * np.array([1e-2, 1e-2, 1e-2, 1.0, 1.0, 100.0])
    xs, ys = 3.0 * np.arange(12), 3.0 * np.arange(9)
    X, Y = np.meshgrid(xs, ys)
    s = BicubicSampler(c[0] * X**2 + c[1] * X * Y + c[2] * Y**2 + c[3] * X + c[4] * Y + c[5],
                       x0_m=0.0, y0_m=0.0, spacing_m=3.0)
    x, y = rng.uniform(0, 33, 3000), rng.uniform(0, 24, 3000)
    got = s.fast_evaluator.evaluate(x, y)
    assert np.all(got.status == 0)
    np.testing.assert_allclose(got.z, c[0] * x**2 + c[1] * x * y + c[2] * y**2 + c[3] * x + c[4] * y + c[5],
                               rtol=0, atol=1e-11)
    np.testing.assert_allclose(got.zx, 2 * c[0] * x + c[1] * y + c[3], rtol=0, atol=1e-12)
    np.testing.assert_allclose(got.zy, c[1] * x + 2 * c[2] * y + c[4], rtol=0, atol=1e-12)
    np.testing.assert_allclose(got.zxx, 2 * c[0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(got.zxy, c[1], rtol=0, atol=1e-12)
    np.testing.assert_allclose(got.zyy, 2 * c[2], rtol=0, atol=1e-12)


def test_coefficient_table_layout():
    rng = np.random.default_rng(35)
    z = rng.normal(0.0, 1.0, (4, 6))
    z[2, 3] = np.nan
    s = BicubicSampler(z, x0_m=0.0, y0_m=0.0, spacing_m=1.0)
    table = s.fast_evaluator.table
    assert s.fast_evaluator is s.fast_evaluator                # built once
    assert table.shape == (3 * 5, 16) and table.dtype == np.float64 and table.flags.c_contiguous
    assert not table.flags.writeable
    assert table.ctypes.data % 64 == 0                 # each cell row is two whole cache lines
    np.testing.assert_array_equal(table, cell_coefficients(pad_table(z)))
    c00 = table[:, 0].reshape(3, 5)                    # the constant term is the lower-left node of the cell
    bad = np.zeros((3, 5), bool)
    bad[1:3, 2:4] = True                               # the four cells around node (i=3, j=2)
    np.testing.assert_array_equal(np.isnan(c00), bad)
    np.testing.assert_array_equal(c00[~bad], z[:3, :5][~bad])
    assert np.all(np.isnan(table[bad.ravel()]))
    assert np.all(np.isfinite(table[~bad.ravel()]))
