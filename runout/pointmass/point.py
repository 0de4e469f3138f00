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

from runout.pointmass.dynamics import rhs
from runout.pointmass.events import (
    EV_LIFT,
    EV_MASS,
    EV_NONE,
    EV_QSTOP,
    EV_REJECTED,
    EV_REVERSAL,
    EV_SLOW,
    EV_STATUS,
    EV_TURN,
    QS_KAPPA,
    final_approach,
    happened,
    locate_event,
)
from runout.pointmass.layout import (
    D_FRICTION,
    D_NORMAL,
    D_SPEED,
    D_STATUS,
    D_Z,
    G_DX,
    G_NCOLS,
    G_NROWS,
    G_X0,
    G_Y0,
    GRAVITY,
    K_DROPPED,
    K_LIFT,
    K_NEXTID,
    K_NMAIN,
    K_NPEND,
    K_NREC,
    K_NVIS,
    K_OVERFLOW,
    K_REJECTED,
    K_STEPS,
    N_DT,
    N_LIFT_END,
    N_LIFT_HEIGHT,
    N_MIN_MASS,
    N_MIN_SPEED,
    N_STOP_RTOL,
    N_TMAX,
    P_SP_MAXPTS,
    P_SP_OFFSET,
    P_SP_SHARE,
    Q_CURSOR,
    Q_DEPTH,
    Q_ID,
    Q_M,
    Q_PARENT,
    Q_S,
    Q_SH,
    Q_T,
    Q_U,
    Q_W,
    Q_WEIGHT,
    Q_X,
    Q_Y,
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
    ST_M,
    ST_S,
    ST_SH,
    ST_U,
    ST_W,
    ST_X,
    ST_Y,
)
from runout.pointmass.rasterize import (
    nearest_node,
    nearest_node_xy,
    segment_samples,
    visit,
)
from runout.pointmass.resistance import static_hold_slot
from runout.pointmass.spreading import (
    add_to_envelope,
    branch_due_slot,
    lateral_children,
    lateral_speed_slot,
)
from runout.pointmass.steppers import advance, settings
from runout.pointmass.surfaces import surface_at

#: consecutive restarts from rest without progress after which the point counts as stopped
MAX_IDLE_RESTARTS = 8


#: what ``is_main`` of a point means for its path: stored as the main path, widening the envelope, neither
MAIN_STORED = 1
SUB_POINT = 0
MAIN_PLAIN = -1


@njit(cache=True, error_model="numpy")
def _launch(ter, st, t):
    """The launch of a free point from ``st`` at time ``t``: ``(x, y, z, u, w, zdot, t)``."""
    z, p, q, a, b, c, status = surface_at(ter, st[ST_X], st[ST_Y])
    return st[ST_X], st[ST_Y], z, st[ST_U], st[ST_W], p * st[ST_U] + q * st[ST_W], t


@njit(cache=True, error_model="numpy")
def _flight_height(ter, launch, t):
    r"""Height above the surface at time ``t`` of a free point launched at ``launch`` (:func:`_launch`).

    The point flies on its ballistic parabola ``x = x_0 + u_0 	au``, ``y = y_0 + w_0 	au``,
    ``z = z_0 + \dot z_0 	au - g 	au^2 / 2`` (no resistance in the air); the height is
    ``z - f(x, y)``, 0 off the valid surface.
    """
    x0, y0, z0, u0, w0, zdot0, t0 = launch
    tf = t - t0
    xb = x0 + u0 * tf
    yb = y0 + w0 * tf
    zs, p, q, a, b, c, status = surface_at(ter, xb, yb)
    if status != 0:
        return 0.0
    return z0 + zdot0 * tf - 0.5 * GRAVITY * tf * tf - zs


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
    mp[n, 0] = st[ST_X]
    mp[n, 1] = st[ST_Y]
    mp[n, 2] = st[ST_SH]
    ctr[K_NMAIN] = n + 1


@njit(cache=True, inline="always", error_model="numpy")
def _track(is_main, mp, env, bin_m, ctr, cursor, st):
    """Store the point's position on the main path (main point) or widen the envelope (sub-point)."""
    if is_main == MAIN_STORED:
        _push_main(mp, ctr, st)
    elif is_main == SUB_POINT:
        cursor = add_to_envelope(env, bin_m, mp, ctr[K_NMAIN], cursor, st[ST_X], st[ST_Y])
    return cursor


