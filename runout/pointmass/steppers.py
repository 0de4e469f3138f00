r"""One integration step of a point: classical Runge-Kutta 4 and Dormand-Prince 5(4).

The state of a point is the 7-tuple ``(x, y, u, w, M, s, sh)``: horizontal position (m), horizontal
velocity (m/s), mass (kg), slid distance along the surface ``s`` and horizontal path length ``sh`` (m).
A derivative is the 16-tuple returned by :func:`runout.pointmass.dynamics.rhs` (its first 7 entries are
the state derivatives; names ``layout.ST_*`` and ``layout.D_*``). Both steppers take the derivative at the start of the step and return the
derivative at its end, so each step costs 4 (RK4) or 6 (Dormand-Prince, first-same-as-last) evaluations.

RK4 guards its stability: when the stiffness rate ``lambda = b + 2 c V + |k_m| + mu N / (M V)`` (1/s)
of the start derivative gives ``lambda h > 1``, the step is split into ``ceil(lambda h)`` equal
sub-steps (at most ``max_sub``). The drag terms matter for tiny masses under force-type drag; the
friction term for a slow mass, whose direction of motion Coulomb friction turns at the rate
``mu N / (M V)`` (without the guard, RK4 at a fixed step feeds energy into that mode and the mass creeps
instead of stopping).

Dormand-Prince 5(4) (Dormand & Prince 1980, J. Comp. Appl. Math. 6, 19-26; Hairer, Nørsett & Wanner,
Solving ODEs I, Table 5.2) returns the 5th-order solution and the RMS norm of the embedded error scaled
by ``atol + rtol |y|`` over position, velocity and mass.

Every stepper takes the state ``st``, the start derivative, the step ``h``, the reference direction
``ref = (ru, rw)``, the terrain ``ter`` and the member parameter row ``prm``; :func:`advance` picks the
method from the tolerances ``tol`` (None for RK4, :func:`tolerances`), a choice made when numba
compiles the kernel.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from runout.pointmass.dynamics import rhs
from runout.pointmass.layout import (
    D_STATUS,
    D_STIFF,
    METHOD_RK4,
    N_ATOL_V,
    N_ATOL_X,
    N_MAX_SUB,
    N_METHOD,
    N_RTOL,
)

# Dormand-Prince 5(4) tableau
A21 = 1.0 / 5.0
A31, A32 = 3.0 / 40.0, 9.0 / 40.0
A41, A42, A43 = 44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0
A51, A52, A53, A54 = 19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0
A61, A62, A63, A64, A65 = 9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0
B1, B3, B4, B5, B6 = 35.0 / 384.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0
E1, E3, E4, E5, E6, E7 = (71.0 / 57600.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0,
                          22.0 / 525.0, -1.0 / 40.0)


@njit(cache=True, inline="always", error_model="numpy")
def _at(st, h, d):
    """``st + h d`` (first 7 entries of the derivative)."""
    return (st[0] + h * d[0], st[1] + h * d[1], st[2] + h * d[2], st[3] + h * d[3], st[4] + h * d[4],
            st[5] + h * d[5], st[6] + h * d[6])


@njit(cache=True, inline="always", error_model="numpy")
def settings(num, m_tol):
    """The integration settings of a point: ``(max_sub, atol_m)``.

    ``num`` is the numerics array (``layout.N_*``), ``m_tol`` the mass tolerance of the point.
    """
    return int(num[N_MAX_SUB]), m_tol


def tolerances(num):
    """The integrator a kernel is compiled for: None (RK4) or Dormand-Prince's ``[rtol, atol_x, atol_v]``.

    ``num`` is the numerics array (``layout.N_*``); the model passes the result to the drivers.
    """
    if num[N_METHOD] == METHOD_RK4:
        return None
    # an array, not a tuple: the parallel driver's loop body (a gufunc) takes no tuple of scalars
    return np.array([num[N_RTOL], num[N_ATOL_X], num[N_ATOL_V]])


@njit(cache=True, inline="always", error_model="numpy")
def advance(tol, cfg, st, d1, h, ref, ter, prm):
    """One step of the integrator; returns ``(state, end_derivative, status, error_norm)``.

    ``tol`` is None for RK4, else the Dormand-Prince tolerances ``[rtol, atol_x, atol_v]``
    (:func:`tolerances`); ``cfg = (max_sub, atol_m)`` (:func:`settings`). ``tol`` is an argument of
    every compiled function that calls this one (``integrate_point``, ``locate_event``), so numba
    prunes the branch of the other integrator when it compiles them (``tol is None`` is known from the
    argument's type): a kernel for RK4 scenes has no Dormand-Prince code and the other way round
    (measured: ~2 s of CPU less for a cold RK4 run).
    """
    max_sub, atol_m = cfg
    if tol is None:
        new, de, status = rk4_step(st, d1, h, max_sub, ref, ter, prm)
        return new, de, status, 0.0
    return dopri5_step(st, d1, h, tol[0], tol[1], tol[2], atol_m, ref, ter, prm)


@njit(cache=True, inline="always", error_model="numpy")
def rk4_single(st, d1, h, ref, ter, prm):
    """One classical RK4 step of size ``h`` from ``st`` with start derivative ``d1``.

    Returns ``(state, end_derivative, status)``; status is the first non-zero terrain status met by a
    stage (the returned state is then meaningless).
    """
    hh = 0.5 * h
    d2 = rhs(_at(st, hh, d1), ref, ter, prm)
    if d2[D_STATUS] != 0:
        return st, d2, d2[D_STATUS]
    d3 = rhs(_at(st, hh, d2), ref, ter, prm)
    if d3[D_STATUS] != 0:
        return st, d3, d3[D_STATUS]
    d4 = rhs(_at(st, h, d3), ref, ter, prm)
    if d4[D_STATUS] != 0:
        return st, d4, d4[D_STATUS]
    k = h / 6.0
    new = (st[0] + k * (d1[0] + 2.0 * d2[0] + 2.0 * d3[0] + d4[0]),
           st[1] + k * (d1[1] + 2.0 * d2[1] + 2.0 * d3[1] + d4[1]),
           st[2] + k * (d1[2] + 2.0 * d2[2] + 2.0 * d3[2] + d4[2]),
           st[3] + k * (d1[3] + 2.0 * d2[3] + 2.0 * d3[3] + d4[3]),
           st[4] + k * (d1[4] + 2.0 * d2[4] + 2.0 * d3[4] + d4[4]),
           st[5] + k * (d1[5] + 2.0 * d2[5] + 2.0 * d3[5] + d4[5]),
           st[6] + k * (d1[6] + 2.0 * d2[6] + 2.0 * d3[6] + d4[6]))
    de = rhs(new, ref, ter, prm)
    return new, de, de[D_STATUS]


@njit(cache=True, error_model="numpy")
def rk4_step(st, d1, h, max_sub, ref, ter, prm):
    """RK4 over ``h`` in ``ceil(lambda h)`` sub-steps when the start stiffness requires it (1 usually).

    Returns ``(state, end_derivative, status)``.
    """
    n = 1
    lam_h = d1[D_STIFF] * h
    if not lam_h <= max_sub:
        n = max_sub
    elif lam_h > 1.0:
        n = int(math.ceil(lam_h))
    hs = h / n
    new, de, status = st, d1, 0
    for _ in range(n):
        new, de, status = rk4_single(new, de, hs, ref, ter, prm)
        if status != 0:
            break
    return new, de, status


@njit(cache=True, error_model="numpy")
def dopri5_step(st, d1, h, rtol, atol_x, atol_v, atol_m, ref, ter, prm):
    """One Dormand-Prince 5(4) step; returns ``(state, end_derivative, status, error_norm)``."""
    s0 = st
    d2 = rhs((s0[0] + h * A21 * d1[0], s0[1] + h * A21 * d1[1], s0[2] + h * A21 * d1[2],
                s0[3] + h * A21 * d1[3], s0[4] + h * A21 * d1[4], s0[5] + h * A21 * d1[5],
                s0[6] + h * A21 * d1[6]), ref, ter, prm)
    if d2[D_STATUS] != 0:
        return st, d2, d2[D_STATUS], 0.0
    d3 = rhs(_comb(s0, h, d1, A31, d2, A32, d2, 0.0, d2, 0.0, d2, 0.0),
               ref, ter, prm)
    if d3[D_STATUS] != 0:
        return st, d3, d3[D_STATUS], 0.0
    d4 = rhs(_comb(s0, h, d1, A41, d2, A42, d3, A43, d3, 0.0, d3, 0.0),
               ref, ter, prm)
    if d4[D_STATUS] != 0:
        return st, d4, d4[D_STATUS], 0.0
    d5 = rhs(_comb(s0, h, d1, A51, d2, A52, d3, A53, d4, A54, d4, 0.0),
               ref, ter, prm)
    if d5[D_STATUS] != 0:
        return st, d5, d5[D_STATUS], 0.0
    d6 = rhs(_comb(s0, h, d1, A61, d2, A62, d3, A63, d4, A64, d5, A65),
               ref, ter, prm)
    if d6[D_STATUS] != 0:
        return st, d6, d6[D_STATUS], 0.0
    new = _comb(s0, h, d1, B1, d3, B3, d4, B4, d5, B5, d6, B6)
    d7 = rhs(new, ref, ter, prm)
    if d7[D_STATUS] != 0:
        return st, d7, d7[D_STATUS], 0.0
    err = (_err(h, d1[0], d3[0], d4[0], d5[0], d6[0], d7[0], s0[0], new[0], atol_x, rtol)
           + _err(h, d1[1], d3[1], d4[1], d5[1], d6[1], d7[1], s0[1], new[1], atol_x, rtol)
           + _err(h, d1[2], d3[2], d4[2], d5[2], d6[2], d7[2], s0[2], new[2], atol_v, rtol)
           + _err(h, d1[3], d3[3], d4[3], d5[3], d6[3], d7[3], s0[3], new[3], atol_v, rtol)
           + _err(h, d1[4], d3[4], d4[4], d5[4], d6[4], d7[4], s0[4], new[4], atol_m, rtol))
    return new, d7, 0, math.sqrt(err / 5.0)


@njit(cache=True, inline="always", error_model="numpy")
def _err(h, k1, k3, k4, k5, k6, k7, y0, y1, atol, rtol):
    """Squared scaled embedded error of one state entry."""
    e = h * (E1 * k1 + E3 * k3 + E4 * k4 + E5 * k5 + E6 * k6 + E7 * k7)
    sc = atol + rtol * max(abs(y0), abs(y1))
    return (e / sc) ** 2


@njit(cache=True, inline="always", error_model="numpy")
def _comb(s0, h, a, ca, b, cb, c, cc, d, cd, e, ce):
    """``s0 + h (ca a + cb b + cc c + cd d + ce e)`` over the 7 state entries."""
    return (s0[0] + h * (ca * a[0] + cb * b[0] + cc * c[0] + cd * d[0] + ce * e[0]),
            s0[1] + h * (ca * a[1] + cb * b[1] + cc * c[1] + cd * d[1] + ce * e[1]),
            s0[2] + h * (ca * a[2] + cb * b[2] + cc * c[2] + cd * d[2] + ce * e[2]),
            s0[3] + h * (ca * a[3] + cb * b[3] + cc * c[3] + cd * d[3] + ce * e[3]),
            s0[4] + h * (ca * a[4] + cb * b[4] + cc * c[4] + cd * d[4] + ce * e[4]),
            s0[5] + h * (ca * a[5] + cb * b[5] + cc * c[5] + cd * d[5] + ce * e[5]),
            s0[6] + h * (ca * a[6] + cb * b[6] + cc * c[6] + cd * d[6] + ce * e[6]))
