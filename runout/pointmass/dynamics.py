r"""Equations of motion of a mass point on a surface z = f(x, y) (physics.md §2.1-2.3, exact).

With ``p = f_x``, ``q = f_y``, ``W^2 = 1 + p^2 + q^2``, horizontal velocity ``(u, w)``,
``zdot = p u + q w``, speed ``V = sqrt(u^2 + w^2 + zdot^2)`` and
``Q = f_xx u^2 + 2 f_xy u w + f_yy w^2``:

.. math::

    \ddot x = -\frac{(g + Q) p}{W^2} - \frac{\mu N}{M}\,\frac{u}{V} - (b + c V + k_m)\, u, \qquad
    \ddot y = -\frac{(g + Q) q}{W^2} - \frac{\mu N}{M}\,\frac{w}{V} - (b + c V + k_m)\, w

where ``(g + Q)/W`` is the constraint (normal) force per unit mass that keeps the point on the surface.
Any tangential force adds its horizontal components directly (derivation in docs/pointmass.md), so the
resistance ``R v / V`` and the momentum term of entrained mass ``-v dM/dt`` enter as written. The
Coulomb term uses the normal force of the ``normal_force`` slot (the ``curvature`` effect): ``(g + Q)/W`` with the centripetal term,
``g/W = g cos(theta)`` without it. The kinematic ``Q`` in the driving term is always kept: dropping it
would break the conservation of ``V^2/2 + g z`` of frictionless motion.

**Signed speed.** Inside one step the velocity is measured against a reference direction
``(ru, rw)`` (the velocity at the start of the step): ``V_s = sign(v . r) |v|``. Resistance is written
with ``V_s`` (``mu N e``, ``e = v / V_s``; ``c V_s v``), which continues the solution smoothly through a
stop (the velocity reversal is then a simple root of ``v . r`` that the event locator finds). In an
ordinary step ``V_s = |v|``.
"""

from __future__ import annotations

import math

from numba import njit

from runout.pointmass.entrainment import entrainment_slot
from runout.pointmass.layout import GRAVITY, ST_M, ST_U, ST_W, ST_X, ST_Y
from runout.pointmass.resistance import (
    friction_slot,
    normal_force_slot,
    turbulent_drag_slot,
    viscous_drag_slot,
)
from runout.pointmass.surfaces import surface_inline

#: below this speed (m/s) the resistance direction is taken from the reference direction
V_TINY = 1e-12
#: cap of the friction turning rate in the stiffness estimate (1/s): at dt = 0.05 s at most 50 sub-steps
FRICTION_TURN_RATE_MAX = 1000.0


@njit(cache=True, error_model="numpy")
def rhs(st, ref, ter, prm):
    """Time derivatives of the state of one point and the quantities the integrator checks.

    Parameters
    ----------
    st : tuple
        State ``(x, y, u, w, M, s, sh)`` (``layout.ST_*``): horizontal position (m), horizontal velocity
        (m/s), mass (kg), slid and horizontal path lengths (m, not read here).
    ref : tuple
        Reference direction ``(ru, rw)`` of the step (horizontal, any length).
    ter : tuple
        Terrain ``(tcode, fp, tb)`` (:mod:`runout.pointmass.surfaces`).
    prm : ndarray
        Member parameter row (effect switches and parameters, :mod:`runout.pointmass.layout`); the slots
        (friction, normal force, viscous, turbulent, entrainment) call the active effects' laws or no-ops.

    Returns
    -------
    tuple
        The derivative (``layout.D_*``): ``(dx, dy, du, dw, dM, ds, dsh, z, speed, n_true, stiffness,
        status, friction, dV/dt, b', c)``: derivatives of position, velocity, mass, slid distance ``s``
        and horizontal distance ``sh``; elevation; ``|v|``; the constraint normal force per unit mass
        ``(g + Q)/W`` (negative: lift-off); a stiffness rate ``b + 2 c V + |k_m| + mu N / (M V)`` (1/s)
        for the step-size guard (the last term is the rate at which Coulomb friction turns the
        direction of a slow mass); terrain status (0 valid); the Coulomb deceleration ``mu N / M``; the
        rate of change of the speed; the speed-proportional deceleration coefficient ``b' = b + k_m``
        (1/s) and ``c`` (1/m), for the final approach to a stop.
    """
    x, y, u, w, mass = st[ST_X], st[ST_Y], st[ST_U], st[ST_W], st[ST_M]
    ru, rw = ref
    z, p, q, pxx, pxy, pyy, status = surface_inline(ter, x, y)
    if status != 0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, z, 0.0, 0.0, 0.0, status, 0.0, 0.0, 0.0, 0.0
    w2 = 1.0 + p * p + q * q
    wn = math.sqrt(w2)
    inv_w = 1.0 / wn
    zdot = p * u + q * w
    hspeed = math.sqrt(u * u + w * w)
    speed = math.sqrt(u * u + w * w + zdot * zdot)
    q_curv = pxx * u * u + 2.0 * pxy * u * w + pyy * w * w
    n_true = (GRAVITY + q_curv) * inv_w
    sign = 1.0 if u * ru + w * rw >= 0.0 else -1.0
    vs = sign * speed
    if speed > V_TINY:
        inv_speed = 1.0 / speed
        eu = sign * u * inv_speed
        ew = sign * w * inv_speed
    else:
        inv_speed = 1.0 / V_TINY
        rz = p * ru + q * rw
        rn = math.sqrt(ru * ru + rw * rw + rz * rz)
        if rn > 0.0:
            eu = ru / rn
            ew = rw / rn
        else:
            eu = 0.0
            ew = 0.0
    n_fric = normal_force_slot(prm, q_curv, wn)
    fric = friction_slot(prm, n_fric)
    b = viscous_drag_slot(prm, mass)
    c = turbulent_drag_slot(prm, mass)
    dmass, km = entrainment_slot(prm, vs, mass)
    drag = b + c * vs + km
    gw = n_true * inv_w
    du = -gw * p - fric * eu - drag * u
    dw = -gw * q - fric * ew - drag * w
    # stiffness rate for the RK4 sub-step guard: drag b + 2 c V, the momentum term, and the Coulomb
    # friction's turning rate mu N / (M V) of the direction of motion (stiff as V -> 0; capped, since
    # below ~fric / cap the remaining kinetic energy is negligible and a start from rest has no
    # transverse motion to destabilise)
    stiff = b + 2.0 * c * speed + abs(km) + min(fric * inv_speed, FRICTION_TURN_RATE_MAX)
    # rate of change of the speed, dV/dt = v . a / V (a: the 3-D acceleration on the surface)
    zddot = p * du + q * dw + q_curv
    dvdt = (u * du + w * dw + zdot * zddot) * inv_speed if speed > V_TINY else 0.0
    return u, w, du, dw, dmass, vs, sign * hspeed, z, speed, n_true, stiff, 0, fric, dvdt, b + km, c