@njit(cache=True, error_model="numpy")
def _record(rec, ctr, t, pid, parent, st, z, speed, reason, weight):
    n = ctr[K_NREC]
    ctr[K_NREC] = n + 1
    if n < rec.shape[0]:
        rec[n, R_T] = t
        rec[n, R_ID] = pid
        rec[n, R_PARENT] = parent
        rec[n, R_X] = st[ST_X]
        rec[n, R_Y] = st[ST_Y]
        rec[n, R_Z] = z
        rec[n, R_S] = st[ST_S]
        rec[n, R_SH] = st[ST_SH]
        rec[n, R_V] = speed
        rec[n, R_M] = st[ST_M]
        rec[n, R_REASON] = reason
        rec[n, R_WEIGHT] = weight


@njit(cache=True, inline="always", error_model="numpy")
def _visit_step(geo, vis_node, vis_v, nvis, last, ctr, old, st, v_start, v_end):
    """Visits along an accepted step from ``old`` to ``st`` (half-cell samples, speed interpolated).

    Returns ``(nvis, last)``; a full buffer sets ``ctr[K_OVERFLOW]`` (the member is rerun).
    """
    g_x0, g_y0, g_inv_dx = geo[G_X0], geo[G_Y0], 1.0 / geo[G_DX]
    g_nc, g_nr = int(geo[G_NCOLS]), int(geo[G_NROWS])
    n_samples = segment_samples(g_inv_dx, old[ST_X], old[ST_Y], st[ST_X], st[ST_Y])
    if nvis + n_samples > vis_node.size:
        ctr[K_OVERFLOW] = 1
        n_samples = 0
    inv_n = 1.0 / max(n_samples, 1)
    for k in range(1, n_samples + 1):
        f = k * inv_n
        node = nearest_node_xy(g_x0, g_y0, g_inv_dx, g_nc, g_nr, old[ST_X] + f * (st[ST_X] - old[ST_X]),
                               old[ST_Y] + f * (st[ST_Y] - old[ST_Y]))
        speed = v_start + f * (v_end - v_start)
        if last >= 0 and vis_node[last] == node:
            if speed > vis_v[last]:
                vis_v[last] = speed
        else:
            vis_node[nvis] = node
            vis_v[nvis] = speed
            last = nvis
            nvis += 1
    return nvis, last


@njit(cache=True, inline="always", error_model="numpy")
def _trial_step(tol, cfg, st, d, h, h_next, dt, ref, ter, prm, lim):
    """Try one step of length ``h`` from ``st``; returns ``(event, status, tau, state, derivative, h_next)``.

    The closed-form final approach when it applies; else a step of the integrator, its error control
    (dopri5: the next step length; a rejected step returns EV_REJECTED) and its events, located.
    """
    event = EV_NONE
    ev_status = 0
    tau = h
    new, de = st, d
    if d[D_FRICTION] > 0.0 and d[D_SPEED] < QS_KAPPA * d[D_FRICTION] * h:
        event, tau, new, de = final_approach(st, d, h, ref, ter, prm)
    if event == EV_NONE:
        new, de, status, err = advance(tol, cfg, st, d, h, ref, ter, prm)
        if tol is not None and status == 0:
            h_next = h * (5.0 if err <= 0.0 else min(5.0, max(0.2, 0.9 * err ** -0.2)))
            if err > 1.0 and h > 1e-9 * dt:
                return EV_REJECTED, 0, tau, new, de, h_next
        if happened(new, de, status, ref, lim):
            event, ev_status, tau, new, de = locate_event(tol, cfg, st, d, h, new, de, status, ref, ter, prm, lim)
        elif lim[3] > 0.0 and de[D_SPEED] < lim[3] and de[D_SPEED] < d[D_SPEED]:
            event = EV_SLOW
    return event, ev_status, tau, new, de, h_next


@njit(cache=True, error_model="numpy")
def _spawn(st, t, depth, pid, weight, cursor, us, prm, pend, ctr, ter):
    """Spawn the two children of a branching point; returns the parent's new mass."""
    x, y, u, w, mass = st[ST_X], st[ST_Y], st[ST_U], st[ST_W], st[ST_M]
    z, p, q, a, b, c, status = surface_at(ter, x, y)
    if status != 0:
        return mass
    x1, y1, u1, w1, x2, y2, u2, w2, ok = lateral_children(x, y, u, w, p, q, prm[P_SP_OFFSET], us, ter)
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
        pend[n, Q_S] = st[ST_S]
        pend[n, Q_SH] = st[ST_SH]
        pend[n, Q_ID] = ctr[K_NEXTID]
        ctr[K_NEXTID] += 1
        if real:
            given += child_mass
    return mass - given


