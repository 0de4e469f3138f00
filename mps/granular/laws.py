r"""Per-contact force laws: the slots the contact stage is specialised on (physics.md §3).

Each slot has a law for the effect and a no-op for its absence; the contact kernels are compiled per
combination (:mod:`mps.granular.specialised`), so an absent effect is never evaluated. All laws take
and return scalars (no allocation in the hot loop) and follow one sign convention: ``n`` is the unit
normal from particle i to its partner j, ``vn`` the overlap rate (positive when approaching), vectors
are relative quantities of i with respect to j, and returned forces and moments act on i (j receives
the opposite).

Energy bookkeeping: every law returns the elastic energy it stores and the energy it dissipated in
this step, computed as the work the contact takes out of the motion minus the change of the energy
stored in its spring, :math:`D = -F\cdot u\,\Delta t - \Delta E`, booked as *damping* while the spring
holds and as *sliding* / *rolling* / *twisting* while it is capped.

References: Cundall & Strack (1979) for the spring–dashpot and the tangential history spring;
Jiang, Yu & Harris (2005) and Jiang, Shen & Wang (2015) for rolling resistance; Luding (2008) for the
elastic–plastic twisting spring; Tsuji et al. (1992) / the LIGGGHTS form for Hertz damping.
"""

from __future__ import annotations

import math

from numba import njit

from mps.granular.materials import (
    BETA,
    DAMPING_RATIO,
    GT_RATIO,
    HERTZ_COEF,
    KN_CONST,
    KN_PER_MASS,
    KT_RATIO,
    MU,
    MU_TWIST,
    ROLL_K,
    ROLL_Y,
    TWIST_K,
    ZETA,
)

SQRT_5_6 = math.sqrt(5.0 / 6.0)


# -- normal -----------------------------------------------------------------------------------------
@njit(cache=True, inline="always")
def normal_linear(p, delta, vn, m_eff, r_eff):
    r"""Linear spring–dashpot, clipped to no attraction.

    .. math:: F_n = \max(0,\ k_n \delta + \gamma_n \dot\delta), \quad k_n = k_0 + m^* K, \quad
              \gamma_n = 2\zeta_d\sqrt{m^* k_n}

    Returns
    -------
    fn, kn, gn, elastic, power
        Normal force magnitude (repulsive, >= 0), stiffness, damping coefficient, spring energy
        :math:`k_n\delta^2/2` and dissipated power (:math:`\gamma_n\dot\delta^2`, or the spring power
        :math:`-k_n\delta\dot\delta` while clipped).
    """
    kn = p[KN_CONST] + p[KN_PER_MASS] * m_eff
    gn = 2.0 * p[DAMPING_RATIO] * math.sqrt(m_eff * kn)
    spring = kn * delta
    fn = spring + gn * vn
    if fn > 0.0:
        power = gn * vn * vn
    else:
        fn = 0.0
        power = -spring * vn
    return fn, kn, gn, 0.5 * spring * delta, power


@njit(cache=True, inline="always")
def normal_hertz(p, delta, vn, m_eff, r_eff):
    r"""Hertz spring with the velocity dashpot of LIGGGHTS, clipped to no attraction.

    .. math:: F_n = \max\left(0,\ \tfrac43 E^*\sqrt{R^*}\,\delta^{3/2}
              + 2\sqrt{5/6}\,\zeta_d \sqrt{m^* S_n}\,\dot\delta\right),\quad S_n = 2E^*\sqrt{R^*\delta}

    Returns the same five values as :func:`normal_linear`; ``kn`` is the tangent stiffness S_n.
    """
    root = math.sqrt(delta)
    kh = p[HERTZ_COEF] * math.sqrt(r_eff)
    spring = kh * delta * root
    kn = 1.5 * kh * root
    gn = 2.0 * SQRT_5_6 * p[DAMPING_RATIO] * math.sqrt(m_eff * kn)
    fn = spring + gn * vn
    if fn > 0.0:
        power = gn * vn * vn
    else:
        fn = 0.0
        power = -spring * vn
    return fn, kn, gn, 0.4 * spring * delta, power


# -- tangential -------------------------------------------------------------------------------------
@njit(cache=True, inline="always")
def _rotate_into_plane(hx, hy, hz, nx, ny, nz):
    """Project a history vector onto the plane normal to n and restore its length."""
    old2 = hx * hx + hy * hy + hz * hz
    dot = hx * nx + hy * ny + hz * nz
    px = hx - dot * nx
    py = hy - dot * ny
    pz = hz - dot * nz
    new2 = px * px + py * py + pz * pz
    if new2 > 0.0:
        scale = math.sqrt(old2 / new2)
        px *= scale
        py *= scale
        pz *= scale
    return px, py, pz, old2


@njit(cache=True, inline="always")
def _capped_spring(hx, hy, hz, nx, ny, nz, vx, vy, vz, k, c, cap, dt):
    r"""One step of a history spring with a dashpot and a magnitude cap, in the plane normal to n.

    .. math:: \xi \leftarrow R(\xi) + v\Delta t,\quad F = -k\xi - c v,\quad
              |F| \le F_{max} \ (\text{else } F \leftarrow F_{max}\hat F,\ \xi = -F/k)

    The common form of the tangential (Cundall & Strack) and rolling (Jiang et al.) springs.

    Returns
    -------
    fx, fy, fz, hx, hy, hz, elastic, damped, capped_loss
        Force (or moment), new history, stored energy :math:`k|\xi|^2/2`, and the dissipated energy
        :math:`-F\cdot v\Delta t - \Delta E` booked as damping while the spring holds, else as the
        capped loss (sliding, rolling).
    """
    hx, hy, hz, old2 = _rotate_into_plane(hx, hy, hz, nx, ny, nz)
    hx += vx * dt
    hy += vy * dt
    hz += vz * dt
    fx = -k * hx - c * vx
    fy = -k * hy - c * vy
    fz = -k * hz - c * vz
    f2 = fx * fx + fy * fy + fz * fz
    capped = f2 > cap * cap
    if capped:
        scale = cap / math.sqrt(f2)
        fx *= scale
        fy *= scale
        fz *= scale
        inv = -1.0 / k
        hx = fx * inv
        hy = fy * inv
        hz = fz * inv
    elastic = 0.5 * k * (hx * hx + hy * hy + hz * hz)
    lost = -(fx * vx + fy * vy + fz * vz) * dt - (elastic - 0.5 * k * old2)
    if capped:
        return fx, fy, fz, hx, hy, hz, elastic, 0.0, lost
    return fx, fy, fz, hx, hy, hz, elastic, lost, 0.0


