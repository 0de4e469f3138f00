r"""Lateral spreading by branching sub-points (Takeuchi et al. 1997; physics.md §2.5, reconstructed).

A single mass point cannot give the width of an avalanche, so the main point spawns sub-points that
branch from it "in one direction" (across the motion, the paper's Fig. 4):

1. the main point follows §2.1-2.3;
2. every ``interval_m`` of horizontal path (first step end past each station) it takes the lateral unit
   vector in the tangent plane, ``l = (n x e_v) / |n x e_v|``;
3. it spawns two sub-points at ``x +- offset l`` with velocity ``v +- u_s l``, re-projected on the
   tangent plane at the new position; ``u_s = epsilon V`` or the active-earth-pressure speed
   ``sqrt(k_a g h cos(theta))`` with ``h = M / (rho L w)``;
4. sub-points obey the same equations (they follow the terrain) and branch again up to ``depth``;
   with ``mass_share`` > 0 each child carries ``mass_share M / 2`` taken from its parent (total mass
   conserved), with ``mass_share = 0`` they are tracers (they move with the parent's mass but carry
   none);
5. the spread width at station s is the envelope of the sub-point paths across the main path:
   every sub-point position is projected on the main path (horizontal plane), giving a station and a
   signed lateral offset; per station bin of ``interval_m`` the width is ``max offset - min offset``
   (the main path itself is offset 0); ``spread_width_m`` is the largest width.

The paper's own criticism holds: B and C (and here epsilon) have no determination method; with suitable
values the path and width look like a real avalanche (its Fig. 6), which is a qualitative statement.

This module holds the ``spreading`` effect (schema, packing, laws), the dispatchers of its two slots and
the geometry of branching and of the envelope.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from runout.pointmass import layout as L
from runout.pointmass.layout import (
    GRAVITY,
    P_ON_SPREADING,
    P_SP_DEPTH,
    P_SP_EPS,
    P_SP_HFAC,
    P_SP_INTERVAL,
    P_SP_KA,
    P_SP_MODE,
)
from runout.pointmass.protocol import PointMassEffect, register
from runout.pointmass.surfaces import surface_at
from runout.scene.schema import Integer, Number, String, Table


@njit(cache=True, inline="always", error_model="numpy")
def takeuchi_due(prm, depth, ds_since):
    """Spreading slot ``branch_due``: a point of ``depth`` branches after ``interval_m`` of path.

    ``ds_since`` is the horizontal path since the point's last branching (or its spawn).
    """
    return depth < prm[P_SP_DEPTH] and ds_since >= prm[P_SP_INTERVAL]


@njit(cache=True, inline="always", error_model="numpy")
def takeuchi_lateral_speed(prm, speed, mass, w_norm):
    """Spreading slot ``lateral_speed``: ``u_s = epsilon V`` or ``sqrt(k_a g h cos(theta))``.

    ``h = M / (rho L w)`` (``prm[P_SP_HFAC] = 1/(rho L w)``), ``cos(theta) = 1 / W``.
    """
    if prm[P_SP_MODE] == 0.0:
        return prm[P_SP_EPS] * speed
    h = mass * prm[P_SP_HFAC]
    return math.sqrt(max(prm[P_SP_KA] * GRAVITY * h / w_norm, 0.0))


@njit(cache=True, inline="always", error_model="numpy")
def no_branch(prm, depth, ds_since):
    """No spreading."""
    return False


@njit(cache=True, inline="always", error_model="numpy")
def no_lateral_speed(prm, speed, mass, w_norm):
    """Never called without spreading (``no_branch`` is False)."""
    return 0.0


@njit(cache=True, inline="always", error_model="numpy")
def branch_due_slot(prm, depth, ds_since):
    """Slot ``branch_due`` ``(prm, depth, path since the last branching) -> bool``."""
    if prm[P_ON_SPREADING] != 0.0:
        return takeuchi_due(prm, depth, ds_since)
    return no_branch(prm, depth, ds_since)


@njit(cache=True, inline="always", error_model="numpy")
def lateral_speed_slot(prm, speed, mass, w_norm):
    """Slot ``lateral_speed`` ``(prm, V, M, W) -> u_s`` (m/s) of the spawned children."""
    if prm[P_ON_SPREADING] != 0.0:
        return takeuchi_lateral_speed(prm, speed, mass, w_norm)
    return no_lateral_speed(prm, speed, mass, w_norm)


@njit(cache=True, error_model="numpy")
def lateral_children(x, y, u, w, p, q, offset, us, ter):
    """Positions and horizontal velocities of the two children of a point at ``(x, y)``.

    Returns ``(x1, y1, u1, w1, x2, y2, u2, w2, ok)``; ``ok`` is False when the motion is vertical to
    the normal (no lateral direction) or a child position is off the valid terrain.
    """
    wn = math.sqrt(1.0 + p * p + q * q)
    nx, ny, nz = -p / wn, -q / wn, 1.0 / wn
    vz = p * u + q * w
    # l = n x v
    lx = ny * vz - nz * w
    ly = nz * u - nx * vz
    lz = nx * w - ny * u
    ln = math.sqrt(lx * lx + ly * ly + lz * lz)
    if not ln > 0.0:
        return x, y, u, w, x, y, u, w, False
    lx, ly, lz = lx / ln, ly / ln, lz / ln
    out = np.empty(8)
    for k in range(2):
        sgn = 1.0 if k == 0 else -1.0
        cx = x + sgn * offset * lx
        cy = y + sgn * offset * ly
        z, pc, qc, a, b, c, status = surface_at(ter, cx, cy)
        if status != 0:
            return x, y, u, w, x, y, u, w, False
        # v' = v + sgn us l, re-projected on the tangent plane at the child
        vx = u + sgn * us * lx
        vy = w + sgn * us * ly
        vzz = vz + sgn * us * lz
        wc = math.sqrt(1.0 + pc * pc + qc * qc)
        mx, my, mz = -pc / wc, -qc / wc, 1.0 / wc
        dot = vx * mx + vy * my + vzz * mz
        out[4 * k] = cx
        out[4 * k + 1] = cy
        out[4 * k + 2] = vx - dot * mx
        out[4 * k + 3] = vy - dot * my
    return out[0], out[1], out[2], out[3], out[4], out[5], out[6], out[7], True


@njit(cache=True, error_model="numpy")
def _segment(mp, k, px, py):
    """Squared distance of ``(px, py)`` to main-path segment k, its parameter t in [0, 1] and length."""
    ax, ay = mp[k, 0], mp[k, 1]
    dx, dy = mp[k + 1, 0] - ax, mp[k + 1, 1] - ay
    l2 = dx * dx + dy * dy
    if l2 > 0.0:
        t = ((px - ax) * dx + (py - ay) * dy) / l2
    else:
        t = 0.0
    tc = min(max(t, 0.0), 1.0)
    ex, ey = ax + tc * dx - px, ay + tc * dy - py
    return ex * ex + ey * ey, t, l2


@njit(cache=True, error_model="numpy")
def project_on_path(mp, nmain, cursor, px, py):
    """Project ``(px, py)`` on the main path ``mp[:nmain]`` (columns x, y, sh), searching from ``cursor``.

    Returns ``(station, offset, cursor, inside)``: the horizontal path length at the foot point, the
    signed lateral offset (positive to the left of the motion), the segment index found and whether
    the foot point lies on the path (not before its start or beyond its end).
    """
    nseg = nmain - 1
    if nseg < 1:
        return 0.0, 0.0, 0, False
    k = min(max(cursor, 0), nseg - 1)
    best, t, l2 = _segment(mp, k, px, py)
    while k + 1 < nseg:
        d2, t2, l22 = _segment(mp, k + 1, px, py)
        if d2 <= best:
            k, best, t, l2 = k + 1, d2, t2, l22
        else:
            break
    while k > 0:
        d2, t2, l22 = _segment(mp, k - 1, px, py)
        if d2 < best:
            k, best, t, l2 = k - 1, d2, t2, l22
        else:
            break
    if (k == 0 and t < 0.0) or (k == nseg - 1 and t > 1.0) or l2 <= 0.0:
        return 0.0, 0.0, k, False
    ax, ay = mp[k, 0], mp[k, 1]
    dx, dy = mp[k + 1, 0] - ax, mp[k + 1, 1] - ay
    seg = math.sqrt(l2)
    offset = (dx * (py - ay) - dy * (px - ax)) / seg
    station = mp[k, 2] + t * (mp[k + 1, 2] - mp[k, 2])
    return station, offset, k, True


@njit(cache=True, error_model="numpy")
def add_to_envelope(env, bin_m, mp, nmain, cursor, px, py):
    """Project a sub-point position and widen the envelope bins ``env`` (rows: left max, right min)."""
    station, offset, cursor, inside = project_on_path(mp, nmain, cursor, px, py)
    if inside:
        b = min(int(station / bin_m), env.shape[1] - 1)
        if offset > env[0, b]:
            env[0, b] = offset
        if offset < env[1, b]:
            env[1, b] = offset
    return cursor


def envelope_from_paths(main_xy_sh: np.ndarray, points: list[tuple[np.ndarray, np.ndarray, int]],
                        bin_m: float) -> np.ndarray:
    """Envelope bins of recorded sub-point paths around a recorded main path (same rule as the kernel).

    Parameters
    ----------
    main_xy_sh : ndarray of shape (K, 3)
        Main path vertices: x, y (m) and horizontal path length (m).
    points : list of (x, y, cursor0)
        Each sub-point's recorded positions (arrays of equal length) and its start cursor.
    bin_m : float
        Station bin length (m).

    Returns
    -------
    ndarray of shape (2, nbins)
        Largest left offset and smallest (most negative) right offset per bin (m).
    """
    mp = np.ascontiguousarray(main_xy_sh, dtype=np.float64)
    nbins = int(mp[-1, 2] / bin_m) + 1 if len(mp) else 1
    env = np.zeros((2, nbins))
    for x, y, cursor in points:
        for px, py in zip(np.asarray(x, float), np.asarray(y, float)):
            cursor = add_to_envelope(env, float(bin_m), mp, len(mp), int(cursor), float(px), float(py))
    return env


# -- the effect ------------------------------------------------------------------------------------------
def _active_pressure_inputs(section, path, ctx):
    if section.lateral_speed == "active_pressure":
        for key in ("flow_length_m", "flow_width_m"):
            if section[key] is None:
                raise ctx.error(f"{path}.{key}", "missing: lateral_speed = 'active_pressure' needs "
                                                 "flow_length_m and flow_width_m (h = M / (rho L w))")


@register("spreading", Table({
    "interval_m": Number("horizontal path between branching events (m)", exclusive_minimum=0.0, default=10.0),
    "offset_m": Number("lateral offset of a spawned sub-point from its parent (m)", minimum=0.0, default=0.0),
    "lateral_speed": String("u_s = epsilon V, or the active-earth-pressure speed sqrt(k_a g h cos(theta))",
                            choices=("epsilon", "active_pressure"), default="epsilon"),
    "epsilon": Number("ratio u_s / V of the lateral spawn speed (-)", minimum=0.0, default=0.2),
    "k_a": Number("active earth pressure coefficient (-)", exclusive_minimum=0.0, default=0.5),
    "flow_length_m": Number("avalanche length L for h = M / (rho L w) (m)", exclusive_minimum=0.0, optional=True),
    "flow_width_m": Number("avalanche width w for h = M / (rho L w) (m)", exclusive_minimum=0.0, optional=True),
    "density_kg_per_m3": Number("flow density rho for h = M / (rho L w) (kg/m^3)", exclusive_minimum=0.0,
                                default=200.0),
    "depth": Integer("branching depth: 1 = only the main point branches", minimum=1, maximum=8, default=1),
    "mass_share": Number("fraction of a mass-carrying parent's mass its two children take (0: tracers)",
                         minimum=0.0, exclusive_maximum=1.0, default=0.0),
    "max_points": Integer("largest number of points of one run (main + sub-points)", minimum=1,
                          maximum=100000, default=400),
}, checks=(_active_pressure_inputs,)), "lateral spreading by branching sub-points (Takeuchi et al. 1997, §2.5)")
class Spreading(PointMassEffect):
    """Branching sub-points across the motion (physics.md §2.5, reconstructed)."""

    SWITCH = P_ON_SPREADING
    SLOTS = {"branch_due": takeuchi_due, "lateral_speed": takeuchi_lateral_speed}
    NOOPS = {"branch_due": no_branch, "lateral_speed": no_lateral_speed}
    STATE = ("sub-points of a member (spawned, with a share of the parent's mass)", "spread width")

    def pack_params(self, row) -> None:
        p = self.params
        row[L.P_SP_INTERVAL] = p.interval_m
        row[L.P_SP_OFFSET] = p.offset_m
        row[L.P_SP_MODE] = 0.0 if p.lateral_speed == "epsilon" else 1.0
        row[L.P_SP_EPS] = p.epsilon
        row[L.P_SP_KA] = p.k_a
        if p.lateral_speed == "active_pressure":
            row[L.P_SP_HFAC] = 1.0 / (p.density_kg_per_m3 * p.flow_length_m * p.flow_width_m)
        row[L.P_SP_DEPTH] = float(p.depth)
        row[L.P_SP_SHARE] = p.mass_share
        row[L.P_SP_MAXPTS] = float(p.max_points)