@njit(cache=True, error_model="numpy")
def _branch(pt, cursor, st, de, t, ter, prm, pend, ctr):
    """Spawn the children of a point whose branching is due; returns ``(state, need_eval)``."""
    pid, parent, depth, weight, _cursor0, is_main = pt
    zz, p, q, a, b, c, _status = surface_at(ter, st[ST_X], st[ST_Y])
    us = lateral_speed_slot(prm, de[D_SPEED], st[ST_M], math.sqrt(1.0 + p * p + q * q))
    seg = ctr[K_NMAIN] - 2 if is_main == MAIN_STORED else cursor
    mass = _spawn(st, t, depth, pid, weight, max(seg, 0), us, prm, pend, ctr, ter)
    if mass != st[ST_M]:
        return (st[ST_X], st[ST_Y], st[ST_U], st[ST_W], mass, st[ST_S], st[ST_SH]), True
    return st, False


@njit(cache=True, inline="always", error_model="numpy")
def _status_reason(status):
    return REASON_LEFT_GRID if status == 1 else REASON_NODATA


@njit(cache=True, error_model="numpy")
def integrate_point(tol, pt, st, t0, inp, bufs, opts):
    """Integrate one point from ``st`` at ``t0`` to its end.

    Parameters
    ----------
    tol : tuple or None
        The integrator: None for RK4, else the Dormand-Prince tolerances (``steppers.advance``; an
        argument of its own, so that numba compiles only the integrator a kernel is called for).
    pt : tuple
        The point: ``(pid, parent, depth, weight, cursor, is_main)``: point id (0 main), parent id (-1
        for the main point), branching depth, weight (1 mass-carrying, 0 tracer), the main-path segment
        to start projections from (sub-points) and what its path is for (:data:`MAIN_STORED`: the main
        point with spreading stores it in ``mp``; :data:`SUB_POINT`: it widens ``env``;
        :data:`MAIN_PLAIN`: neither).
    st : tuple
        Start state ``(x, y, u, w, M, s, sh)`` (``layout.ST_*``).
    t0 : float
        Start time (s).
    inp : tuple
        The member's inputs ``(ter, prm, num, geo)``: terrain (:mod:`runout.pointmass.surfaces`),
        parameter row, numerics and grid geometry (``layout.N_*``, ``layout.G_*``).
    bufs : tuple
        The member's buffers ``(rec, vis_node, vis_v, ctr, pend, mp, env)``: path records, visit
        buffers (``ctr[K_NVIS]`` entries used), counters (``layout.K_*``), pending sub-points
        (``layout.Q_*``), main path (x, y, sh) and envelope bins.
    opts : tuple
        ``(record, bin_m)``: append rows to ``rec``; the envelope bin length (m).

    Returns
    -------
    tuple
        ``(reason, t_end, state, z_end, z_start, vmax)``. Full buffers set ``ctr[K_OVERFLOW]``.
    """
    pid, parent, depth, weight, cursor, is_main = pt
    ter, prm, num, geo = inp
    rec, vis_node, vis_v, ctr, pend, mp, env = bufs
    record, bin_m = opts
    t = t0
    dt = num[N_DT]
    tmax = num[N_TMAX]
    lift_end = num[N_LIFT_END] != 0.0
    lift_height = num[N_LIFT_HEIGHT]
    # exact surfaces: lift-off is the event N < 0 (located); DEMs: the flight height exceeds lift_height
    lift_exact = lift_end and lift_height <= 0.0
    lift_hop = lift_end and lift_height > 0.0
    flying = False
    launch = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    flight = 0.0
    lim = (num[N_MIN_MASS] * st[ST_M], lift_exact, num[N_STOP_RTOL], num[N_MIN_SPEED])
    cfg = settings(num, 1e-9 * max(st[ST_M], 1e-300))
    ref = (st[ST_U], st[ST_W])
    at_rest = st[ST_U] == 0.0 and st[ST_W] == 0.0
    d = rhs(st, ref, ter, prm)
    z_start = d[D_Z]
    vmax = d[D_SPEED]
    reason = REASON_RUNNING
    if d[D_STATUS] != 0:
        reason = _status_reason(d[D_STATUS])
    elif lift_exact and d[D_NORMAL] < 0.0:
        reason = REASON_LIFT_OFF
    moving = np.int64(0)
    nvis = ctr[K_NVIS]
    last = np.int64(-1)
    if nvis + 1 > vis_node.size:
        ctr[K_OVERFLOW] = 1
    else:
        nvis, last = visit(vis_node, vis_v, nvis, last, nearest_node(geo, st[ST_X], st[ST_Y]), d[D_SPEED])
    cursor = _track(is_main, mp, env, bin_m, ctr, cursor, st)
    if record:
        _record(rec, ctr, t, pid, parent, st, d[D_Z], d[D_SPEED], moving, weight)
    sh_branch = st[ST_SH]
    h_next = dt
    idle = 0
    need_eval = False
    from_rest = False
    while reason == REASON_RUNNING:
        # -- at rest: the static check, or a start along the steepest descent ---------------------------
        if at_rest:
            z, p, q, a, b, c, status = surface_at(ter, st[ST_X], st[ST_Y])
            if static_hold_slot(prm, math.sqrt(p * p + q * q)) or idle >= MAX_IDLE_RESTARTS:
                reason = REASON_STOPPED
                break
            ref = (-p, -q)
            at_rest = False
            need_eval = True
            from_rest = True
            idle += 1
        if need_eval:
            d = rhs(st, ref, ter, prm)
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
        # -- step --------------------------------------------------------------------------------------
        event, ev_status, tau, new, de, h_next = _trial_step(tol, cfg, st, d, h, h_next, dt, ref, ter, prm, lim)
        if event == EV_REJECTED:
            ctr[K_REJECTED] += 1
            continue
        # -- accept ------------------------------------------------------------------------------------
        v_start = d[D_SPEED]
        old = st
        st = new
        d = de
        t += tau
        if tau > 0.0:
            ctr[K_STEPS] += 1
        if tau > 1e-12 * dt:
            idle = 0
        if de[D_SPEED] > vmax:
            vmax = de[D_SPEED]
        if de[D_NORMAL] < 0.0:
            ctr[K_LIFT] += 1
        if lift_hop:
            # the free point launched where the normal force turned negative: flying, landed, or away
            flight = _flight_height(ter, launch, t) if flying else 0.0
            if flying and flight <= 0.0:
                flying = False
            if not flying and de[D_NORMAL] < 0.0:
                flying = True
                launch = _launch(ter, st, t)
        nvis, last = _visit_step(geo, vis_node, vis_v, nvis, last, ctr, old, st, v_start, de[D_SPEED])
        cursor = _track(is_main, mp, env, bin_m, ctr, cursor, st)
        # -- events and branching -------------------------------------------------------------------------
        if event == EV_STATUS:
            reason = _status_reason(ev_status)
        elif event == EV_LIFT:
            reason = REASON_LIFT_OFF
        elif event == EV_MASS:
            reason = REASON_MASS_EXHAUSTED
        elif lift_hop and flight > lift_height:
            reason = REASON_LIFT_OFF
        elif event == EV_REVERSAL or event == EV_SLOW or event == EV_QSTOP:
            st = (st[ST_X], st[ST_Y], 0.0, 0.0, st[ST_M], st[ST_S], st[ST_SH])
            at_rest = True
        elif event == EV_TURN:
            ref = (st[ST_U], st[ST_W])
            need_eval = True
        else:
            ref = (st[ST_U], st[ST_W])
            if branch_due_slot(prm, depth, st[ST_SH] - sh_branch):
                sh_branch = st[ST_SH]
                st, need_eval = _branch(pt, cursor, st, de, t, ter, prm, pend, ctr)
        if record and reason == REASON_RUNNING:
            _record(rec, ctr, t, pid, parent, st, de[D_Z], 0.0 if at_rest else de[D_SPEED], moving, weight)
    if record:
        _record(rec, ctr, t, pid, parent, st, d[D_Z], 0.0 if at_rest else d[D_SPEED], reason, weight)
    ctr[K_NVIS] = nvis
    return reason, t, st, d[D_Z], z_start, vmax
