r"""Events of a step of one point: detection, location by bisection, and the closed-form final stop.

A trial step is checked for events at its end (:func:`happened`): the terrain status of any stage
(outside the grid, nodata), a velocity reversal against the step's reference direction (friction would
reverse the motion), a negative constraint force (lift-off, with ``numerics.lift_off = "end"``) and a
mass at the floor. :func:`locate_event` finds the earliest one by bisection on the step length (each
trial is one step of that length, so the located state has the integrator's accuracy).
:func:`final_approach` takes the last stretch of a slow mass to rest in closed form (:func:`stop_1d`).
"""

from __future__ import annotations

import math

from numba import njit

from runout.pointmass.dynamics import FRICTION_TURN_RATE_MAX, rhs
from runout.pointmass.layout import (
    D_B1,
    D_C,
    D_DVDT,
    D_FRICTION,
    D_M,
    D_NORMAL,
    D_SH,
    D_SPEED,
    D_STATUS,
    ST_M,
    ST_S,
    ST_SH,
    ST_U,
    ST_W,
    ST_X,
    ST_Y,
)
from runout.pointmass.resistance import static_hold_slot
from runout.pointmass.steppers import advance
from runout.pointmass.surfaces import surface_at

EV_NONE = 0
EV_STATUS = 1      # terrain status (outside the grid, nodata): the state just before it
EV_LIFT = 2        # negative normal force: the state just before it
EV_MASS = 3        # mass at the floor: the state just after it
EV_REVERSAL = 4    # velocity reversal at a small speed: a stop
EV_SLOW = 5        # below the optional stop speed
EV_TURN = 6        # velocity reversal at a sizeable speed: a sharp turn
EV_QSTOP = 7       # closed-form final approach to rest
EV_REJECTED = 8    # dopri5 step rejected by its error estimate (not an event; the step is retried)

#: the final approach to a stop is taken in closed form once the speed is below this fraction of
#: ``mu N h / M`` (the Coulomb turning rate of the direction, mu N / (M V), exceeds 1 / (kappa h))
QS_KAPPA = 0.5
#: ... or, below the capped turning rate, if it ends within this many steps
QS_MAX_STEPS = 20.0

#: bisection iterations of the event locator (to 2^-52 of the step)
BISECT_ITERS = 52


@njit(cache=True, inline="always", error_model="numpy")
def happened(new, de, status, ref, lim):
    """Whether a trial step ends past an event: terrain status, lift-off, mass floor or reversal.

    ``lim = (m_min, lift_end, stop_rtol, min_speed)`` are the point's event limits.
    """
    m_min, lift_end = lim[0], lim[1]
    return (status != 0 or (lift_end and de[D_NORMAL] < 0.0) or new[ST_M] <= m_min
            or new[ST_U] * ref[0] + new[ST_W] * ref[1] < 0.0)


@njit(cache=True, error_model="numpy")
def stop_1d(v0, a, b, c):
    r"""Time and distance to rest of ``dV/dt = -(a + b V + c V^2)`` from ``V = v0`` (a > 0; b, c >= 0).

    The closed forms of physics.md §2.4 (stopping with B and C), with the limits c = 0 and b = 0 and
    the real-root case b^2 > 4 a c:

    .. math::

        t = \frac{2}{d}\left[\arctan\frac{2 c V_0 + b}{d} - \arctan\frac{b}{d}\right],\quad
        s = \frac{1}{2c}\ln\left(1 + \frac{b V_0 + c V_0^2}{a}\right) - \frac{b}{2c} t,\quad
        d = \sqrt{4 c a - b^2}
    """
    if c <= 0.0:
        if b <= 0.0:
            return v0 / a, 0.5 * v0 * v0 / a
        tau = math.log1p(b * v0 / a) / b
        return tau, (v0 - a * tau) / b
    d2 = 4.0 * c * a - b * b
    if d2 > 0.0:
        dd = math.sqrt(d2)
        tau = (2.0 / dd) * (math.atan((2.0 * c * v0 + b) / dd) - math.atan(b / dd))
    else:
        e = math.sqrt(-d2)
        tau = math.log(((2.0 * c * v0 + b - e) * (b + e)) / ((2.0 * c * v0 + b + e) * (b - e))) / e
    return tau, math.log1p((b * v0 + c * v0 * v0) / a) / (2.0 * c) - (b / (2.0 * c)) * tau


