r"""Parabolic valley (Shiozawa 2015, eq. 6), optionally ending in a flat run-out.

.. math::

    z(x, y) = z_0 - (x - x_{min}) \tan a + \frac{b}{2} (y - y_c)^2, \qquad
    z_0 = z_{outlet} + L \tan a

for ``x`` down-valley in ``[xmin, xmin + L]`` and ``y`` across in ``[ymin, ymin + W]`` with the valley line
``y_c = ymin + W / 2``. The curvature of the cross-section at the bottom is exactly ``b`` (``z_yy = b``);
the thalweg drops ``L tan a`` (288.675 m for the paper's L = 500 m, a = 30°) and the walls rise
``b W^2 / 8`` (450 m for W = 300 m, b = 0.04 1/m). Exact derivatives:
``z_x = -tan a``, ``z_y = b (y - y_c)``, ``z_xx = z_xy = 0``, ``z_yy = b``.

Optional run-out: for ``x > xmin + L`` (up to ``xmin + L + runout_length_m``) the along-valley slope ends,
``z = z_outlet + (b/2)(y - y_c)^2`` and ``z_x = 0``. The surface has a kink at ``x = xmin + L``: ``z_x``
jumps from ``-tan a`` to 0 and ``z_xx`` (a Dirac delta there) is reported as 0 on both sides. Points
exactly on the kink take the slope side.

Source: physics.md §1.1 (paper eq. 6, reconstructed with the curvature b/2 so that z_yy = b).

``fparams[5:]`` = ``z0, tan a, b, y_c, x_break`` (x_break = xmin + L).
"""

from __future__ import annotations

import math

import numba

from dem_terrains._validate import as_finite, as_in_range, as_non_negative, as_positive, whole_cells
from dem_terrains.analytic.base import P0, AnalyticSurface, outside, outside_result


@numba.njit(cache=True)
def parabolic_valley_kernel(fparams, table, x, y):
    """Scalar kernel of :class:`ParabolicValley` (protocol of :mod:`dem_terrains.surface`)."""
    if outside(fparams, x, y):
        return outside_result()
    z0 = fparams[P0]
    tan_a = fparams[P0 + 1]
    b = fparams[P0 + 2]
    yc = fparams[P0 + 3]
    x_break = fparams[P0 + 4]
    d = y - yc
    if x <= x_break:
        z = z0 - (x - fparams[0]) * tan_a + 0.5 * b * d * d
        zx = -tan_a
    else:
        z = z0 - (x_break - fparams[0]) * tan_a + 0.5 * b * d * d
        zx = 0.0
    return z, zx, b * d, 0.0, 0.0, b, 0


class ParabolicValley(AnalyticSurface):
    r"""Parabolic valley of paper eq. 6 (see the module docstring for the formula).

    Parameters
    ----------
    length_m : float
        Length L of the sloping valley along x (m), > 0.
    width_m : float
        Width W across the valley (m), > 0; the valley line is at ``ymin + W/2``.
    slope_deg : float
        Along-valley slope angle a (degrees), 0 <= a < 90.
    curvature_per_m : float
        Cross-section curvature b at the bottom (1/m), >= 0.
    spacing_m : float
        Default grid spacing (m); L, W and the run-out must be whole numbers of cells.
    z_outlet_m : float
        Elevation of the valley bottom at ``x = xmin + L`` (m).
    runout_length_m : float
        Length of a flat run-out beyond the outlet (m), >= 0 (0: none).
    xmin_m, ymin_m : float
        Lower-left corner of the domain (m).

    Examples
    --------
    >>> v = ParabolicValley(length_m=500, width_m=300, slope_deg=30, curvature_per_m=0.04)
    >>> round(float(v.elevation(0.0, 150.0) - v.elevation(500.0, 150.0)), 3)
    288.675
    >>> float(v.elevation(500.0, 0.0))
    450.0
    """

    def __init__(self, *, length_m: float = 500.0, width_m: float = 300.0, slope_deg: float = 30.0,
                 curvature_per_m: float = 0.04, spacing_m: float = 10.0, z_outlet_m: float = 0.0,
                 runout_length_m: float = 0.0, xmin_m: float = 0.0, ymin_m: float = 0.0):
        owner = type(self).__name__
        length = as_positive(owner, "length_m", length_m)
        width = as_positive(owner, "width_m", width_m)
        slope = as_in_range(owner, "slope_deg", slope_deg, 0.0, 90.0, closed_low=True)
        b = as_non_negative(owner, "curvature_per_m", curvature_per_m)
        z_out = as_finite(owner, "z_outlet_m", z_outlet_m)
        runout = as_non_negative(owner, "runout_length_m", runout_length_m)
        xmin = as_finite(owner, "xmin_m", xmin_m)
        ymin = as_finite(owner, "ymin_m", ymin_m)
        dx = as_positive(owner, "spacing_m", spacing_m)
        if runout > 0.0:
            whole_cells(owner, "runout_length_m", runout, dx)
        tan_a = math.tan(math.radians(slope))
        settings = dict(length_m=length, width_m=width, slope_deg=slope, curvature_per_m=b, spacing_m=dx,
                        z_outlet_m=z_out, runout_length_m=runout, xmin_m=xmin, ymin_m=ymin)
        self._setup(name="parabolic_valley", kernel=parabolic_valley_kernel, xmin_m=xmin, ymin_m=ymin,
                    length_m=length + runout, width_m=width, spacing_m=dx,
                    formula=[z_out + length * tan_a, tan_a, b, ymin + 0.5 * width, xmin + length],
                    settings=settings)
