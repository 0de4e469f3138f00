r"""Analytic solutions the flow model is verified against (tests, ``runout bench accuracy flow``).

Dam break on an inclined plane with Coulomb friction (Faccanoni & Mangeney 2012, Test 2; AvaFrame
``ana1Tests/damBreak.py``; formulas in examples/avaframe/README.md): with g_z = g cos φ,
m0 = g_z (tan φ - tan δ), c = sqrt(g_z h0), in the slope coordinate ξ from the dam,

* ξ ≤ (m0 t/2 - c) t: h = h0, u = m0 t;
* (m0 t/2 - c) t < ξ ≤ (m0 t/2 + 2c) t: u = (2/3)(c + ξ/t + m0 t), h = (2c - ξ/t + m0 t/2)² / (9 g_z);
* beyond: h = u = 0.
"""

from __future__ import annotations

import numpy as np

G = 9.81


def dam_break(xi, t: float, *, slope_deg: float = 22.0, friction_deg: float = 21.0, h0: float = 1.0):
    """Slope-normal thickness h and speed u along the slope at ξ (m from the dam) and time t > 0."""
    xi = np.asarray(xi, dtype=float)
    phi, delta = np.radians(slope_deg), np.radians(friction_deg)
    gz = G * np.cos(phi)
    m0 = gz * (np.tan(phi) - np.tan(delta))
    c = np.sqrt(gz * h0)
    a, b = (m0 * t / 2 - c) * t, (m0 * t / 2 + 2 * c) * t
    h = np.where(xi <= a, h0, np.where(xi <= b, (2 * c - xi / t + m0 * t / 2) ** 2 / (9 * gz), 0.0))
    u = np.where(xi <= a, m0 * t, np.where(xi <= b, (2.0 / 3.0) * (c + xi / t + m0 * t), 0.0))
    return h, u, a, b


def similarity_solution(t: float, *, slope_deg: float = 35.0, friction_deg: float = 25.0, h0: float = 4.0,
                        length_m: float = 80.0):
    r"""Centre, semi-axes and their rates of the similarity solution at time t (Hutter et al. 1993).

    An elliptic paraboloid pile h = h0/(f g) (1 - X²/(L f)² - y²/(L g)²), X = ξ - ξ_c, with the affine
    velocity u = ξ_c' + X f'/f, v = y g'/g solves the slope-aligned equations (earth-pressure
    coefficient 1) when the bed friction acts along the slope (the solution's approximation; Hutter,
    Siegel, Savage & Nohguchi 1993, Acta Mech. 100, 37; AvaFrame ``simiSolTest``). Inserting the ansatz
    into the momentum equations gives (derived here, docs/flow.md)

    .. math::

        \xi_c'' = g(\sin\zeta - \tan\delta\cos\zeta), \quad
        f'' = \frac{2 g\cos\zeta\,h_0}{L^2 f^2 g}, \quad
        g'' = \frac{2 g\cos\zeta\,h_0}{L^2 f\,g^2}

    from rest with f = g = 1. Returns ``(xi_c, u_c, f, fdot, g, gdot)``.
    """
    from scipy.integrate import solve_ivp

    zeta = np.radians(slope_deg)
    k = 2 * G * np.cos(zeta) * h0 / length_m ** 2

    def rhs(_, s):
        f, fd, gg, gd = s
        return [fd, k / (f * f * gg), gd, k / (f * gg * gg)]

    sol = solve_ivp(rhs, (0.0, t), [1.0, 0.0, 1.0, 0.0], rtol=1e-11, atol=1e-12)
    f, fd, gg, gd = sol.y[:, -1]
    a = G * (np.sin(zeta) - np.tan(np.radians(friction_deg)) * np.cos(zeta))
    return 0.5 * a * t * t, a * t, f, fd, gg, gd


def similarity_fields(xi, y, t: float, *, h0: float = 4.0, length_m: float = 80.0, **kw):
    """Thickness h and the velocity components (u along, v across the slope) of the similarity solution."""
    xc, uc, f, fd, gg, gd = similarity_solution(t, h0=h0, length_m=length_m, **kw)
    X = np.asarray(xi, float) - xc
    y = np.asarray(y, float)
    shape = 1.0 - (X / (length_m * f)) ** 2 - (y / (length_m * gg)) ** 2
    h = np.where(shape > 0, h0 / (f * gg) * shape, 0.0)
    u = np.where(h > 0, uc + X * fd / f, 0.0)
    v = np.where(h > 0, y * gd / gg, 0.0)
    return h, u, v