@njit(cache=True, error_model="numpy")
def final_approach(st, d, h, ref, ter, prm):
    """The last stretch to rest of a slow, decelerating mass where static friction holds, in closed form.

    Near rest Coulomb friction turns the direction of motion at the rate ``mu N / (M V)``, a mode no
    fixed step resolves; the motion has then aligned with the deceleration and is one-dimensional:
    ``dV/dt = -(a + b' V + c V^2)`` with ``a`` from the current deceleration. :func:`stop_1d` gives the
    time and distance to rest; the mass moves that distance along its velocity. Returns
    ``(event, tau, state, derivative)``; ``event`` is EV_NONE when the conditions do not hold.
    """
    v = d[D_SPEED]
    b1, c = d[D_B1], d[D_C]
    a = -d[D_DVDT] - b1 * v - c * v * v
    if not a > 0.0:
        return EV_NONE, h, st, d
    z, p, q, zxx, zxy, zyy, status = surface_at(ter, st[ST_X], st[ST_Y])
    if status != 0 or not static_hold_slot(prm, math.sqrt(p * p + q * q)):
        return EV_NONE, h, st, d
    tau, s_rem = stop_1d(v, a, b1, c)
    capped = d[D_FRICTION] > v * FRICTION_TURN_RATE_MAX
    if not (tau <= h or (capped and tau <= QS_MAX_STEPS * h)) or not s_rem >= 0.0:
        return EV_NONE, h, st, d
    f = s_rem / v
    new = (st[ST_X] + st[ST_U] * f, st[ST_Y] + st[ST_W] * f, 0.0, 0.0, st[ST_M] + d[D_M] * tau,
           st[ST_S] + s_rem, st[ST_SH] + abs(d[D_SH]) * f)
    de = rhs(new, ref, ter, prm)
    if de[D_STATUS] != 0:
        return EV_NONE, h, st, d
    return EV_QSTOP, tau, new, de


@njit(cache=True, error_model="numpy")
def locate_event(tol, cfg, st, d, h, new, de, status, ref, ter, prm, lim):
    """Bisection on the step length for the earliest event of a trial step that ended past one.

    Each trial is one step of that length from ``st`` (so the located state has the integrator's
    accuracy). Returns ``(event, status, tau, state, derivative)``: the state just before the event
    (terrain status, lift-off) or just after it (mass floor, velocity reversal or sharp turn).
    """
    m_min, lift_end, stop_rtol = lim[0], lim[1], lim[2]
    lo, hi = 0.0, h
    n_lo, d_lo = st, d
    n_hi, d_hi, s_hi = new, de, status
    for _ in range(BISECT_ITERS):
        tau = 0.5 * (lo + hi)
        if tau <= lo or tau >= hi:
            break
        n2, d2, s2, e2 = advance(tol, cfg, st, d, tau, ref, ter, prm)
        if happened(n2, d2, s2, ref, lim):
            hi, n_hi, d_hi, s_hi = tau, n2, d2, s2
        else:
            lo, n_lo, d_lo = tau, n2, d2
    if s_hi != 0:
        return EV_STATUS, s_hi, lo, n_lo, d_lo
    if lift_end and d_hi[D_NORMAL] < 0.0:
        return EV_LIFT, 0, lo, n_lo, d_lo
    if n_hi[ST_M] <= m_min:
        return EV_MASS, 0, hi, n_hi, d_hi
    if d_hi[D_SPEED] <= stop_rtol * max(d[D_SPEED], 1e-3):
        return EV_REVERSAL, 0, hi, n_hi, d_hi
    return EV_TURN, 0, hi, n_hi, d_hi
