r"""Constitutive laws: effective viscosity :math:`\eta(\dot\gamma)` with :math:`\tau = \eta\dot\gamma`.

Bingham bi-viscosity (physics.md §4.2), inputs yield value :math:`\tau_y`, plastic viscosity
:math:`\mu_p` and the yield point parameter :math:`r = \mu_p/\mu_0`:

* ``bi_viscosity`` (stress continuous at :math:`\dot\gamma_c = \tau_y/(\mu_0 - \mu_p)`):
  :math:`\eta = \mu_0` for :math:`\dot\gamma \le \dot\gamma_c`, else :math:`\eta = \mu_p + \tau_y/\dot\gamma`;
* ``beverly_tanner`` (Beverly & Tanner 1992): :math:`\eta = \mu_0` for
  :math:`\dot\gamma \le \tau_y/\mu_0`, else :math:`\eta = \mu_p + \tau_y(1 - \mu_p/\mu_0)/\dot\gamma`;
* ``papanastasiou`` (1987): :math:`\eta = \mu_p + \tau_y (1 - e^{-m\dot\gamma})/\dot\gamma`, capped at
  :math:`\mu_0` (its limit :math:`\mu_p + \tau_y m` at rest).

:func:`stress` and :func:`shear_rate_from_stress` give the law and its inverse (used by the exact film
profile in :mod:`mps.fluid.analytic`).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

LAWS = ("bi_viscosity", "beverly_tanner", "papanastasiou")
_CODES = {name: k for k, name in enumerate(LAWS)}


def law_code(name: str) -> int:
    return _CODES[name]


@njit(cache=True, inline="always")
def effective_viscosity(rate, law, tau_y, mu_p, mu_0, m):
    """:math:`\\eta(\\dot\\gamma)` of law code ``law`` (0 bi-viscosity, 1 Beverly-Tanner, 2 Papanastasiou)."""
    if law == 0:
        if rate * (mu_0 - mu_p) <= tau_y:
            return mu_0
        return mu_p + tau_y / rate
    if law == 1:
        if rate * mu_0 <= tau_y:
            return mu_0
        return mu_p + tau_y * (1.0 - mu_p / mu_0) / rate
    x = m * rate
    if x < 1e-8:
        eta = mu_p + tau_y * m
    else:
        eta = mu_p + tau_y * (-np.expm1(-x)) / rate
    return min(eta, mu_0)


@njit(cache=True, parallel=True)
def viscosity_field(rate, law, tau_y, mu_p, mu_0, m, nrows, out):
    """Per-particle :math:`\\eta_i = \\eta(\\dot\\gamma_i)`."""
    for i in prange(nrows):
        out[i] = effective_viscosity(rate[i], law, tau_y, mu_p, mu_0, m)


def stress(rate, law: str, tau_y: float, mu_p: float, mu_0: float, m: float = 0.0) -> np.ndarray:
    """Shear stress :math:`\\tau(\\dot\\gamma) = \\eta\\dot\\gamma` (Pa), vectorised."""
    rate = np.asarray(rate, dtype=float)
    out = np.empty(rate.size)
    viscosity_field(np.ascontiguousarray(rate.ravel()), law_code(law), tau_y, mu_p, mu_0, m, rate.size, out)
    return (out * rate.ravel()).reshape(rate.shape)


def shear_rate_from_stress(tau, law: str, tau_y: float, mu_p: float, mu_0: float,
                           m: float = 0.0) -> np.ndarray:
    """Inverse of :func:`stress`: :math:`\\dot\\gamma(\\tau)` for :math:`\\tau \\ge 0`.

    Closed form for the two bi-viscosity laws; bisection for Papanastasiou (monotone).
    """
    tau = np.asarray(tau, dtype=float)
    if law == "bi_viscosity":
        tau_c = tau_y * mu_0 / (mu_0 - mu_p)
        return np.where(tau <= tau_c, tau / mu_0, (tau - tau_y) / mu_p)
    if law == "beverly_tanner":
        return np.where(tau <= tau_y, tau / mu_0, (tau - tau_y * (1 - mu_p / mu_0)) / mu_p)
    if law == "papanastasiou":
        lo = np.zeros_like(tau)
        hi = np.maximum(tau / mu_p, 1e-30) * 1.0 + 1e-30
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            high = stress(mid, law, tau_y, mu_p, mu_0, m) > tau
            hi = np.where(high, mid, hi)
            lo = np.where(high, lo, mid)
        return 0.5 * (lo + hi)
    raise ValueError(f"unknown law {law!r}")
