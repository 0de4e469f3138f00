r"""Numba kernels of the depth-averaged flow: one SSP-RK2 (Heun) step over the active cells.

State on the horizontal raster (cell = DEM node, area dx²), per unit density:

* ``H`` = h / cos θ, the flow volume per horizontal area (h: thickness normal to the slope);
* ``QX, QY`` = H u, H v, with (u, v) the horizontal components of the surface-tangent velocity.

Equations (docs/flow.md derives them; c = cos θ, W = 1/c, M = I - c² ∇z ∇zᵀ, η = z + c² H):

.. math::

    \partial_t H + \nabla\cdot(H\mathbf u) = 0, \qquad
    \partial_t (H\mathbf u) + \nabla\cdot(H\mathbf u\mathbf u) =
      -g H M \nabla\eta - \frac{\tau_b}{\rho}\,W \frac{\mathbf u}{|\mathbf U|}

with |U| = sqrt(u² + v² + (∇z·u)²) the speed along the surface. The centrifugal part of the normal force
(κ = uᵀ(∇∇z)u) enters σ only, with the ``curvature`` effect; its tangential counterpart -H κ c² ∇z, which
keeps |U| across a bend, is not in the model (explicitly it was unstable on DEM curvature; docs/flow.md).
On an inclined plane
they are exactly the slope-aligned shallow-flow (Savage-Hutter) equations.

Numerics: per face a 1-D Riemann problem in D = c² H with gravity g M_nn (face averages), solved by HLL
with the hydrostatic reconstruction of Audusse et al. (2004, SIAM J. Sci. Comput. 25, 2050) in the form
of Chen & Noelle (2017, SIAM J. Numer. Anal. 55, 758: the face bed min(max(z_L, z_R), min(η_L, η_R)),
which keeps the full bed step under a thin layer) and Audusse's second-order centred source; MUSCL slopes (generalised minmod) of D, the bed, u, v (η = z + D), first order next to dry or
wall cells; the held part of the free-surface jump at a face between two cells at rest goes into an
apparent topography (Bouchut 2004, *Nonlinear stability of finite volume methods for hyperbolic
conservation laws*, §4; Mangeney-Castelnau et al. 2003, JGR 108(B11) 2527), so that Coulomb friction
holds a pile at rest to round-off. That reconstruction is the bed of cells at rest; moving cells (face
speeds from ``FOLLOW_FROM`` on, fully from ``FOLLOW_FULL``) take the bed as the gravity -g H M ∇z of their
own surface gradient, with the face problem on D alone (:func:`_follow_weight`, :func:`_blended_face`):
on DEM terrain the reconstruction's face steps form a staircase of banks along an oblique gully. Friction and drag act implicitly on the speed along the surface:
|U| ← s_c - dt b |U|², s_c = max(0, |U| - dt a), which can stop a cell but never reverses it.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# -- parameter slots of ``params`` (float64 array) -----------------------------------------------------
P_G, P_RHO, P_LAW, P_MU, P_XI, P_TAU0, P_RS0, P_KAPPA, P_RLEN, P_BCONST, P_CURV, P_ENT, P_EB, \
    P_RES, P_DRY, P_THETA, P_HOLD, NPARAMS = range(18)
LAW_COULOMB, LAW_VOELLMY, LAW_SAMOSAT = 0, 1, 2
#: below this D (m) velocities are desingularised (thin fronts)
THIN_M = 1e-3
#: face speeds (|u| + |v|, m/s) from which the bed enters as the terrain-following gravity g H M ∇z of the
#: cells (weight 0 below FOLLOW_FROM: hydrostatic reconstruction; 1 from FOLLOW_FULL; linear between)
FOLLOW_FROM, FOLLOW_FULL = 0.01, 0.1

# -- geometry layers of ``geo`` (float64 array of shape (NGEO, nrows, ncols)) --------------------------
G_Z, G_C2, G_COS, G_ZX, G_ZY, G_HXX, G_HXY, G_HYY, G_GXX, G_GYY, G_GXY, G_C2FX, G_GFX, G_SFX, G_C2FY, G_GFY, \
    G_SFY, G_IC2, G_IC2FX, G_IC2FY, G_KE, G_KW, G_KN, G_KS, G_HXYM, NGEO = range(26)
#: G_HXX, G_HYY, G_HXY / G_HXYM: the bed Hessian of the centrifugal term for flow with u v >= 0 / u v < 0 (the
#: quadratic form through the node's second differences along x, y and the diagonal of that quadrant,
#: :func:`runout.flow.geometry.cell_geometry`)
#: G_C2FX, G_GFX, G_SFX: cos² θ, g M_xx and the slope dz/dx of the face east of a cell (from the bed jump
#: across it, so that the face problem sees the slope the bed reconstruction sees); G_*FY: face north.
#: Derived once per terrain (the kernels would otherwise divide per face and stage): G_IC2 = 1 / c² of the
#: cell, G_IC2FX / G_IC2FY = 1 / c² of the east / north face; G_KE, G_KW, G_KN, G_KS = g M_nn / c² of the
#: east, west, north and south faces of a cell (the cell's own g M_nn / c² where that face is a wall or the
#: grid edge).

# -- per-step outputs (``diag`` float64 array) ------------------------------------------------------
D_OUTFLOW, D_ENTRAINED, D_CLIPPED, D_MAXSPEED, NDIAG = range(5)

#: scratch layers of ``W``: 0-3 primitives, 4-11 slopes, 12 at-rest flag, 13-15 rates, 16-19 stage
#: state, W_SRC.. W_SRC + 3 the cell sources of the momentum equations
W_SRC, NWORK = 20, 24

# -- why :func:`advance` returned -------------------------------------------------------------------
R_GO, R_NO_FLOW, R_DT_COLLAPSED, R_NONFINITE, R_AT_REST, R_KE_STOP, R_MASS_LEFT, R_END = range(8)
#: numerics of :func:`advance` (``nums`` float64 array)
N_CFL, N_DT_MAX, N_T_MAX, N_DT_MIN, N_STOP_KE, N_THRESHOLD, N_MASS_FLOOR, N_CELL, NNUMS = range(9)


@njit(cache=True, inline="always", error_model="numpy")
def _limited(a, b, theta):
    """Generalised minmod slope of the differences a, b (theta in [1, 2]; 1 = minmod)."""
    # branch-free form (the signs of a flow's differences are not predictable): for a, b > 0 it is
    # min(theta a, c, theta b), for a, b < 0 max(theta a, c, theta b), exactly
    c = 0.5 * (a + b)
    m = min(theta * abs(a), abs(c), theta * abs(b))
    m = m if a > 0.0 else -m
    return m if a * b > 0.0 else 0.0


@njit(cache=True, error_model="numpy")
def active_ranges(H, wall, margin, lo, hi, full=True):
    """Per row, the column range [lo, hi] of wet cells grown by ``margin`` cells in both directions.

    Rows without wet cells within ``margin`` rows get lo > hi. Returns the number of active cells.
    ``full=False`` searches the wet cells only inside the current ranges ``lo``, ``hi``: valid after a
    step over those ranges with ``margin`` larger than the cells a step can advance (a flux only crosses
    faces of a wet cell, and a Heun step moves mass by at most two cells), so that the cost per step
    follows the active area, not the grid.
    """
    nr, nc = H.shape
    wlo = np.full(nr, nc, np.int64)
    whi = np.full(nr, -1, np.int64)
    for r in range(nr):
        a, b = (0, nc - 1) if full else (lo[r], hi[r])
        for c in range(a, b + 1):
            if H[r, c] > 0.0:
                if c < wlo[r]:
                    wlo[r] = c
                whi[r] = c
    count = 0
    for r in range(nr):
        a, b = nc, -1
        for rr in range(max(0, r - margin), min(nr, r + margin + 1)):
            if whi[rr] >= 0:
                a = min(a, wlo[rr])
                b = max(b, whi[rr])
        if b >= 0:
            lo[r] = max(0, a - margin)
            hi[r] = min(nc - 1, b + margin)
            count += hi[r] - lo[r] + 1
        else:
            lo[r] = nc
            hi[r] = -1
    return count


@njit(cache=True, inline="always", error_model="numpy")
def _speed(u, v, zx, zy):
    w = zx * u + zy * v
    return math.sqrt(u * u + v * v + w * w)


@njit(cache=True, error_model="numpy")
def max_wave_speed(H, QX, QY, geo, wall, lo, hi, dry):
    """Largest (|u| + sqrt(g_x D)) + (|v| + sqrt(g_y D)) over the active cells (m/s; dt = CFL dx / it)."""
    nr = H.shape[0]
    best = 0.0
    for r in range(nr):
        for c in range(lo[r], hi[r] + 1):
            h = H[r, c]
            if h <= 0.0 or wall[r, c]:
                continue
            d = geo[G_C2, r, c] * h
            s = math.sqrt(geo[G_GXX, r, c] * d) + math.sqrt(geo[G_GYY, r, c] * d)
            if d > dry:
                u = QX[r, c] / h
                v = QY[r, c] / h
                s += abs(u) + abs(v)
            if s > best:
                best = s
    return best


@njit(cache=True, inline="always", error_model="numpy")
def _wet_velocity(d, u, v, dry):
    """``(u, v)`` of a face state, zero where its depth ``d`` is dry (``d <= dry``)."""
    if d <= dry:
        return 0.0, 0.0
    return u, v


@njit(cache=True, inline="always", error_model="numpy")
def _hll(dl, ul, vl, dr, ur, vr, g):
    """HLL flux (mass, normal momentum, tangential momentum) of the shallow-water system in D."""
    if dl <= 0.0 and dr <= 0.0:
        return 0.0, 0.0, 0.0
    cl = math.sqrt(g * dl)
    cr = math.sqrt(g * dr)
    sl = min(ul - cl, ur - cr)
    sr = max(ul + cl, ur + cr)
    f0l, f1l, f2l = dl * ul, dl * ul * ul + 0.5 * g * dl * dl, dl * ul * vl
    f0r, f1r, f2r = dr * ur, dr * ur * ur + 0.5 * g * dr * dr, dr * ur * vr
    if sl >= 0.0:
        return f0l, f1l, f2l
    if sr <= 0.0:
        return f0r, f1r, f2r
    inv = 1.0 / (sr - sl)
    f0 = (sr * f0l - sl * f0r + sl * sr * (dr - dl)) * inv
    f1 = (sr * f1l - sl * f1r + sl * sr * (dr * ur - dl * ul)) * inv
    f2 = (sr * f2l - sl * f2r + sl * sr * (dr * vr - dl * vl)) * inv
    return f0, f1, f2


@njit(cache=True, error_model="numpy")
def _primitives(H, QX, QY, geo, wall, lo, hi, dry, D, ETA, U, V, REST, dH, dQX, dQY):
    """D = c² H, η = z + D, u, v and the at-rest flag of the active cells; clears the rates dH, dQ."""
    nr = H.shape[0]
    for r in range(nr):
        for c in range(lo[r], hi[r] + 1):
            dH[r, c] = 0.0
            dQX[r, c] = 0.0
            dQY[r, c] = 0.0
            h = H[r, c]
            d = geo[G_C2, r, c] * h
            D[r, c] = d
            ETA[r, c] = geo[G_Z, r, c] + d
            if d > dry and not wall[r, c]:
                U[r, c] = QX[r, c] / h
                V[r, c] = QY[r, c] / h
            else:
                U[r, c] = 0.0
                V[r, c] = 0.0
            REST[r, c] = 1 if (QX[r, c] == 0.0 and QY[r, c] == 0.0) else 0


@njit(cache=True, inline="always", error_model="numpy")
def _axis_slopes(D, ETA, U, V, wall, dry, theta, r, c, rm, cm, rp, cp):
    """Limited slopes of D, η, u, v of cell (r, c) between (rm, cm) and (rp, cp); zero next to dry or
    wall cells.

    η = z + D from the limited slopes of D and of the bed z = η - D, not a limited slope of η: separate
    limiters of η and D imply a bed slope Sη - SD that puts steps of up to |Sη|/2 (metres on steep DEM
    cells) into the face beds of a cell where D peaks, a dam its own flow cannot pass. Still
    well-balanced: a lake at rest (η const) has SD = -Sz exactly.
    """
    if wall[rm, cm] or wall[rp, cp] or D[rm, cm] <= dry or D[rp, cp] <= dry:
        return 0.0, 0.0, 0.0, 0.0
    sd = _limited(D[r, c] - D[rm, cm], D[rp, cp] - D[r, c], theta)
    zm = ETA[rm, cm] - D[rm, cm]
    zc = ETA[r, c] - D[r, c]
    zp = ETA[rp, cp] - D[rp, cp]
    return (sd, sd + _limited(zc - zm, zp - zc, theta),
            _limited(U[r, c] - U[rm, cm], U[rp, cp] - U[r, c], theta),
            _limited(V[r, c] - V[rm, cm], V[rp, cp] - V[r, c], theta))


@njit(cache=True, inline="always", error_model="numpy")
def _follow_weight(ua, va, ub, vb):
    """Weight of the terrain-following gravity at a face between cells moving at (ua, va), (ub, vb).

    0 while both cells move slower than ``FOLLOW_FROM`` (the static balance of the hydrostatic
    reconstruction holds states at rest to round-off), 1 from ``FOLLOW_FULL`` on, linear between.
    """
    s = max(abs(ua) + abs(va), abs(ub) + abs(vb))
    return min(1.0, max(0.0, (s - FOLLOW_FROM) / (FOLLOW_FULL - FOLLOW_FROM)))


@njit(cache=True, inline="always", error_model="numpy")
def _bed_source(dm, sd, se, eta, zm, kr, kl, inv_dx, we, ww, gravity):
    """Bed source of one direction (per unit density, H units), half-cell by half-cell.

    Each half-cell blends Audusse's second-order centred bed term (weight 1 - w of its face) with the
    terrain-following gravity of the cell, ``gravity`` / 2 = g M_nn H dz/dn / 2 (weight w); the term
    -(kr - kl) D² / 2 (the face coefficients' difference) is common to both.
    """
    a = dm + 0.5 * sd
    b = dm - 0.5 * sd
    za = eta + 0.5 * se - a
    zb = eta - 0.5 * se - b
    return (inv_dx * ((1.0 - we) * kr * 0.5 * (a + dm) * (za - zm) + (1.0 - ww) * kl * 0.5 * (dm + b) * (zm - zb)
                      - 0.5 * (kr - kl) * dm * dm) + 0.5 * (we + ww) * gravity)


@njit(cache=True, error_model="numpy")
def _slopes_sources(H, D, ETA, U, V, geo, wall, lo, hi, dry, theta, inv_dx, S, SRC):
    """MUSCL slopes along x and y (``S[0:4]``: D, η, u, v along x; ``S[4:8]``: along y; zero next to dry,
    wall or edge cells) and the cell sources of the momentum equations, kept apart so that
    :func:`_update` subtracts them after the face fluxes: ``SRC[0]``/``SRC[1]`` the second-order bed
    terms of x/y, ``SRC[2]``/``SRC[3]`` the cross terms g M_xy H ∂η/∂y and g M_xy H ∂η/∂x."""
    nr, nc = D.shape
    for r in range(nr):
        for c in range(lo[r], hi[r] + 1):
            sdx = sex = sux = svx = sdy = sey = suy = svy = 0.0
            for k in range(4):
                SRC[k, r, c] = 0.0
            dm = D[r, c]
            if dm > dry and not wall[r, c]:
                if c != 0 and c != nc - 1:
                    sdx, sex, sux, svx = _axis_slopes(D, ETA, U, V, wall, dry, theta, r, c, r, c - 1, r, c + 1)
                if r != 0 and r != nr - 1:
                    sdy, sey, suy, svy = _axis_slopes(D, ETA, U, V, wall, dry, theta, r, c, r - 1, c, r + 1, c)
            S[0, r, c] = sdx
            S[1, r, c] = sex
            S[2, r, c] = sux
            S[3, r, c] = svx
            S[4, r, c] = sdy
            S[5, r, c] = sey
            S[6, r, c] = suy
            S[7, r, c] = svy
            h = H[r, c]
            if h <= 0.0 or wall[r, c]:
                continue
            zm = geo[G_Z, r, c]
            eta = ETA[r, c]
            u0 = U[r, c]
            v0 = V[r, c]
            we = ww = wn = ws = _follow_weight(u0, v0, u0, v0)
            if c < nc - 1 and not wall[r, c + 1]:
                we = _follow_weight(u0, v0, U[r, c + 1], V[r, c + 1])
            if c > 0 and not wall[r, c - 1]:
                ww = _follow_weight(u0, v0, U[r, c - 1], V[r, c - 1])
            if r < nr - 1 and not wall[r + 1, c]:
                wn = _follow_weight(u0, v0, U[r + 1, c], V[r + 1, c])
            if r > 0 and not wall[r - 1, c]:
                ws = _follow_weight(u0, v0, U[r - 1, c], V[r - 1, c])
            SRC[0, r, c] = _bed_source(dm, sdx, sex, eta, zm, geo[G_KE, r, c], geo[G_KW, r, c], inv_dx, we, ww,
                                       geo[G_GXX, r, c] * h * geo[G_ZX, r, c])
            SRC[1, r, c] = _bed_source(dm, sdy, sey, eta, zm, geo[G_KN, r, c], geo[G_KS, r, c], inv_dx, wn, ws,
                                       geo[G_GYY, r, c] * h * geo[G_ZY, r, c])
            gxy = geo[G_GXY, r, c]
            if gxy != 0.0:
                ex = _eta_difference(ETA, wall, H, r, c, 0, nr, nc) * inv_dx
                ey = _eta_difference(ETA, wall, H, r, c, 1, nr, nc) * inv_dx
                SRC[2, r, c] = gxy * h * ey
                SRC[3, r, c] = gxy * h * ex


@njit(cache=True, inline="always", error_model="numpy")
def _face(dl, el, ul, vl, dr, er, ur, vr, gf, inv, hold, dmax, dry):
    """Fluxes through one face (H units) and the hydrostatic corrections of both sides.

    ``ul``/``ur`` are the normal, ``vl``/``vr`` the tangential velocities; ``gf`` is g M_nn and ``inv`` the
    inverse cos² θ of the face. Returns (mass, normal momentum, tangential momentum, left correction,
    right correction).
    """
    zl = el - dl
    zr = er - dr
    # a neighbour whose face bed stands above the wet cell's face surface is a bank, dry or under a film:
    # it reflects the wet cell's momentum as a wall does (the reconstruction alone would only push with
    # the static pressure, so a cell running into the bank would keep its speed); the wall's reaction is
    # a bed force on the wet cell, and the neighbour's film (if any) runs down the step as usual
    if zr >= el and dl > dry and (dr <= dry or not hold):
        f0, f1, f2 = _hll(dl, ul, vl, dl, -ul, vl, gf)
        if dr <= dry:
            return 0.0, 0.0, 0.0, f1 * inv, 0.0
        f0, g1, g2 = _hll(0.0, 0.0, 0.0, dr, ur, vr, gf)
        return f0 * inv, g1 * inv, g2 * inv, f1 * inv, gf * inv * dr * (el - zr)
    if zl >= er and dr > dry and (dl <= dry or not hold):
        f0, f1, f2 = _hll(dr, -ur, vr, dr, ur, vr, gf)
        if dl <= dry:
            return 0.0, 0.0, 0.0, 0.0, f1 * inv
        f0, g1, g2 = _hll(dl, ul, vl, 0.0, 0.0, 0.0, gf)
        return f0 * inv, g1 * inv, g2 * inv, gf * inv * dl * (er - zl), f1 * inv
    if hold:
        jump = er - el
        d = min(max(jump, -dmax), dmax)
        zr -= d
        er -= d
    # hydrostatic reconstruction of Chen & Noelle (2017): the face bed never rises above either surface,
    # so that a thin layer above a bed step feels the whole step (Audusse's max(zl, zr) would cut it)
    zs = min(max(zl, zr), min(el, er))
    dls = max(0.0, min(el - zs, dl))
    drs = max(0.0, min(er - zs, dr))
    ul, vl = _wet_velocity(dls, ul, vl, dry)
    ur, vr = _wet_velocity(drs, ur, vr, dry)
    f0, f1, f2 = _hll(dls, ul, vl, drs, ur, vr, gf)
    k = 0.5 * gf * inv
    # bed force between each cell's face value and the face bed: k (D + D*) / 2 (z* - z)
    return f0 * inv, f1 * inv, f2 * inv, k * (dl + dls) * (zs - zl), k * (dr + drs) * (zs - zr)


@njit(cache=True, inline="always", error_model="numpy")
def _blended_face(dl, el, ul, vl, dr, er, ur, vr, gf, inv, hold, dmax, dry, w):
    """:func:`_face` (hydrostatic reconstruction, weight 1 - w) blended with the face problem of the
    terrain-following form (weight w): HLL on the reconstructed D alone, no bed step, no bed force (the
    bed acts through the cells' gravity, :func:`_bed_source`)."""
    if w <= 0.0:
        return _face(dl, el, ul, vl, dr, er, ur, vr, gf, inv, hold, dmax, dry)
    ul, vl = _wet_velocity(dl, ul, vl, dry)
    ur, vr = _wet_velocity(dr, ur, vr, dry)
    f0, f1, f2 = _hll(max(dl, 0.0), ul, vl, max(dr, 0.0), ur, vr, gf)
    if w >= 1.0:
        return f0 * inv, f1 * inv, f2 * inv, 0.0, 0.0
    g0, g1, g2, cl, cr = _face(dl, el, ul, vl, dr, er, ur, vr, gf, inv, hold, dmax, dry)
    q = 1.0 - w
    return (q * g0 + w * f0 * inv, q * g1 + w * f1 * inv, q * g2 + w * f2 * inv, q * cl, q * cr)


@njit(cache=True, error_model="numpy")
def _rhs(H, QX, QY, geo, wall, lo, hi, params, dx, W, dH, dQX, dQY):
    """Explicit right-hand side of the conservative system; returns the outflow rate (m³/s per rho)."""
    nr, nc = H.shape
    dry = params[P_DRY]
    theta = params[P_THETA]
    g = params[P_G]
    hold_on = params[P_HOLD] > 0.0
    mu_hold = params[P_MU] * (2.0 if params[P_LAW] == LAW_SAMOSAT else 1.0)
    D, ETA, U, V = W[0], W[1], W[2], W[3]
    SDX, SEX, SUX, SVX = W[4], W[5], W[6], W[7]
    SDY, SEY, SUY, SVY = W[8], W[9], W[10], W[11]
    REST = W[12]
    inv_dx = 1.0 / dx
    _primitives(H, QX, QY, geo, wall, lo, hi, dry, D, ETA, U, V, REST, dH, dQX, dQY)
    _slopes_sources(H, D, ETA, U, V, geo, wall, lo, hi, dry, theta, inv_dx, W[4:12], W[W_SRC:W_SRC + 4])
    outflow = 0.0
    # -- x faces: between (r, c) and (r, c + 1); c = -1 and c = nc - 1 are the open grid edges --------
    for r in range(nr):
        if lo[r] > hi[r]:
            continue
        c_first = -1 if lo[r] == 0 else lo[r]
        c_last = hi[r] if hi[r] == nc - 1 else hi[r] - 1
        for c in range(c_first, c_last + 1):
            left = c >= 0 and not wall[r, c]
            right = c + 1 <= nc - 1 and not wall[r, c + 1]
            if not left and not right:
                continue
            if (c < 0 or H[r, c] <= 0.0) and (c + 1 > nc - 1 or H[r, c + 1] <= 0.0):
                continue
            dl = el = ul = vl = dr = er = ur = vr = 0.0
            if left:
                dl = D[r, c] + 0.5 * SDX[r, c]
                el = ETA[r, c] + 0.5 * SEX[r, c]
                ul = U[r, c] + 0.5 * SUX[r, c]
                vl = V[r, c] + 0.5 * SVX[r, c]
            if right:
                dr = D[r, c + 1] - 0.5 * SDX[r, c + 1]
                er = ETA[r, c + 1] - 0.5 * SEX[r, c + 1]
                ur = U[r, c + 1] - 0.5 * SUX[r, c + 1]
                vr = V[r, c + 1] - 0.5 * SVX[r, c + 1]
            hold = False
            dmax = 0.0
            if left and right:
                icf = geo[G_IC2FX, r, c]
                gf = geo[G_GFX, r, c]
                if hold_on and REST[r, c] and REST[r, c + 1]:
                    hold = True
                    zxf = geo[G_SFX, r, c]
                    dmax = mu_hold * math.sqrt(geo[G_C2FX, r, c]) * dx * g / (gf * math.sqrt(1.0 + zxf * zxf))
            elif left:          # wall or open edge on the right: mirror, or copy when flowing out
                icf, gf = geo[G_IC2, r, c], geo[G_GXX, r, c]
                dr, er, vr = dl, el, vl
                ur = ul if (c + 1 > nc - 1 and ul > 0.0) else -ul
            else:               # wall or open edge on the left
                icf, gf = geo[G_IC2, r, c + 1], geo[G_GXX, r, c + 1]
                dl, el, vl = dr, er, vr
                ul = ur if (c < 0 and ur < 0.0) else -ur
            if left and right:
                w = _follow_weight(U[r, c], V[r, c], U[r, c + 1], V[r, c + 1])
            elif left:
                w = _follow_weight(U[r, c], V[r, c], U[r, c], V[r, c])
            else:
                w = _follow_weight(U[r, c + 1], V[r, c + 1], U[r, c + 1], V[r, c + 1])
            fm, fn, ft, corr_l, corr_r = _blended_face(dl, el, ul, vl, dr, er, ur, vr, gf, icf, hold, dmax, dry, w)
            if left and right:
                dH[r, c] -= fm * inv_dx
                dQX[r, c] -= (fn + corr_l) * inv_dx
                dQY[r, c] -= ft * inv_dx
                dH[r, c + 1] += fm * inv_dx
                dQX[r, c + 1] += (fn + corr_r) * inv_dx
                dQY[r, c + 1] += ft * inv_dx
            elif left:
                if c + 1 > nc - 1 and ul > 0.0:
                    dH[r, c] -= fm * inv_dx
                    dQY[r, c] -= ft * inv_dx
                    outflow += fm * dx
                dQX[r, c] -= (fn + corr_l) * inv_dx
            else:
                if c < 0 and ur < 0.0:
                    dH[r, c + 1] += fm * inv_dx
                    dQY[r, c + 1] += ft * inv_dx
                    outflow -= fm * dx
                dQX[r, c + 1] += (fn + corr_r) * inv_dx
    # -- y faces: between (r, c) and (r + 1, c); r = -1 and r = nr - 1 are the open grid edges --------
    for r in range(-1, nr):
        ra = max(r, 0)
        rb = min(r + 1, nr - 1)
        a = min(lo[ra], lo[rb])
        b = max(hi[ra], hi[rb])
        for c in range(a, b + 1):
            low = r >= 0 and not wall[r, c]
            up = r + 1 <= nr - 1 and not wall[r + 1, c]
            if not low and not up:
                continue
            if (r < 0 or H[r, c] <= 0.0) and (r + 1 > nr - 1 or H[r + 1, c] <= 0.0):
                continue
            dl = el = ul = vl = dr = er = ur = vr = 0.0
            if low:
                if c >= lo[r] and c <= hi[r]:
                    dl = D[r, c] + 0.5 * SDY[r, c]
                    el = ETA[r, c] + 0.5 * SEY[r, c]
                    ul = V[r, c] + 0.5 * SVY[r, c]
                    vl = U[r, c] + 0.5 * SUY[r, c]
                else:
                    dl = geo[G_C2, r, c] * H[r, c]
                    el = geo[G_Z, r, c] + dl
                    if dl > dry:
                        ul = QY[r, c] / H[r, c]
                        vl = QX[r, c] / H[r, c]
            if up:
                if c >= lo[r + 1] and c <= hi[r + 1]:
                    dr = D[r + 1, c] - 0.5 * SDY[r + 1, c]
                    er = ETA[r + 1, c] - 0.5 * SEY[r + 1, c]
                    ur = V[r + 1, c] - 0.5 * SVY[r + 1, c]
                    vr = U[r + 1, c] - 0.5 * SUY[r + 1, c]
                else:
                    dr = geo[G_C2, r + 1, c] * H[r + 1, c]
                    er = geo[G_Z, r + 1, c] + dr
                    if dr > dry:
                        ur = QY[r + 1, c] / H[r + 1, c]
                        vr = QX[r + 1, c] / H[r + 1, c]
            hold = False
            dmax = 0.0
            if low and up:
                icf = geo[G_IC2FY, r, c]
                gf = geo[G_GFY, r, c]
                if hold_on and QX[r, c] == 0.0 and QY[r, c] == 0.0 and QX[r + 1, c] == 0.0 \
                        and QY[r + 1, c] == 0.0:
                    hold = True
                    zyf = geo[G_SFY, r, c]
                    dmax = mu_hold * math.sqrt(geo[G_C2FY, r, c]) * dx * g / (gf * math.sqrt(1.0 + zyf * zyf))
            elif low:
                icf, gf = geo[G_IC2, r, c], geo[G_GYY, r, c]
                dr, er, vr = dl, el, vl
                ur = ul if (r + 1 > nr - 1 and ul > 0.0) else -ul
            else:
                icf, gf = geo[G_IC2, r + 1, c], geo[G_GYY, r + 1, c]
                dl, el, vl = dr, er, vr
                ul = ur if (r < 0 and ur < 0.0) else -ur
            if low and up:
                w = _follow_weight(U[r, c], V[r, c], U[r + 1, c], V[r + 1, c])
            elif low:
                w = _follow_weight(U[r, c], V[r, c], U[r, c], V[r, c])
            else:
                w = _follow_weight(U[r + 1, c], V[r + 1, c], U[r + 1, c], V[r + 1, c])
            fm, fn, ft, corr_l, corr_r = _blended_face(dl, el, ul, vl, dr, er, ur, vr, gf, icf, hold, dmax, dry, w)
            if low and up:
                dH[r, c] -= fm * inv_dx
                dQY[r, c] -= (fn + corr_l) * inv_dx
                dQX[r, c] -= ft * inv_dx
                dH[r + 1, c] += fm * inv_dx
                dQY[r + 1, c] += (fn + corr_r) * inv_dx
                dQX[r + 1, c] += ft * inv_dx
            elif low:
                if r + 1 > nr - 1 and ul > 0.0:
                    dH[r, c] -= fm * inv_dx
                    dQX[r, c] -= ft * inv_dx
                    outflow += fm * dx
                dQY[r, c] -= (fn + corr_l) * inv_dx
            else:
                if r < 0 and ur < 0.0:
                    dH[r + 1, c] += fm * inv_dx
                    dQX[r + 1, c] += ft * inv_dx
                    outflow -= fm * dx
                dQY[r + 1, c] += (fn + corr_r) * inv_dx
    return outflow


@njit(cache=True, inline="always", error_model="numpy")
def _eta_difference(ETA, wall, H, r, c, axis, nr, nc):
    """Centred difference of η over two cells (one-sided at walls and edges; a dry bank above η is flat)."""
    e0 = ETA[r, c]
    if axis == 0:
        rm, cm, rp, cp = r, c - 1, r, c + 1
        inside_m, inside_p = c > 0, c < nc - 1
    else:
        rm, cm, rp, cp = r - 1, c, r + 1, c
        inside_m, inside_p = r > 0, r < nr - 1
    em = e0
    ep = e0
    span = 0.0
    if inside_m and not wall[rm, cm]:
        em = ETA[rm, cm]
        if H[rm, cm] <= 0.0 and em > e0:
            em = e0
        span += 1.0
    if inside_p and not wall[rp, cp]:
        ep = ETA[rp, cp]
        if H[rp, cp] <= 0.0 and ep > e0:
            ep = e0
        span += 1.0
    if span == 0.0:
        return 0.0
    return (ep - em) / span


@njit(cache=True, error_model="numpy")
def _update(H0, QX0, QY0, H, QX, QY, dH, dQX, dQY, SRC, dt, lo, hi, wall, geo, dry, diag):
    """H = H0 + dt dH, Q = Q0 + dt (dQ - bed source - cross term); clip round-off negatives (counted) and
    stop sub-dry cells."""
    nr = H.shape[0]
    for r in range(nr):
        for c in range(lo[r], hi[r] + 1):
            if wall[r, c]:
                continue
            h = H0[r, c] + dt * dH[r, c]
            qx = QX0[r, c] + dt * ((dQX[r, c] - SRC[0, r, c]) - SRC[2, r, c])
            qy = QY0[r, c] + dt * ((dQY[r, c] - SRC[1, r, c]) - SRC[3, r, c])
            if h <= 0.0:
                diag[D_CLIPPED] -= h
                h = 0.0
            d = h * geo[G_C2, r, c]
            if d <= dry:
                qx = 0.0
                qy = 0.0
            elif d < THIN_M:
                # desingularised velocity of a thin cell (Kurganov & Petrova 2007, eq. 2.17):
                # u = sqrt(2) H q / sqrt(H^4 + max(H^4, eps^4)), so that q / H stays bounded as H -> 0
                e4 = (THIN_M / geo[G_C2, r, c]) ** 4
                f = math.sqrt(2.0) * h * h / math.sqrt(h ** 4 + max(h ** 4, e4))
                qx *= f
                qy *= f
            H[r, c] = h
            QX[r, c] = qx
            QY[r, c] = qy


@njit(cache=True, error_model="numpy")
def _resist(H, QX, QY, E, RES, geo, wall, lo, hi, params, dt, diag):
    """Friction, turbulent drag, forest drag (semi-implicit on the speed) and entrainment of one stage."""
    nr = H.shape[0]
    g = params[P_G]
    rho = params[P_RHO]
    law = params[P_LAW]
    mu = params[P_MU]
    curv = params[P_CURV] > 0.0
    ent = params[P_ENT] > 0.0
    res = params[P_RES] > 0.0
    dry = params[P_DRY]
    for r in range(nr):
        for c in range(lo[r], hi[r] + 1):
            hh = H[r, c]
            if hh <= 0.0 or wall[r, c]:
                continue
            cos = geo[G_COS, r, c]
            h = cos * hh
            if h <= dry:
                QX[r, c] = 0.0
                QY[r, c] = 0.0
                continue
            u = QX[r, c] / hh
            v = QY[r, c] / hh
            zx = geo[G_ZX, r, c]
            zy = geo[G_ZY, r, c]
            s = _speed(u, v, zx, zy)
            gn = g * cos
            if curv:
                hxy = geo[G_HXY, r, c] if u * v >= 0.0 else geo[G_HXYM, r, c]
                kap = geo[G_HXX, r, c] * u * u + 2.0 * hxy * u * v + geo[G_HYY, r, c] * v * v
                gn += cos * kap
                if gn < 0.0:
                    gn = 0.0
            # decelerations along the surface: a (constant part, m/s²) and b |U|² (b in 1/m)
            if law == LAW_COULOMB:
                a = mu * gn
                b = 0.0
            elif law == LAW_VOELLMY:
                a = mu * gn
                b = g / (params[P_XI] * h)
            else:
                sigma = rho * gn * h
                rs = rho * s * s / (sigma + 0.001)
                rs0 = params[P_RS0]
                a = params[P_TAU0] / (rho * h) + mu * gn * (1.0 + rs0 / (rs0 + rs))
                div = h / params[P_RLEN]
                if div < 1.0:
                    div = 1.0
                div = math.log(div) / params[P_KAPPA] + params[P_BCONST]
                b = 1.0 / (div * div * h)
            tau = rho * h * (a + b * s * s)
            bt = b
            if res:
                bt += RES[r, c]
            # implicit in the quadratic drag: s_new = s_c - dt b s_new² with s_c = max(0, s - dt a), the
            # root 2 s_c / (1 + sqrt(1 + 4 dt b s_c)); its fixed point is the steady speed b s² = g_s - a
            # for any dt (the linearised 1 / (1 + dt b s) of the accelerated s fell short by O(dt g_s))
            s_c = max(0.0, s - dt * a)
            s_new = 2.0 * s_c / (1.0 + math.sqrt(1.0 + 4.0 * dt * bt * s_c))
            scale = s_new / s if s > 0.0 else 0.0
            QX[r, c] *= scale
            QY[r, c] *= scale
            if ent and E[r, c] > 0.0 and s > 0.0:
                take = tau * s / params[P_EB] / cos * dt      # kg per horizontal m²
                if take > E[r, c]:
                    take = E[r, c]
                E[r, c] -= take
                H[r, c] += take / rho
                diag[D_ENTRAINED] += take


@njit(cache=True, error_model="numpy")
def heun_step(H, QX, QY, E, RES, geo, wall, lo, hi, params, dx, dt, W, diag):
    """One SSP-RK2 (Heun) step: U1 = R(U + dt L(U)), U2 = R(U1 + dt L(U1)), U ← (U + U2)/2.

    R applies the resistances of the stage. ``W`` is scratch space of shape (NWORK, nrows, ncols).
    ``diag`` receives the outflow volume (per rho, m³), entrained mass (kg per m², summed over cells),
    clipped volume and the largest speed.
    """
    nr = H.shape[0]
    dH, dQX, dQY = W[13], W[14], W[15]
    H1, QX1, QY1 = W[16], W[17], W[18]
    E1 = W[19]
    for r in range(nr):
        for c in range(lo[r], hi[r] + 1):
            E1[r, c] = E[r, c]
    dry = params[P_DRY]
    out1 = _rhs(H, QX, QY, geo, wall, lo, hi, params, dx, W, dH, dQX, dQY)
    _update(H, QX, QY, H1, QX1, QY1, dH, dQX, dQY, W[W_SRC:W_SRC + 4], dt, lo, hi, wall, geo, dry, diag)
    e0 = diag[D_ENTRAINED]
    _resist(H1, QX1, QY1, E1, RES, geo, wall, lo, hi, params, dt, diag)
    e1 = diag[D_ENTRAINED] - e0
    out2 = _rhs(H1, QX1, QY1, geo, wall, lo, hi, params, dx, W, dH, dQX, dQY)
    _update(H1, QX1, QY1, H1, QX1, QY1, dH, dQX, dQY, W[W_SRC:W_SRC + 4], dt, lo, hi, wall, geo, dry, diag)
    e0 = diag[D_ENTRAINED]
    _resist(H1, QX1, QY1, E1, RES, geo, wall, lo, hi, params, dt, diag)
    e2 = diag[D_ENTRAINED] - e0
    diag[D_ENTRAINED] += -(e1 + e2) + 0.5 * (e1 + e2)
    diag[D_OUTFLOW] += 0.5 * dt * (out1 + out2)
    best = 0.0
    for r in range(nr):
        for c in range(lo[r], hi[r] + 1):
            if wall[r, c]:
                continue
            H[r, c] = 0.5 * (H[r, c] + H1[r, c])
            QX[r, c] = 0.5 * (QX[r, c] + QX1[r, c])
            QY[r, c] = 0.5 * (QY[r, c] + QY1[r, c])
            E[r, c] = 0.5 * (E[r, c] + E1[r, c])
            if H[r, c] * geo[G_C2, r, c] <= dry:
                QX[r, c] = 0.0
                QY[r, c] = 0.0
            elif H[r, c] > 0.0:
                s = _speed(QX[r, c] / H[r, c], QY[r, c] / H[r, c], geo[G_ZX, r, c], geo[G_ZY, r, c])
                if s > best:
                    best = s
    diag[D_MAXSPEED] = best


@njit(cache=True, error_model="numpy")
def record_peaks(H, QX, QY, geo, wall, lo, hi, t, rho, threshold, HMAX, SMAX, PMAX, TARR):
    """Update peak thickness (slope-normal, m), speed (m/s), pressure (kPa) and arrival time (s).

    Returns (mass per rho: Σ H, kinetic energy per rho per dx²: Σ H |U|²/2, Σ H z, active cells).
    """
    nr = H.shape[0]
    vol = 0.0
    ke = 0.0
    pot = 0.0
    moving = 0
    for r in range(nr):
        for c in range(lo[r], hi[r] + 1):
            hh = H[r, c]
            if hh <= 0.0 or wall[r, c]:
                continue
            vol += hh
            h = geo[G_COS, r, c] * hh
            s = _speed(QX[r, c] / hh, QY[r, c] / hh, geo[G_ZX, r, c], geo[G_ZY, r, c])
            ke += 0.5 * hh * s * s
            pot += hh * geo[G_Z, r, c]
            if s > 0.0:
                moving += 1
            if h > threshold:
                if h > HMAX[r, c]:
                    HMAX[r, c] = h
                if s > SMAX[r, c]:
                    SMAX[r, c] = s
                p = rho * s * s / 1000.0
                if p > PMAX[r, c]:
                    PMAX[r, c] = p
                if TARR[r, c] < 0.0:
                    TARR[r, c] = t
    return vol, ke, pot, moving


@njit(cache=True, error_model="numpy")
def advance(H, QX, QY, E, RES, geo, wall, lo, hi, params, dx, W, diag, HMAX, SMAX, PMAX, TARR, nums,
            margin, t, t_record, ke_peak, counters, stats):
    """Steps from time ``t`` until the record time ``t_record`` is passed, a stop criterion holds or the
    end time is reached; returns ``(t, ke_peak, reason)`` with ``reason`` one of the ``R_*`` codes.

    Per step: active ranges (grown from the previous ones), the CFL time step
    dt = min(CFL dx / max(|u| + |v| + sqrt(g_x D) + sqrt(g_y D)), dt_max, t_max - t), one Heun step, the
    peak fields, then the stop tests (no cell moving; kinetic energy below ``N_STOP_KE`` of its peak;
    mass below ``N_MASS_FLOOR``). ``counters`` (int64) accumulates steps and cell updates; ``stats``
    receives (Σ H, Σ H |U|²/2, Σ H z, moving cells, active cells) of the last step. Doing the whole loop
    here keeps the per-step cost to the kernels (no interpreter work between steps).
    """
    t_max = nums[N_T_MAX]
    while t < t_max * (1 - 1e-12):
        active = active_ranges(H, wall, margin, lo, hi, False)
        speed = max_wave_speed(H, QX, QY, geo, wall, lo, hi, params[P_DRY])
        if not speed > 0.0:
            stats[4] = active
            return t, ke_peak, R_NO_FLOW
        dt = min(nums[N_CFL] * dx / speed, nums[N_DT_MAX], t_max - t)
        if dt < nums[N_DT_MIN] and t + dt < t_max:
            stats[4] = active
            return t, ke_peak, R_DT_COLLAPSED
        heun_step(H, QX, QY, E, RES, geo, wall, lo, hi, params, dx, dt, W, diag)
        t += dt
        counters[0] += 1
        counters[1] += active
        vol, ke, pot, moving = record_peaks(H, QX, QY, geo, wall, lo, hi, t, params[P_RHO],
                                            nums[N_THRESHOLD], HMAX, SMAX, PMAX, TARR)
        stats[0] = vol
        stats[1] = ke
        stats[2] = pot
        stats[3] = moving
        stats[4] = active
        if not math.isfinite(vol) or not math.isfinite(ke):
            return t, ke_peak, R_NONFINITE
        ke_peak = max(ke_peak, ke)
        reason = R_GO
        if moving == 0:
            reason = R_AT_REST
        elif nums[N_STOP_KE] > 0 and ke < nums[N_STOP_KE] * ke_peak:
            reason = R_KE_STOP
        elif vol * nums[N_CELL] <= nums[N_MASS_FLOOR]:
            reason = R_MASS_LEFT
        if reason != R_GO or t >= t_record - 1e-12:
            return t, ke_peak, reason
    return t, ke_peak, R_END
