r"""The life of one point: steps, exact starts and stops, end reasons, records, visits, branching.

Loop (one point, from its start time to its end):

* **At rest** the static check of the ``static_hold`` slot decides: while it holds (friction:
  ``tan(theta) <= mu_s``) the point has *stopped*; otherwise it starts along the steepest descent (the
  reference direction of the next step is ``-grad z``, so the resistance never divides by V = 0).
* **A step** (RK4 with stability sub-steps, or Dormand-Prince 5(4) with error control) is tried from
  the current state. Its end is checked for events: the terrain status of any stage (outside the
  grid, nodata), a velocity reversal against the step's reference direction (friction would reverse
  the motion), a negative constraint force (lift-off) and a mass at the floor. Every event is located
  by bisection on the step length (each trial is one step of that length, so the located state has
  the integrator's accuracy); the earliest event wins.
* **A reversal** whose speed at the root is below ``stop_rtol`` times the speed at the step's start is
  a stop: the velocity is set to zero and the static check runs (no chatter, no creep). A reversal with
  a sizeable speed is a sharp turn: the partial step is accepted and integration goes on.
* End reasons (:data:`runout.pointmass.layout.REASON_NAMES`): stopped, left_grid, nodata,
  mass_exhausted, lift_off, time_limit.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from runout.pointmass.dispatch import slot_branch_due, slot_lateral_speed, slot_static_hold, terrain
from runout.pointmass.layout import (
    G_DX,
    G_NCOLS,
    G_NROWS,
    G_X0,
    G_Y0,
    METHOD_RK4,
    N_ATOL_V,
    N_ATOL_X,
    N_LIFT_END,
    N_DT,
    N_MAX_SUB,
    N_METHOD,
    N_MIN_MASS,
    N_MIN_SPEED,
    N_RTOL,
    N_STOP_RTOL,
    N_TMAX,
    P_SP_MAXPTS,
    P_SP_OFFSET,
    P_SP_SHARE,
    R_ID,
    R_M,
    R_PARENT,
    R_REASON,
    R_S,
    R_SH,
    R_T,
    R_V,
    R_WEIGHT,
    R_X,
    R_Y,
    R_Z,
    REASON_LEFT_GRID,
    REASON_LIFT_OFF,
    REASON_MASS_EXHAUSTED,
    REASON_NODATA,
    REASON_RUNNING,
    REASON_STOPPED,
    REASON_TIME_LIMIT,
)
from runout.pointmass.rasterize import nearest_node, nearest_node_xy, segment_samples, visit
from runout.pointmass.spreading import add_to_envelope, lateral_children
from runout.pointmass.dynamics import FRICTION_TURN_RATE_MAX
from runout.pointmass.steppers import _eval, dopri5_step, rk4_step

# per-member counters (``ctr`` rows)
K_NREC = 0
K_NVIS = 1
K_NPEND = 2
K_NEXTID = 3
K_DROPPED = 4
K_STEPS = 5
K_REJECTED = 6
K_NMAIN = 7
K_LIFT = 8
K_OVERFLOW = 9
N_CTR = 10

# pending sub-points (``pend`` rows)
Q_X, Q_Y, Q_U, Q_W, Q_M, Q_T, Q_DEPTH, Q_PARENT, Q_CURSOR, Q_WEIGHT, Q_S, Q_SH, Q_ID = range(13)
N_PEND = 13

EV_NONE = 0
EV_STATUS = 1
EV_LIFT = 2
EV_MASS = 3
EV_REVERSAL = 4
EV_SLOW = 5
EV_TURN = 6
EV_QSTOP = 7

#: the final approach to a stop is taken in closed form once the speed is below this fraction of
#: ``mu N h / M`` (the Coulomb turning rate of the direction, mu N / (M V), exceeds 1 / (kappa h))
QS_KAPPA = 0.5
#: ... or, below the capped turning rate, if it ends within this many steps
QS_MAX_STEPS = 20.0

#: bisection iterations of the event locator (to 2^-52 of the step)
BISECT_ITERS = 52
#: consecutive restarts from rest without progress after which the point counts as stopped
MAX_IDLE_RESTARTS = 8


@njit(cache=True, inline="always", error_model="numpy")
def advance(method, max_sub, rtol, atol_x, atol_v, st, d1, h, m_tol, ru, rw, tcode, fp, tb, cnt, prm, ecode):
    """One step of the configured method; returns ``(state, end_derivative, status, error_norm)``.

    Only scalars, tuples and at most the DEM table are passed down the step (array arguments of
    non-inlined calls cost reference-count updates in numba).
    """
    if method == METHOD_RK4:
        new, de, status = rk4_step(st, d1, h, max_sub, ru, rw, tcode, fp, tb, cnt, prm, ecode)
        return new, de, status, 0.0
    return dopri5_step(st, d1, h, rtol, atol_x, atol_v, m_tol, ru, rw, tcode, fp, tb, cnt, prm, ecode)


@njit(cache=True, inline="always", error_model="numpy")
def _happened(new, de, status, ru, rw, m_min, lift_end):
    """Whether a trial step ends past an event: terrain status, lift-off, mass floor or reversal."""
    return status != 0 or (lift_end and de[9] < 0.0) or new[4] <= m_min or new[2] * ru + new[3] * rw < 0.0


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
def _final_approach(st, d, h, tcode, fp, tb, cnt, prm, ecode, ru, rw):
    """The last stretch to rest of a slow, decelerating mass where static friction holds, in closed form.

    Near rest Coulomb friction turns the direction of motion at the rate ``mu N / (M V)``, a mode no
    fixed step resolves; the motion has then aligned with the deceleration and is one-dimensional:
    ``dV/dt = -(a + b' V + c V^2)`` with ``a`` from the current deceleration. :func:`stop_1d` gives the
    time and distance to rest; the mass moves that distance along its velocity. Returns
    ``(event, tau, state, derivative)``; ``event`` is EV_NONE when the conditions do not hold.
    """
    v = d[8]
    b1, c = d[14], d[15]
    a = -d[13] - b1 * v - c * v * v
    if not a > 0.0:
        return EV_NONE, h, st, d
    z, p, q, zxx, zxy, zyy, status = terrain(tcode, fp, tb, st[0], st[1])
    if status != 0 or not slot_static_hold(ecode, cnt, prm, math.sqrt(p * p + q * q)):
        return EV_NONE, h, st, d
    tau, s_rem = stop_1d(v, a, b1, c)
    capped = d[12] > v * FRICTION_TURN_RATE_MAX
    if not (tau <= h or (capped and tau <= QS_MAX_STEPS * h)) or not s_rem >= 0.0:
        return EV_NONE, h, st, d
    f = s_rem / v
    new = (st[0] + st[2] * f, st[1] + st[3] * f, 0.0, 0.0, st[4] + d[4] * tau, st[5] + s_rem,
           st[6] + abs(d[6]) * f)
    de = _eval(new, ru, rw, tcode, fp, tb, cnt, prm, ecode)
    if de[11] != 0:
        return EV_NONE, h, st, d
    return EV_QSTOP, tau, new, de


@njit(cache=True, error_model="numpy")
def locate_event(method, max_sub, rtol, atol_x, atol_v, st, d, h, m_tol, m_min, lift_end, stop_rtol, new, de,
                 status, ru, rw, tcode, fp, tb, cnt, prm, ecode):
    """Bisection on the step length for the earliest event of a trial step that ended past one.

    Each trial is one step of that length from ``st`` (so the located state has the integrator's
    accuracy). Returns ``(event, status, tau, state, derivative)``: the state just before the event
    (terrain status, lift-off) or just after it (mass floor, velocity reversal or sharp turn).
    """
    lo, hi = 0.0, h
    n_lo, d_lo = st, d
    n_hi, d_hi, s_hi = new, de, status
    for _ in range(BISECT_ITERS):
        tau = 0.5 * (lo + hi)
        if tau <= lo or tau >= hi:
            break
        n2, d2, s2, e2 = advance(method, max_sub, rtol, atol_x, atol_v, st, d, tau, m_tol, ru, rw,
                                 tcode, fp, tb, cnt, prm, ecode)
        if _happened(n2, d2, s2, ru, rw, m_min, lift_end):
            hi, n_hi, d_hi, s_hi = tau, n2, d2, s2
        else:
            lo, n_lo, d_lo = tau, n2, d2
    if s_hi != 0:
        return EV_STATUS, s_hi, lo, n_lo, d_lo
    if lift_end and d_hi[9] < 0.0:
        return EV_LIFT, 0, lo, n_lo, d_lo
    if n_hi[4] <= m_min:
        return EV_MASS, 0, hi, n_hi, d_hi
    if d_hi[8] <= stop_rtol * max(d[8], 1e-3):
        return EV_REVERSAL, 0, hi, n_hi, d_hi
    return EV_TURN, 0, hi, n_hi, d_hi


@njit(cache=True, inline="always", error_model="numpy")
def _push_main(mp, ctr, st):
    """Append the position and horizontal path length to the main path; flag an overflow when full.

    The buffers of a point never change identity inside its loop (a reassigned array costs two atomic
    reference-count updates per step); the member reruns with larger buffers after an overflow.
    """
    n = ctr[K_NMAIN]
    if n >= mp.shape[0]:
        ctr[K_OVERFLOW] = 1
        return
    mp[n, 0] = st[0]
    mp[n, 1] = st[1]
    mp[n, 2] = st[6]
    ctr[K_NMAIN] = n + 1


@njit(cache=True, error_model="numpy")
def _record(rec, ctr, t, pid, parent, st, z, speed, reason, weight):
    n = ctr[K_NREC]
    ctr[K_NREC] = n + 1
    if n < rec.shape[0]:
        rec[n, R_T] = t
        rec[n, R_ID] = pid
        rec[n, R_PARENT] = parent
        rec[n, R_X] = st[0]
        rec[n, R_Y] = st[1]
        rec[n, R_Z] = z
        rec[n, R_S] = st[5]
        rec[n, R_SH] = st[6]
        rec[n, R_V] = speed
        rec[n, R_M] = st[4]
        rec[n, R_REASON] = reason
        rec[n, R_WEIGHT] = weight


@njit(cache=True, error_model="numpy")
def _spawn(st, t, depth, pid, weight, cursor, us, prm, pend, ctr, tcode, fp, tb):
    """Spawn the two children of a branching point; returns the parent's new mass."""
    x, y, u, w, mass = st[0], st[1], st[2], st[3], st[4]
    z, p, q, a, b, c, status = terrain(tcode, fp, tb, x, y)
    if status != 0:
        return mass
    x1, y1, u1, w1, x2, y2, u2, w2, ok = lateral_children(x, y, u, w, p, q, prm[P_SP_OFFSET], us, tcode, fp, tb)
    if not ok:
        return mass
    share = prm[P_SP_SHARE]
    real = weight > 0.0 and share > 0.0
    child_mass = 0.5 * share * mass if real else mass
    cap = min(pend.shape[0], int(prm[P_SP_MAXPTS]) - 1)
    given = 0.0
    for k in range(2):
        n = ctr[K_NPEND]
        if n >= cap:
            ctr[K_DROPPED] += 1
            continue
        ctr[K_NPEND] = n + 1
        pend[n, Q_X] = x1 if k == 0 else x2
        pend[n, Q_Y] = y1 if k == 0 else y2
        pend[n, Q_U] = u1 if k == 0 else u2
        pend[n, Q_W] = w1 if k == 0 else w2
        pend[n, Q_M] = child_mass
        pend[n, Q_T] = t
        pend[n, Q_DEPTH] = depth + 1
        pend[n, Q_PARENT] = pid
        pend[n, Q_CURSOR] = cursor
        pend[n, Q_WEIGHT] = 1.0 if real else 0.0
        pend[n, Q_S] = st[5]
        pend[n, Q_SH] = st[6]
        pend[n, Q_ID] = ctr[K_NEXTID]
        ctr[K_NEXTID] += 1
        if real:
            given += child_mass
    return mass - given


@njit(cache=True, error_model="numpy")
def integrate_point(pid, parent, depth, weight, st, t0, cursor, is_main, tcode, fp, tb, cnt, prm, num, geo, ecode,
                    record, rec, vis_node, vis_v, ctr, pend, mp, env, bin_m):
    """Integrate one point from ``st`` at ``t0`` to its end.

    Parameters
    ----------
    pid, parent, depth : int
        Point id (0 main), parent id (-1 for the main point) and branching depth.
    weight : float
        1 for a mass-carrying point, 0 for a tracer.
    st : tuple
        Start state ``(x, y, u, w, M, s, sh)``.
    t0 : float
        Start time (s).
    cursor : int
        Main-path segment to start projections from (sub-points).
    is_main : int
        1: the point stores its path in ``mp`` (main point with spreading); 0: a sub-point, it widens
        ``env``; -1: neither (main point without spreading).
    tcode, fp, tb
        Terrain kernel code (:mod:`runout.pointmass.dispatch`), its parameters and table.
    cnt : ndarray or int
        Counter row (counting build) or 0.
    prm : tuple
        Member parameters (a tuple, see :mod:`runout.pointmass.layout`).
    num, geo : ndarray
        Numerics and grid geometry.
    ecode : literal int
        Effect mask (the slots resolve at compile time).
    record : bool
        Append rows to ``rec``.
    rec : ndarray
        Path records.
    vis_node, vis_v : ndarray
        The member's visit buffers (``ctr[K_NVIS]`` entries used).
    ctr : ndarray of int64
        Member counters (K_*).
    pend : ndarray
        Pending sub-points (FIFO rows).
    mp : ndarray of shape (K, 3)
        Main path (x, y, sh).
    env : ndarray of shape (2, nbins)
        Envelope bins (sub-points only).
    bin_m : float
        Envelope bin length (m).

    Returns
    -------
    tuple
        ``(reason, t_end, state, z_end, z_start, vmax)``. Full buffers set ``ctr[K_OVERFLOW]``.
    """
    t = t0
    dt = num[N_DT]
    tmax = num[N_TMAX]
    m_min = num[N_MIN_MASS] * st[4]
    m_tol = 1e-9 * max(st[4], 1e-300)
    stop_rtol = num[N_STOP_RTOL]
    min_speed = num[N_MIN_SPEED]
    method = int(num[N_METHOD])
    max_sub = int(num[N_MAX_SUB])
    rtol = num[N_RTOL]
    atol_x = num[N_ATOL_X]
    atol_v = num[N_ATOL_V]
    lift_end = num[N_LIFT_END] != 0.0
    g_x0, g_y0, g_inv_dx = geo[G_X0], geo[G_Y0], 1.0 / geo[G_DX]
    g_nc, g_nr = int(geo[G_NCOLS]), int(geo[G_NROWS])
    ru, rw = st[2], st[3]
    at_rest = st[2] == 0.0 and st[3] == 0.0
    d = _eval(st, ru, rw, tcode, fp, tb, cnt, prm, ecode)
    z_start = d[7]
    vmax = d[8]
    reason = REASON_RUNNING
    if d[11] != 0:
        reason = REASON_LEFT_GRID if d[11] == 1 else REASON_NODATA
    elif lift_end and d[9] < 0.0:
        reason = REASON_LIFT_OFF
    moving = np.int64(0)
    nvis = ctr[K_NVIS]
    last = np.int64(-1)
    if nvis + 1 > vis_node.size:
        ctr[K_OVERFLOW] = 1
    else:
        nvis, last = visit(vis_node, vis_v, nvis, last, nearest_node(geo, st[0], st[1]), d[8])
    if is_main == 1:
        _push_main(mp, ctr, st)
    elif is_main == 0:
        cursor = add_to_envelope(env, bin_m, mp, ctr[K_NMAIN], cursor, st[0], st[1])
    if record:
        _record(rec, ctr, t, pid, parent, st, d[7], d[8], moving, weight)
    sh_branch = st[6]
    h_next = dt
    idle = 0
    need_eval = False
    from_rest = False
    while reason == REASON_RUNNING:
        if at_rest:
            z, p, q, a, b, c, status = terrain(tcode, fp, tb, st[0], st[1])
            if slot_static_hold(ecode, cnt, prm, math.sqrt(p * p + q * q)) or idle >= MAX_IDLE_RESTARTS:
                reason = REASON_STOPPED
                break
            ru, rw = -p, -q
            at_rest = False
            need_eval = True
            from_rest = True
            idle += 1
        if need_eval:
            d = _eval(st, ru, rw, tcode, fp, tb, cnt, prm, ecode)
            need_eval = False
            if from_rest:
                # starting from rest along the steepest descent there is no transverse motion for the
                # friction turning rate to destabilise: only the drag terms guard the first step
                d = (d[0], d[1], d[2], d[3], d[4], d[5], d[6], d[7], d[8], d[9], abs(d[14]), d[11], d[12],
                     d[13], d[14], d[15])
                from_rest = False
        remaining = tmax - t
        if remaining <= 1e-12 * max(tmax, 1.0):
            reason = REASON_TIME_LIMIT
            break
        h = min(h_next, dt, remaining)
        event = EV_NONE
        ev_status = 0
        tau = h
        new, de = st, d
        if not at_rest and d[12] > 0.0 and d[8] < QS_KAPPA * d[12] * h:
            event, tau, new, de = _final_approach(st, d, h, tcode, fp, tb, cnt, prm, ecode, ru, rw)
        if event == EV_NONE:
            new, de, status, err = advance(method, max_sub, rtol, atol_x, atol_v, st, d, h, m_tol, ru, rw,
                                           tcode, fp, tb, cnt, prm, ecode)
            if method != METHOD_RK4 and status == 0:
                h_next = h * (5.0 if err <= 0.0 else min(5.0, max(0.2, 0.9 * err ** -0.2)))
                if err > 1.0 and h > 1e-9 * dt:
                    ctr[K_REJECTED] += 1
                    continue
            if _happened(new, de, status, ru, rw, m_min, lift_end):
                event, ev_status, tau, new, de = locate_event(
                    method, max_sub, rtol, atol_x, atol_v, st, d, h, m_tol, m_min, lift_end, stop_rtol, new, de, status,
                    ru, rw, tcode, fp, tb, cnt, prm, ecode)
            elif min_speed > 0.0 and de[8] < min_speed and de[8] < d[8]:
                event = EV_SLOW
        # -- accept ---------------------------------------------------------------------------------
        v_start = d[8]
        old = st
        st = new
        d = de
        t += tau
        if tau > 0.0:
            ctr[K_STEPS] += 1
        if tau > 1e-12 * dt:
            idle = 0
        if de[8] > vmax:
            vmax = de[8]
        if de[9] < 0.0:
            ctr[K_LIFT] += 1
        # visits along the step, written out here: helpers taking the arrays would cost reference counts
        n_samples = segment_samples(g_inv_dx, old[0], old[1], st[0], st[1])
        if nvis + n_samples > vis_node.size:
            ctr[K_OVERFLOW] = 1
            n_samples = 0
        inv_n = 1.0 / max(n_samples, 1)
        for k in range(1, n_samples + 1):
            f = k * inv_n
            node = nearest_node_xy(g_x0, g_y0, g_inv_dx, g_nc, g_nr, old[0] + f * (st[0] - old[0]),
                                   old[1] + f * (st[1] - old[1]))
            speed = v_start + f * (de[8] - v_start)
            if last >= 0 and vis_node[last] == node:
                if speed > vis_v[last]:
                    vis_v[last] = speed
            else:
                vis_node[nvis] = node
                vis_v[nvis] = speed
                last = nvis
                nvis += 1
        if is_main == 1:
            _push_main(mp, ctr, st)
        elif is_main == 0:
            cursor = add_to_envelope(env, bin_m, mp, ctr[K_NMAIN], cursor, st[0], st[1])
        if event == EV_STATUS:
            reason = REASON_LEFT_GRID if ev_status == 1 else REASON_NODATA
        elif event == EV_LIFT:
            reason = REASON_LIFT_OFF
        elif event == EV_MASS:
            reason = REASON_MASS_EXHAUSTED
        elif event == EV_REVERSAL or event == EV_SLOW or event == EV_QSTOP:
            st = (st[0], st[1], 0.0, 0.0, st[4], st[5], st[6])
            at_rest = True
        elif event == EV_TURN:
            ru, rw = st[2], st[3]
            need_eval = True
        else:
            ru, rw = st[2], st[3]
            if slot_branch_due(ecode, cnt, prm, depth, st[6] - sh_branch):
                zz, p, q, a, b, c, s4 = terrain(tcode, fp, tb, st[0], st[1])
                us = slot_lateral_speed(ecode, cnt, prm, de[8], st[4], math.sqrt(1.0 + p * p + q * q))
                seg = ctr[K_NMAIN] - 2 if is_main == 1 else cursor
                mass = _spawn(st, t, depth, pid, weight, max(seg, 0), us, prm, pend, ctr, tcode, fp, tb)
                sh_branch = st[6]
                if mass != st[4]:
                    st = (st[0], st[1], st[2], st[3], mass, st[5], st[6])
                    need_eval = True
        if record and reason == REASON_RUNNING:
            _record(rec, ctr, t, pid, parent, st, de[7], 0.0 if at_rest else de[8], moving, weight)
    if record:
        _record(rec, ctr, t, pid, parent, st, d[7], 0.0 if at_rest else d[8], reason, weight)
    ctr[K_NVIS] = nvis
    return reason, t, st, d[7], z_start, vmax
