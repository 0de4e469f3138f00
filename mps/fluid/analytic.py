"""Reference solutions the MPS cases are verified against (benchmarks.md, MPS).

Series solutions of transient Couette and body-force Poiseuille flow, the film on an incline for any
monotone rheology (with Navier slip), the hydrostatic pressure, and the published dam-break data of
Martin & Moyce (1952) and Koshizuka & Oka (1996).
"""

from __future__ import annotations

import numpy as np

from mps.fluid import rheology

#: Martin & Moyce (1952): T = t sqrt(2g/a), Z = front / a
MARTIN_MOYCE_FRONT = np.array([
    [0.41, 0.84, 1.19, 1.43, 1.63, 1.83, 1.98, 2.20, 2.32, 2.51, 2.65, 2.83, 2.98, 3.11, 3.33],
    [1.11, 1.22, 1.44, 1.67, 1.89, 2.11, 2.33, 2.56, 2.78, 3.00, 3.22, 3.44, 3.67, 3.89, 4.11]]).T

#: Koshizuka & Oka (1996), their MPS: (t sqrt(2g/L), z/L)
KOSHIZUKA_OKA_MPS = np.array([
    (0.416, 1.091), (0.778, 1.351), (0.958, 1.512), (1.226, 1.771), (1.536, 2.100), (1.858, 2.480),
    (2.278, 3.004), (2.604, 3.481), (2.943, 3.997)])


def couette(y, t, gap: float, u0: float, nu: float, terms: int = 200) -> np.ndarray:
    """Transient Couette flow, upper plate at u0 from t = 0:

    .. math:: u = u_0\\frac{y}{L} + \\sum_{n\\ge1}\\frac{2u_0}{n\\pi}(-1)^n\\sin\\frac{n\\pi y}{L}
              e^{-\\nu n^2\\pi^2 t/L^2}
    """
    y = np.asarray(y, dtype=float)
    n = np.arange(1, terms + 1)[:, None]
    series = (2 * u0 / (n * np.pi)) * (-1.0) ** n * np.sin(n * np.pi * y / gap) * np.exp(-nu * n ** 2 * np.pi ** 2 * t / gap ** 2)
    return u0 * y / gap + series.sum(axis=0)


def poiseuille(y, t, gap: float, force: float, nu: float, terms: int = 200) -> np.ndarray:
    """Body-force Poiseuille flow from rest:

    .. math:: u = \\frac{F y(L - y)}{2\\nu} - \\sum_{n\\ge0}\\frac{4FL^2}{\\nu\\pi^3(2n+1)^3}
              \\sin\\frac{(2n+1)\\pi y}{L} e^{-(2n+1)^2\\pi^2\\nu t/L^2}
    """
    y = np.asarray(y, dtype=float)
    k = (2 * np.arange(terms) + 1)[:, None]
    series = 4 * force * gap ** 2 / (nu * np.pi ** 3 * k ** 3) * np.sin(k * np.pi * y / gap) * np.exp(-k ** 2 * np.pi ** 2 * nu * t / gap ** 2)
    return force * y * (gap - y) / (2 * nu) - series.sum(axis=0)


def backward_euler_series(kind: str, y, steps: int, dt: float, gap: float, amplitude: float, nu: float,
                          terms: int = 200) -> np.ndarray:
    """The series solutions with each mode decayed by backward Euler, :math:`(1 + \\Delta t\\nu k^2)^{-n}`.

    Separates the time-discretisation error of the implicit viscosity (which this reproduces) from
    the spatial error of the particle operators. ``amplitude`` is u0 (Couette) or F (Poiseuille).
    """
    y = np.asarray(y, dtype=float)
    if kind == "couette":
        n = np.arange(1, terms + 1)[:, None]
        k2 = (n * np.pi / gap) ** 2
        decay = (1.0 + dt * nu * k2) ** (-steps)
        return amplitude * y / gap + ((2 * amplitude / (n * np.pi)) * (-1.0) ** n * np.sin(n * np.pi * y / gap) * decay).sum(axis=0)
    k = (2 * np.arange(terms) + 1)[:, None]
    k2 = (k * np.pi / gap) ** 2
    decay = (1.0 + dt * nu * k2) ** (-steps)
    series = 4 * amplitude * gap ** 2 / (nu * np.pi ** 3 * k ** 3) * np.sin(k * np.pi * y / gap) * decay
    return amplitude * y * (gap - y) / (2 * nu) - series.sum(axis=0)


def film_velocity(y, *, thickness: float, density: float, slope_deg: float, law: str = "newtonian",
                  viscosity: float = 0.0, tau_y: float = 0.0, mu_p: float = 0.0, mu_0: float = 0.0,
                  m: float = 0.0, beta_s: float | None = None, g: float = 9.81, samples: int = 4001) -> np.ndarray:
    """Steady film on an incline: :math:`u(y) = u_b + \\int_0^y \\dot\\gamma(G(h - s))\\,ds`.

    :math:`G = \\rho g \\sin\\theta`, basal slip :math:`u_b = G h/\\beta_s` (0 without slip). For the
    Beverly-Tanner law this is the closed form of benchmarks.md (yielded below
    :math:`y_0 = h - \\tau_y/G`); Newtonian: :math:`u = u_b + (G/\\mu)(hy - y^2/2)`.
    """
    y = np.asarray(y, dtype=float)
    G = density * g * np.sin(np.deg2rad(slope_deg))
    h = thickness
    ub = 0.0 if beta_s is None else G * h / beta_s
    if law == "newtonian":
        return ub + (G / viscosity) * (h * y - 0.5 * y * y)
    s = np.linspace(0.0, h, samples)
    rate = rheology.shear_rate_from_stress(G * (h - s), law, tau_y, mu_p, mu_0, m)
    integral = np.concatenate([[0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * np.diff(s))])
    return ub + np.interp(y, s, integral)


def hydrostatic_pressure(y, depth: float, density: float, g: float = 9.81) -> np.ndarray:
    """:math:`p = \\rho g (h_s - y)` (Pa)."""
    return density * g * (depth - np.asarray(y, dtype=float))
