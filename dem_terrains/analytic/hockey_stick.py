r"""Hockey stick: constant slope, circular transition, flat run-out (AvaFrame's idealised topography).

With ``u = x - xmin``, slope α from ``z0`` at ``u = 0`` and a transition arc of radius r:

.. math::

    x_1 = \frac{z_0}{\tan\alpha}, \quad \beta = \frac{180° - \alpha}{2}, \quad
    x_c = \frac{r}{\tan\beta}, \quad y_c = x_c \cos\alpha

    z = z_0 - u \tan\alpha \quad (u < x_1 - y_c), \qquad
    z = r - \sqrt{r^2 - (x_1 + x_c - u)^2} \quad (x_1 - y_c \le u < x_1 + x_c), \qquad
    z = 0 \quad (u \ge x_1 + x_c)

``x_1`` is where the slope line meets z = 0; the arc, centred at ``(x_1 + x_c, r)``, touches the slope at
``u = x_1 - y_c`` and the flat at ``u = x_1 + x_c``. The surface is C¹ at both joints
(``x_c = r tan(α/2)``, so ``x_c (1 + cos α) = r sin α``); the curvature jumps there
(``z_xx = r^2 / (r^2 - w^2)^{3/2}`` on the arc with ``w = x_1 + x_c - u``, 0 elsewhere).
z does not depend on y. AvaFrame's defaults: z0 = 2200 m, α = 34°, r = 200 m.

Source: physics.md §1.2; AvaFrame ``in3Utils/generateTopo.py: hockey()``.

``fparams[5:]`` = ``z0, tan α, r, x_1, x_c, y_c``.
"""

from __future__ import annotations

import math

import numba

from dem_terrains._validate import as_finite, as_in_range, as_positive
from dem_terrains.analytic.base import P0, AnalyticSurface, outside, outside_result
from dem_terrains.errors import InputError


@numba.njit(cache=True)
def hockey_stick_kernel(fparams, table, x, y):
    """Scalar kernel of :class:`HockeyStick` (protocol of :mod:`dem_terrains.surface`)."""
    if outside(fparams, x, y):
        return outside_result()
    z0 = fparams[P0]
    tan_a = fparams[P0 + 1]
    r = fparams[P0 + 2]
    x1 = fparams[P0 + 3]
    xc = fparams[P0 + 4]
    yc = fparams[P0 + 5]
    u = x - fparams[0]
    if u < x1 - yc:
        return z0 - u * tan_a, -tan_a, 0.0, 0.0, 0.0, 0.0, 0
    if u < x1 + xc:
        w = x1 + xc - u
        s = math.sqrt(r * r - w * w)
        return r - s, -w / s, 0.0, r * r / (s * s * s), 0.0, 0.0, 0
    return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0


class HockeyStick(AnalyticSurface):
    """Slope α from ``z0_m``, a circular transition of radius ``radius_m``, then flat at z = 0.

    Parameters
    ----------
    length_m, width_m : float
        Extent in x and y (m), > 0.
    z0_m : float
        Elevation at ``x = xmin`` (m), > 0.
    slope_deg : float
        Slope angle α (degrees), 0 < α < 90.
    radius_m : float
        Radius r of the transition arc (m), > 0, small enough that the arc starts at ``u >= 0``.
    spacing_m : float
        Default grid spacing (m).
    xmin_m : float
        x of the top edge (m).
    ymin_m : float, optional
        Lower y edge (m); default ``-width_m / 2``.

    Examples
    --------
    >>> h = HockeyStick()
    >>> float(h.elevation(0.0, 0.0)), float(h.elevation(4000.0, 0.0))
    (2200.0, 0.0)
    """

    def __init__(self, *, length_m: float = 5000.0, width_m: float = 2000.0, z0_m: float = 2200.0,
                 slope_deg: float = 34.0, radius_m: float = 200.0, spacing_m: float = 5.0,
                 xmin_m: float = 0.0, ymin_m: float | None = None):
        owner = type(self).__name__
        length = as_positive(owner, "length_m", length_m)
        width = as_positive(owner, "width_m", width_m)
        z0 = as_positive(owner, "z0_m", z0_m)
        alpha = as_in_range(owner, "slope_deg", slope_deg, 0.0, 90.0)
        r = as_positive(owner, "radius_m", radius_m)
        dx = as_positive(owner, "spacing_m", spacing_m)
        xmin = as_finite(owner, "xmin_m", xmin_m)
        ymin = -0.5 * width if ymin_m is None else as_finite(owner, "ymin_m", ymin_m)
        a = math.radians(alpha)
        x1 = z0 / math.tan(a)
        xc = r / math.tan(0.5 * (math.pi - a))
        yc = xc * math.cos(a)
        if x1 - yc < 0.0:
            raise InputError(f"{owner}: radius_m={radius_m!r} is too large for z0_m={z0!r} and "
                             f"slope_deg={alpha!r}; the arc must start below the top, radius_m <= "
                             f"{z0 / (1.0 - math.cos(a)):.6g}")
        settings = dict(length_m=length, width_m=width, z0_m=z0, slope_deg=alpha, radius_m=r, spacing_m=dx,
                        xmin_m=xmin, ymin_m=ymin)
        self._setup(name="hockey_stick", kernel=hockey_stick_kernel, xmin_m=xmin, ymin_m=ymin,
                    length_m=length, width_m=width, spacing_m=dx,
                    formula=[z0, math.tan(a), r, x1, xc, yc], settings=settings)

    @property
    def joints_x_m(self) -> tuple[float, float]:
        """x of the two joints: slope → arc (``xmin + x1 - y_c``) and arc → flat (``xmin + x1 + x_c``)."""
        p = self.fparams
        return float(p[0] + p[P0 + 3] - p[P0 + 5]), float(p[0] + p[P0 + 3] + p[P0 + 4])
