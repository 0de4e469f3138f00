"""Glide factor N and creep factor K from the sawdust-column displacements (paper eqs 9–11).

The sawdust method (Matsushita et al. 2010; the paper's ref. 12) fills a vertical hole through the
snow cover with sawdust and digs it out later: the column has moved by U_a at the surface (parallel to
the slope), by U_g at the ground (the glide), and the surface has settled by V_a (normal to the slope).
With the slope angle θ (physics.md §4.1, "matches the paper to 10 digits"):

.. math::

    \\tan\\beta = \\frac{V_a}{U_a - U_g}                                       \\qquad (11)

    N = \\sqrt{1 + 3\\,\\frac{U_g}{U_a - U_g}}                                \\qquad (9)

    K = \\frac{\\sin 2\\theta}{3}\\sqrt{\\frac{2}{\\tan\\theta\\,\\tan\\beta}}   \\qquad (10)

The paper's example (θ = 30°, U_a = 47/4800, U_g = 16/4800, V_a = 15/4800 m) gives
tan β = 0.4838709677, N = 1.5963668428, K = 0.7723958041.

The equations were images in the paper and are rebuilt; an alternative reading keeps the slope angle
in both factors (``form="cot"``):

.. math::

    N = \\sqrt{1 + \\cot^2\\theta\\,\\frac{U_g}{U_a - U_g}}, \\qquad
    K = \\sqrt{\\frac{\\sin 2\\theta}{3\\tan\\beta}}

It coincides with the paper's form at θ = 30° (cot²30° = 3 and 4 cos²30°/3 = 1) and differs at any
other slope, e.g. Matsushita et al.'s 40° field slope. Both live here and nowhere else.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from runout.errors import InputError

#: the forms of eqs (9)-(10): "paper" (physics.md 4.1, the default) and "cot" (the alternative reading)
FORMS = ("paper", "cot")


@dataclass(frozen=True)
class GlideFactors:
    """Result of :func:`glide_creep_factors`.

    Attributes
    ----------
    tan_beta : float
        :math:`\\tan\\beta = V_a/(U_a - U_g)` (-), eq. (11).
    N : float
        Glide factor (-), eq. (9).
    K : float
        Creep factor (-), eq. (10).
    """

    tan_beta: float
    N: float
    K: float


def _finite(name: str, value: float) -> float:
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} = {value!r}: expected a number") from None
    if not math.isfinite(value):
        raise InputError(f"{name} = {value!r}: expected a finite number")
    return value


def glide_creep_factors(U_a: float, U_g: float, V_a: float, slope_deg: float,
                        form: str = "paper") -> GlideFactors:
    """Glide factor N, creep factor K and tan β from the sawdust displacements (eqs 9–11).

    Parameters
    ----------
    U_a : float
        Slope-parallel displacement of the column top (surface), m (any length unit: the factors are
        ratios).
    U_g : float
        Slope-parallel displacement of the column foot (glide at the ground), same unit, >= 0.
    V_a : float
        Settlement of the column top, normal to the slope, positive downwards, same unit, > 0.
    slope_deg : float
        Slope angle θ in degrees, 0 < θ < 90.
    form : {"paper", "cot"}
        Which reading of eqs (9)–(10) (see the module docstring); they agree at θ = 30°.

    Returns
    -------
    GlideFactors

    Raises
    ------
    InputError
        If the creep U_a − U_g or the settlement V_a is not positive, U_g is negative, the slope is
        outside (0, 90) degrees or the form is unknown.

    Examples
    --------
    >>> f = glide_creep_factors(47 / 4800, 16 / 4800, 15 / 4800, 30.0)
    >>> round(f.tan_beta, 10), round(f.N, 10), round(f.K, 10)
    (0.4838709677, 1.5963668428, 0.7723958041)
    """
    U_a, U_g, V_a = _finite("U_a", U_a), _finite("U_g", U_g), _finite("V_a", V_a)
    slope_deg = _finite("slope_deg", slope_deg)
    if form not in FORMS:
        raise InputError(f"form = {form!r}: allowed: {', '.join(FORMS)}")
    if not 0.0 < slope_deg < 90.0:
        raise InputError(f"slope_deg = {slope_deg!r}: must be between 0 and 90 degrees (exclusive)")
    creep = U_a - U_g
    if creep <= 0.0:
        raise InputError(f"U_a = {U_a!r}, U_g = {U_g!r}: the surface must move farther than the ground "
                         "(U_a > U_g) for a creep factor")
    if U_g < 0.0:
        raise InputError(f"U_g = {U_g!r}: the glide must not be negative")
    if V_a <= 0.0:
        raise InputError(f"V_a = {V_a!r}: the settlement must be positive for a creep factor")
    theta = math.radians(slope_deg)
    tan_beta = V_a / creep                                                  # (11)
    if form == "paper":
        N = math.sqrt(1.0 + 3.0 * U_g / creep)                               # (9)
        K = math.sin(2.0 * theta) / 3.0 * math.sqrt(2.0 / (math.tan(theta) * tan_beta))  # (10)
    else:
        N = math.sqrt(1.0 + U_g / (math.tan(theta) ** 2 * creep))
        K = math.sqrt(math.sin(2.0 * theta) / (3.0 * tan_beta))
    return GlideFactors(tan_beta=tan_beta, N=N, K=K)