@njit(cache=True, inline="always")
def tangential_coulomb(p, nx, ny, nz, vtx, vty, vtz, fn, kn, gn, hx, hy, hz, dt):
    r"""Tangential history spring with a Coulomb limit.

    .. math:: \xi \leftarrow R(\xi) + v_t\Delta t,\quad F_t = -k_t\xi - \gamma_t v_t,\quad
              |F_t| \le \mu F_n \ (\text{else } F_t \leftarrow \mu F_n \hat F_t,\ \xi = -F_t/k_t)

    ``R`` rotates the spring into the current tangent plane keeping its length.

    Returns
    -------
    ftx, fty, ftz, hx, hy, hz, elastic, damped, slid
    """
    return _capped_spring(hx, hy, hz, nx, ny, nz, vtx, vty, vtz, p[KT_RATIO] * kn, p[GT_RATIO] * gn,
                          p[MU] * fn, dt)


@njit(cache=True, inline="always")
def tangential_none(p, nx, ny, nz, vtx, vty, vtz, fn, kn, gn, hx, hy, hz, dt):
    """No tangential force (``sliding_friction`` absent)."""
    return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0


# -- rolling ----------------------------------------------------------------------------------------
@njit(cache=True, inline="always")
def rolling_jiang(p, nx, ny, nz, wx, wy, wz, fn, kn, gn, rbar, hx, hy, hz, dt):
    r"""Elastic–plastic rolling resistance after Jiang et al. (contact-width model).

    The rolling part of the relative angular velocity :math:`\omega_r = \omega - (\omega\cdot n)n`
    (``w`` is :math:`\omega_i - \omega_j`) loads an angular spring :math:`\theta_r`:

    .. math:: \theta_r \leftarrow R(\theta_r) + \omega_r\Delta t,\quad
              M_r = -k_r\theta_r - c_r\omega_r,\quad |M_r| \le M_y
              \ (\text{else } M_r \leftarrow M_y\hat M_r,\ \theta_r = -M_r/k_r)

    with :math:`k_r, c_r, M_y` from the pair table (:mod:`mps.granular.materials`).

    Returns
    -------
    mx, my, mz, hx, hy, hz, elastic, damped, rolled
    """
    dot = wx * nx + wy * ny + wz * nz
    rx = wx - dot * nx
    ry = wy - dot * ny
    rz = wz - dot * nz
    width = p[BETA] * rbar
    geometry = width * width * p[ROLL_K]
    kr = kn * geometry
    cr = gn * geometry
    yield_moment = p[ZETA] * fn * width * p[ROLL_Y]
    return _capped_spring(hx, hy, hz, nx, ny, nz, rx, ry, rz, kr, cr, yield_moment, dt)


@njit(cache=True, inline="always")
def rolling_none(p, nx, ny, nz, wx, wy, wz, fn, kn, gn, rbar, hx, hy, hz, dt):
    """No rolling resistance (``rolling_resistance`` absent)."""
    return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0


# -- twisting ---------------------------------------------------------------------------------------
@njit(cache=True, inline="always")
def twisting_spring(p, nx, ny, nz, wx, wy, wz, fn, kn, gn, rbar, phi, dt):
    r"""Elastic–plastic twisting resistance about the contact normal (Luding 2008 form).

    .. math:: \phi \leftarrow \phi + (\omega\cdot n)\Delta t,\quad M_t = -k_{tw}\phi - c_{tw}\,\omega\cdot n,
              \quad |M_t| \le \mu_{tw} F_n \bar r,\quad k_{tw} = f\,k_t\bar r^2,\ c_{tw} = f\,\gamma_t\bar r^2

    Returns
    -------
    mx, my, mz, phi, elastic, damped, twisted
    """
    spin = wx * nx + wy * ny + wz * nz
    geometry = p[TWIST_K] * rbar * rbar
    k = p[KT_RATIO] * kn * geometry
    c = p[GT_RATIO] * gn * geometry
    yield_moment = p[MU_TWIST] * fn * rbar
    old = 0.5 * k * phi * phi
    phi += spin * dt
    m = -k * phi - c * spin
    capped = abs(m) > yield_moment
    if capped:
        m = yield_moment if m > 0.0 else -yield_moment
        phi = -m / k
    elastic = 0.5 * k * phi * phi
    lost = -m * spin * dt - (elastic - old)
    if capped:
        return m * nx, m * ny, m * nz, phi, elastic, 0.0, lost
    return m * nx, m * ny, m * nz, phi, elastic, lost, 0.0


@njit(cache=True, inline="always")
def twisting_none(p, nx, ny, nz, wx, wy, wz, fn, kn, gn, rbar, phi, dt):
    """No twisting resistance (``twisting_resistance`` absent)."""
    return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
