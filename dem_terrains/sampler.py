r"""C¹ bicubic sampling of gridded elevations: Keys cubic convolution (Catmull-Rom, a = -1/2).

A point in cell ``(i, j)`` with local coordinates ``t = (x - x_i)/dx`` and ``v = (y - y_j)/dx`` in [0, 1] is
interpolated from the 4 x 4 stencil of nodes ``i-1..i+2``, ``j-1..j+2``:

.. math::

    z(x, y) = \sum_{m=-1}^{2} \sum_{n=-1}^{2} w_n(v)\, w_m(t)\, f_{i+m, j+n}

    w_{-1}(t) = \tfrac12(-t^3 + 2t^2 - t), \quad w_0(t) = \tfrac12(3t^3 - 5t^2 + 2), \quad
    w_1(t) = \tfrac12(-3t^3 + 4t^2 + t), \quad w_2(t) = \tfrac12(t^3 - t^2)

The derivatives use ``w'`` and ``w''`` of the same polynomials (divided by dx and dx²). The kernel is
interpolating, C¹ across cell edges (its second derivatives jump), third-order accurate and reproduces
quadratics exactly, so gradients and Hessians of a quadratic surface are exact too.
Source: R. G. Keys (1981), "Cubic convolution interpolation for digital image processing",
IEEE Trans. ASSP 29(6), 1153-1160.

Grid edges. The table is padded once, at construction, with one ring of ghost nodes filled by
quadratic-preserving extrapolation, first along x for every row, then along y for every column
(so the corner ghosts are exact for biquadratic surfaces):

.. math::

    f_{-1} = 3 f_0 - 3 f_1 + f_2, \qquad f_{n} = 3 f_{n-1} - 3 f_{n-2} + f_{n-3}

(linear, ``f_{-1} = 2 f_0 - f_1``, for a grid only 2 nodes wide or next to nodata). Quadratics are
therefore reproduced exactly up to the grid edge.

Nodata. The four corners of the cell holding the point must be valid, otherwise the point gets status 2
("in or next to nodata") and NaN values. Outer stencil nodes that are nodata are filled inside the kernel
(the table is never modified), first along x in the two inner rows, then along y in all four columns,
with the same rule: quadratic extrapolation from the three nearest nodes of the stencil line when the
opposite outer node is valid, linear extrapolation from the two inner nodes otherwise. Near nodata the
interpolant is therefore still C¹ inside a cell but only first- or second-order accurate.

Points outside the node extent (``x0 <= x <= x0 + (ncols - 1) dx`` and likewise in y, with a tolerance of
1e-9 cells) get status 1 and NaN values. Valid points (status 0) never return NaN.

``fparams`` = ``x0, y0, dx, ncols, nrows, 1/dx, tol`` (x0, y0: coordinates of node (0, 0); ncols, nrows:
node counts of the grid; tol in cells).

Two kernels evaluate the same interpolant (they agree to rounding, ~1e-15 of the elevation):

* :func:`bicubic_kernel` (the reference, :class:`BicubicSampler`'s ``kernel``) on the padded node table
  of shape ``(nrows + 2, ncols + 2)``, row 0 at the bottom (Landlab order): node (i, j) is
  ``table[j + 1, i + 1]``; NaN marks nodata. It reads 16 nodes, fills nodata and sums the Keys weights
  at every call.
* :func:`bicubic_coeff_kernel` (``BicubicSampler.fast_evaluator``, used by the point-mass step) on the
  cell coefficient table of :func:`cell_coefficients`, shape ``((nrows - 1)(ncols - 1), 16)``, built
  once: for cell (i, j) the
  16 coefficients of ``z = sum c_{4l+k} t^k s^l`` with the nodata fills already applied (NaN row: a
  nodata corner, status 2). A call reads one 64-byte-aligned 128-byte row (two cache lines) and
  evaluates z and its derivatives by Estrin's scheme (short dependency chains), with no fill branch;
  the table costs 16 times the memory of the nodes (128 bytes per cell). Along a path it is faster; for
  scattered points over a large DEM the compact node table wins (cache and TLB misses), which is why
  ``BicubicSampler.kernel`` stays the reference. Figures: docs/pointmass.md §10.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from dem_terrains._validate import as_finite, as_positive
from dem_terrains.errors import InputError
from dem_terrains.surface import SurfaceEvaluator

NAN = math.nan
#: Tolerance (in cells) of the domain test.
EDGE_TOL_CELLS = 1e-9


def _extrapolate_edges(values: np.ndarray, axis: int) -> np.ndarray:
    """Pad ``values`` with one ghost node at both ends of ``axis`` (quadratic, else linear, else NaN)."""
    v = np.moveaxis(values, axis, 0)
    n = v.shape[0]

    def ghost(f0, f1, f2):
        linear = 2.0 * f0 - f1
        if f2 is None:
            return linear
        quadratic = 3.0 * f0 - 3.0 * f1 + f2
        return np.where(np.isnan(quadratic), linear, quadratic)

    low = ghost(v[0], v[1], v[2] if n > 2 else None)
    high = ghost(v[-1], v[-2], v[-3] if n > 2 else None)
    return np.moveaxis(np.concatenate([low[None], v, high[None]], axis=0), 0, axis)


def pad_table(nodes: np.ndarray) -> np.ndarray:
    """Padded kernel table of node values of shape (nrows, ncols): shape (nrows + 2, ncols + 2).

    Ghost columns first (along x, per row), then ghost rows (along y, per column, ghosts included).
    """
    return np.ascontiguousarray(_extrapolate_edges(_extrapolate_edges(nodes, axis=1), axis=0))


@numba.njit(cache=True, inline="always")
def _fill4(f0, f1, f2, f3):
    """Fill missing (NaN) outer values of a 4-point line whose inner values f1, f2 are valid."""
    g0 = f0
    g3 = f3
    if f0 != f0:
        g0 = 2.0 * f1 - f2 if f3 != f3 else 3.0 * f1 - 3.0 * f2 + f3
    if f3 != f3:
        g3 = 2.0 * f2 - f1 if f0 != f0 else 3.0 * f2 - 3.0 * f1 + f0
    return g0, f1, f2, g3


@numba.njit(cache=True, inline="always")
def _weights(t):
    """Keys (a = -1/2) weights and their first and second derivatives at local coordinate t."""
    t2 = t * t
    t3 = t2 * t
    w0 = 0.5 * (-t3 + 2.0 * t2 - t)
    w1 = 0.5 * (3.0 * t3 - 5.0 * t2 + 2.0)
    w2 = 0.5 * (-3.0 * t3 + 4.0 * t2 + t)
    w3 = 0.5 * (t3 - t2)
    d0 = 0.5 * (-3.0 * t2 + 4.0 * t - 1.0)
    d1 = 0.5 * (9.0 * t2 - 10.0 * t)
    d2 = 0.5 * (-9.0 * t2 + 8.0 * t + 1.0)
    d3 = 0.5 * (3.0 * t2 - 2.0 * t)
    s0 = 2.0 - 3.0 * t
    s1 = 9.0 * t - 5.0
    s2 = 4.0 - 9.0 * t
    s3 = 3.0 * t - 1.0
    return w0, w1, w2, w3, d0, d1, d2, d3, s0, s1, s2, s3


@numba.njit(cache=True, inline="always")
def _row_sums(f0, f1, f2, f3, w0, w1, w2, w3, d0, d1, d2, d3, s0, s1, s2, s3):
    """Value, first and second t-derivative of one stencil row."""
    return (w0 * f0 + w1 * f1 + w2 * f2 + w3 * f3,
            d0 * f0 + d1 * f1 + d2 * f2 + d3 * f3,
            s0 * f0 + s1 * f1 + s2 * f2 + s3 * f3)


@numba.njit(cache=True, inline="always")
def _cell(u, n):
    """Cell index in [0, n - 2] and local coordinate of the scaled coordinate u."""
    i = int(math.floor(u))
    if i < 0:
        i = 0
    elif i > n - 2:
        i = n - 2
    return i, u - i


@numba.njit(cache=True, inline="always")
def _grid_coordinates(fparams, x, y):
    """Inverse spacing, node coordinates ``u, v`` of (x, y), grid shape, and whether the point lies on the
    grid (within the edge tolerance ``fparams[6]`` in node units)."""
    inv_dx = fparams[5]
    tol = fparams[6]
    ncols = int(fparams[3])
    nrows = int(fparams[4])
    u = (x - fparams[0]) * inv_dx
    v = (y - fparams[1]) * inv_dx
    inside = -tol <= u <= ncols - 1 + tol and -tol <= v <= nrows - 1 + tol
    return inv_dx, u, v, ncols, nrows, inside


@numba.njit(cache=True)
def bicubic_kernel(fparams, table, x, y):
    """Scalar bicubic kernel (protocol of :mod:`dem_terrains.surface`); see the module docstring."""
    inv_dx, u, v, ncols, nrows, inside = _grid_coordinates(fparams, x, y)
    if not inside:
        return NAN, NAN, NAN, NAN, NAN, NAN, 1
    i, t = _cell(u, ncols)
    j, s = _cell(v, nrows)
    # padded table: node (i, j) is table[j + 1, i + 1]; the stencil rows j-1..j+2 are table[j..j+3]
    a10 = table[j + 1, i]
    a11 = table[j + 1, i + 1]
    a12 = table[j + 1, i + 2]
    a13 = table[j + 1, i + 3]
    a20 = table[j + 2, i]
    a21 = table[j + 2, i + 1]
    a22 = table[j + 2, i + 2]
    a23 = table[j + 2, i + 3]
    if a11 != a11 or a12 != a12 or a21 != a21 or a22 != a22:
        return NAN, NAN, NAN, NAN, NAN, NAN, 2
    a00 = table[j, i]
    a01 = table[j, i + 1]
    a02 = table[j, i + 2]
    a03 = table[j, i + 3]
    a30 = table[j + 3, i]
    a31 = table[j + 3, i + 1]
    a32 = table[j + 3, i + 2]
    a33 = table[j + 3, i + 3]
    # fill missing outer nodes: along x in the inner rows, then along y in every column
    a10, a11, a12, a13 = _fill4(a10, a11, a12, a13)
    a20, a21, a22, a23 = _fill4(a20, a21, a22, a23)
    a00, a10, a20, a30 = _fill4(a00, a10, a20, a30)
    a01, a11, a21, a31 = _fill4(a01, a11, a21, a31)
    a02, a12, a22, a32 = _fill4(a02, a12, a22, a32)
    a03, a13, a23, a33 = _fill4(a03, a13, a23, a33)
    wx0, wx1, wx2, wx3, dx0, dx1, dx2, dx3, sx0, sx1, sx2, sx3 = _weights(t)
    wy0, wy1, wy2, wy3, dy0, dy1, dy2, dy3, sy0, sy1, sy2, sy3 = _weights(s)
    r0, p0, q0 = _row_sums(a00, a01, a02, a03, wx0, wx1, wx2, wx3, dx0, dx1, dx2, dx3, sx0, sx1, sx2, sx3)
    r1, p1, q1 = _row_sums(a10, a11, a12, a13, wx0, wx1, wx2, wx3, dx0, dx1, dx2, dx3, sx0, sx1, sx2, sx3)
    r2, p2, q2 = _row_sums(a20, a21, a22, a23, wx0, wx1, wx2, wx3, dx0, dx1, dx2, dx3, sx0, sx1, sx2, sx3)
    r3, p3, q3 = _row_sums(a30, a31, a32, a33, wx0, wx1, wx2, wx3, dx0, dx1, dx2, dx3, sx0, sx1, sx2, sx3)
    z = wy0 * r0 + wy1 * r1 + wy2 * r2 + wy3 * r3
    zx = (wy0 * p0 + wy1 * p1 + wy2 * p2 + wy3 * p3) * inv_dx
    zy = (dy0 * r0 + dy1 * r1 + dy2 * r2 + dy3 * r3) * inv_dx
    inv2 = inv_dx * inv_dx
    zxx = (wy0 * q0 + wy1 * q1 + wy2 * q2 + wy3 * q3) * inv2
    zxy = (dy0 * p0 + dy1 * p1 + dy2 * p2 + dy3 * p3) * inv2
    zyy = (sy0 * r0 + sy1 * r1 + sy2 * r2 + sy3 * r3) * inv2
    return z, zx, zy, zxx, zxy, zyy, 0


@numba.njit(cache=True, inline="always")
def _cubic_coefficients(f0, f1, f2, f3):
    """Power-basis coefficients of the Keys interpolant of a 4-point line: sum_k c_k t^k = sum_m w_m(t) f_m."""
    return (f1,
            0.5 * (f2 - f0),
            f0 - 2.5 * f1 + 2.0 * f2 - 0.5 * f3,
            0.5 * (3.0 * (f1 - f2) + f3 - f0))


@numba.njit(cache=True)
def _fill_coefficients(padded, out):
    """Coefficient table of every cell from the padded node table (see :func:`cell_coefficients`)."""
    nr = padded.shape[0] - 3
    nc = padded.shape[1] - 3
    for j in range(nr):
        for i in range(nc):
            row = out[j * nc + i]
            a11 = padded[j + 1, i + 1]
            a12 = padded[j + 1, i + 2]
            a21 = padded[j + 2, i + 1]
            a22 = padded[j + 2, i + 2]
            if a11 != a11 or a12 != a12 or a21 != a21 or a22 != a22:
                for k in range(16):
                    row[k] = NAN
                continue
            a10, a11, a12, a13 = _fill4(padded[j + 1, i], a11, a12, padded[j + 1, i + 3])
            a20, a21, a22, a23 = _fill4(padded[j + 2, i], a21, a22, padded[j + 2, i + 3])
            a00, a10, a20, a30 = _fill4(padded[j, i], a10, a20, padded[j + 3, i])
            a01, a11, a21, a31 = _fill4(padded[j, i + 1], a11, a21, padded[j + 3, i + 1])
            a02, a12, a22, a32 = _fill4(padded[j, i + 2], a12, a22, padded[j + 3, i + 2])
            a03, a13, a23, a33 = _fill4(padded[j, i + 3], a13, a23, padded[j + 3, i + 3])
            # along t (x) in each stencil row, then along s (y) for each power of t
            r00, r01, r02, r03 = _cubic_coefficients(a00, a01, a02, a03)
            r10, r11, r12, r13 = _cubic_coefficients(a10, a11, a12, a13)
            r20, r21, r22, r23 = _cubic_coefficients(a20, a21, a22, a23)
            r30, r31, r32, r33 = _cubic_coefficients(a30, a31, a32, a33)
            row[0], row[4], row[8], row[12] = _cubic_coefficients(r00, r10, r20, r30)
            row[1], row[5], row[9], row[13] = _cubic_coefficients(r01, r11, r21, r31)
            row[2], row[6], row[10], row[14] = _cubic_coefficients(r02, r12, r22, r32)
            row[3], row[7], row[11], row[15] = _cubic_coefficients(r03, r13, r23, r33)


def aligned_empty(shape) -> np.ndarray:
    """An uninitialised C-contiguous float64 array whose data starts on a 64-byte (cache-line) boundary."""
    n = int(np.prod(shape))
    raw = np.empty(n + 8)
    start = (-raw.ctypes.data % 64) // 8
    return raw[start:start + n].reshape(shape)


def cell_coefficients(padded: np.ndarray) -> np.ndarray:
    r"""Coefficient table of the bicubic interpolant, one row of 16 per cell.

    Row ``j (ncols - 1) + i`` holds, for cell ``(i, j)``, the coefficients ``c[4 l + k]`` of

    .. math::

        z(t, s) = \sum_{l=0}^{3} \sum_{k=0}^{3} c_{4l+k}\, t^k s^l

    in the local coordinates of the cell, equal to the Keys sum of :func:`bicubic_kernel` over the
    4 x 4 stencil with its nodata fills (so it is the same interpolant, to rounding). A cell with a
    nodata corner has a row of NaN. ``padded``: the table of :func:`pad_table`.
    """
    padded = np.ascontiguousarray(padded, dtype=np.float64)
    ncells = (padded.shape[0] - 3) * (padded.shape[1] - 3)
    out = aligned_empty((ncells, 16))      # 64-byte aligned rows: one cell is exactly two cache lines
    _fill_coefficients(padded, out)
    return out


@numba.njit(cache=True, inline="always")
def _cell_in(u, n):
    """:func:`_cell` for a u already inside ``[-tol, n - 1 + tol]``: truncation is the floor for u >= 0 and
    gives 0 for -1 < u < 0 (the lower clamp), so only the upper clamp is left (same i and t, fewer steps)."""
    i = min(int(u), n - 2)
    return i, u - i


@numba.njit(cache=True, inline="always")
def _coeff_eval(fparams, table, x, y):
    """Body of :func:`bicubic_coeff_kernel` (inlined into the point-mass step)."""
    inv_dx, u, v, ncols, nrows, inside = _grid_coordinates(fparams, x, y)
    if not inside:
        return NAN, NAN, NAN, NAN, NAN, NAN, 1
    i, t = _cell_in(u, ncols)
    j, s = _cell_in(v, nrows)
    k = j * (ncols - 1) + i
    c00 = table[k, 0]
    if c00 != c00:
        return NAN, NAN, NAN, NAN, NAN, NAN, 2
    # Estrin's scheme: short dependency chains (the evaluations of an RK4 step are latency-bound)
    t2 = t * t
    tt2 = 2.0 * t
    t23 = 3.0 * t2
    tt6 = 6.0 * t
    s2 = s * s
    ss2 = 2.0 * s
    s23 = 3.0 * s2
    ss6 = 6.0 * s
    # along t: value a_l, first b_l and second e_l derivative of each s-power l
    c1, c2, c3 = table[k, 1], table[k, 2], table[k, 3]
    a0 = (c00 + c1 * t) + t2 * (c2 + c3 * t)
    b0 = (c1 + c2 * tt2) + c3 * t23
    e0 = 2.0 * c2 + c3 * tt6
    c0, c1, c2, c3 = table[k, 4], table[k, 5], table[k, 6], table[k, 7]
    a1 = (c0 + c1 * t) + t2 * (c2 + c3 * t)
    b1 = (c1 + c2 * tt2) + c3 * t23
    e1 = 2.0 * c2 + c3 * tt6
    c0, c1, c2, c3 = table[k, 8], table[k, 9], table[k, 10], table[k, 11]
    a2 = (c0 + c1 * t) + t2 * (c2 + c3 * t)
    b2 = (c1 + c2 * tt2) + c3 * t23
    e2 = 2.0 * c2 + c3 * tt6
    c0, c1, c2, c3 = table[k, 12], table[k, 13], table[k, 14], table[k, 15]
    a3 = (c0 + c1 * t) + t2 * (c2 + c3 * t)
    b3 = (c1 + c2 * tt2) + c3 * t23
    e3 = 2.0 * c2 + c3 * tt6
    # along s
    z = (a0 + a1 * s) + s2 * (a2 + a3 * s)
    zs = (a1 + a2 * ss2) + a3 * s23
    zss = 2.0 * a2 + a3 * ss6
    zt = (b0 + b1 * s) + s2 * (b2 + b3 * s)
    zts = (b1 + b2 * ss2) + b3 * s23
    ztt = (e0 + e1 * s) + s2 * (e2 + e3 * s)
    inv2 = inv_dx * inv_dx
    return z, zt * inv_dx, zs * inv_dx, ztt * inv2, zts * inv2, zss * inv2, 0


@numba.njit(cache=True)
def bicubic_coeff_kernel(fparams, table, x, y):
    """Scalar bicubic kernel on the cell coefficient table (:func:`cell_coefficients`).

    Same interpolant, domain test and status codes as :func:`bicubic_kernel` (to rounding): one cell
    row of 16 coefficients is read and ``z = sum c_{4l+k} t^k s^l`` and its derivatives are evaluated
    by Estrin's scheme (plain IEEE arithmetic, no fastmath: the same bits wherever it is compiled or inlined).
    ``fparams`` as for :func:`bicubic_kernel`; ``table`` of shape ((nrows - 1)(ncols - 1), 16).
    Hot kernels inline the body through :data:`INLINE_BODIES`.
    """
    return _coeff_eval(fparams, table, x, y)


#: Inlinable bodies of terrain kernels (the point-mass step inlines them instead of calling the kernel)
INLINE_BODIES = {bicubic_coeff_kernel: _coeff_eval}


class BicubicSampler(SurfaceEvaluator):
    """Bicubic (Keys, a = -1/2) evaluator of gridded elevations with exact derivatives of the interpolant.

    Parameters
    ----------
    table : array_like of shape (nrows, ncols)
        Node elevations (m), row 0 at the bottom (Landlab order); NaN marks nodata. At least 2 x 2.
    x0_m, y0_m : float
        Coordinates of node (0, 0), the lower-left node (m).
    spacing_m : float
        Node spacing dx = dy (m), > 0.
    name : str
        Short name.

    Examples
    --------
    >>> import numpy as np
    >>> x = np.arange(4.0)
    >>> table = np.add.outer(x**2, x)          # z = y**2 + x on a 1 m grid
    >>> s = BicubicSampler(table, x0_m=0.0, y0_m=0.0, spacing_m=1.0)
    >>> [round(float(v), 12) for v in s.evaluate(1.5, 0.5)[:6]]
    [1.75, 1.0, 1.0, 0.0, 0.0, 2.0]
    """

    def __init__(self, table, *, x0_m: float, y0_m: float, spacing_m: float, name: str = "bicubic"):
        owner = type(self).__name__
        data = np.array(table, dtype=np.float64, order="C")
        if data.ndim != 2 or data.shape[0] < 2 or data.shape[1] < 2:
            raise InputError(f"{owner}: table of shape {data.shape} is not allowed; expected a 2-D array of "
                             "at least 2 x 2 nodes")
        data[~np.isfinite(data)] = np.nan
        nodes = data
        padded = pad_table(nodes)
        padded.setflags(write=False)
        x0 = as_finite(owner, "x0_m", x0_m)
        y0 = as_finite(owner, "y0_m", y0_m)
        dx = as_positive(owner, "spacing_m", spacing_m)
        nrows, ncols = nodes.shape
        self._padded = padded
        self._fast = None
        self._fparams = np.array([x0, y0, dx, ncols, nrows, 1.0 / dx, EDGE_TOL_CELLS], dtype=np.float64)
        self._fparams.setflags(write=False)
        self._bounds = (x0, x0 + (ncols - 1) * dx, y0, y0 + (nrows - 1) * dx)
        self._spacing_m = dx
        self._name = str(name)

    @classmethod
    def from_grid(cls, grid, field: str = "topographic__elevation", *, closed_as_nodata: bool = True,
                  name: str | None = None) -> "BicubicSampler":
        """Sampler of a node field of a Landlab ``RasterModelGrid``.

        Parameters
        ----------
        grid : RasterModelGrid
            Raster grid with square cells (dx == dy).
        field : str
            Node field to interpolate.
        closed_as_nodata : bool
            Treat closed nodes (``BC_NODE_IS_CLOSED``) as nodata, as well as NaN values.
        name : str, optional
            Short name (default: the field name).
        """
        owner = f"{cls.__name__}.from_grid"
        if field not in grid.at_node:
            raise InputError(f"{owner}: field {field!r} is not a node field of the grid; "
                             f"available: {sorted(grid.at_node.keys())}")
        if abs(grid.dx - grid.dy) > 1e-9 * grid.dx:
            raise InputError(f"{owner}: grid spacing dx={grid.dx:g}, dy={grid.dy:g} is not allowed; "
                             "expected square cells")
        values = np.array(grid.at_node[field], dtype=np.float64)
        if closed_as_nodata:
            values[grid.status_at_node == grid.BC_NODE_IS_CLOSED] = np.nan
        x0, y0 = (float(v) for v in grid.xy_of_lower_left)
        return cls(values.reshape(grid.shape), x0_m=x0, y0_m=y0, spacing_m=float(grid.dx),
                   name=field if name is None else name)

    @property
    def kernel(self):
        """The scalar :func:`bicubic_kernel` (on the padded node table :attr:`table`)."""
        return bicubic_kernel

    @property
    def fparams(self) -> np.ndarray:
        """Read-only ``[x0, y0, dx, ncols, nrows, 1/dx, tol]``."""
        return self._fparams

    @property
    def table(self) -> np.ndarray:
        """Read-only padded node table, shape (nrows + 2, ncols + 2), row 0 at the bottom, NaN = nodata."""
        return self._padded

    @property
    def fast_evaluator(self) -> "CellCoefficientEvaluator":
        """The same interpolant on the cell coefficient table (:func:`bicubic_coeff_kernel`), for hot loops.

        Built on first use and kept (128 bytes per cell, 16 times the node table). Faster along paths
        (the point-mass step); for scattered points over a large DEM the compact node table of
        :attr:`kernel` is faster (fewer cache and TLB misses), so :meth:`evaluate` keeps the reference.
        """
        if self._fast is None:
            self._fast = CellCoefficientEvaluator(self)
        return self._fast

    @property
    def nodes(self) -> np.ndarray:
        """Read-only view of the node elevations, shape (nrows, ncols), row 0 at the bottom."""
        return self._padded[1:-1, 1:-1]

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """``(xmin, xmax, ymin, ymax)`` of the node extent (m)."""
        return self._bounds

    @property
    def spacing_m(self) -> float:
        """Node spacing (m)."""
        return self._spacing_m

    @property
    def name(self) -> str:
        """Short name."""
        return self._name

    def __repr__(self) -> str:
        nrows, ncols = self.nodes.shape
        return (f"BicubicSampler(name={self._name!r}, shape=({nrows}, {ncols}), "
                f"x0_m={self._bounds[0]!r}, y0_m={self._bounds[2]!r}, spacing_m={self._spacing_m!r})")


class CellCoefficientEvaluator(SurfaceEvaluator):
    """Evaluator protocol of :func:`bicubic_coeff_kernel` for a :class:`BicubicSampler` (its ``fast_evaluator``).

    ``kernel``, ``fparams`` (those of the sampler), ``table`` (read-only :func:`cell_coefficients` of the
    sampler's padded table), ``bounds``, ``spacing_m`` and ``name`` as for the sampler.
    """

    def __init__(self, sampler: BicubicSampler):
        table = cell_coefficients(sampler.table)
        table.setflags(write=False)
        self._table = table
        self._sampler = sampler

    @property
    def kernel(self):
        """The scalar :func:`bicubic_coeff_kernel`."""
        return bicubic_coeff_kernel

    @property
    def fparams(self) -> np.ndarray:
        """The sampler's read-only ``fparams``."""
        return self._sampler.fparams

    @property
    def table(self) -> np.ndarray:
        """Read-only cell coefficient table, shape ((nrows - 1)(ncols - 1), 16)."""
        return self._table

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """The sampler's node extent ``(xmin, xmax, ymin, ymax)`` (m)."""
        return self._sampler.bounds

    @property
    def spacing_m(self) -> float:
        """Node spacing (m)."""
        return self._sampler.spacing_m

    @property
    def name(self) -> str:
        """Short name."""
        return self._sampler.name
