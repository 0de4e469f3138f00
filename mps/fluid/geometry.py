"""Particle geometry: fluid lattices and wall + dummy layers of boxes and tanks.

Fluid particles sit at the centres of the lattice cells ``lo + (k + 1/2) l0`` of their region, so a
wall plane at a box face lies half a spacing from the first fluid layer and half a spacing from the
first wall layer; wall and dummy layers continue the same lattice outwards. Every wall/dummy particle
stores the plane of the boundary nearest to it (its unit normal into the fluid and its depth behind
the plane; near corners and edges the nearest boundary point is the corner itself), which is what
the ghost velocities of the viscous terms need.
"""

from __future__ import annotations


import numpy as np

from mps.fluid.particles import DUMMY, WALL, ParticleArrays, make_fluid, make_wall


def cell_count(length: float, l0: float, what: str) -> int:
    """Whole number of spacings in ``length`` (to 1e-6), else ValueError naming ``what``."""
    n = length / l0
    k = int(round(n))
    if k < 1 or abs(n - k) > 1e-6 * max(1.0, n):
        raise ValueError(f"{what} = {length:g} m is not a whole number of spacings l0 = {l0:g} m")
    return k


def lattice_points(lo, hi, l0: float) -> np.ndarray:
    """Cell centres ``lo + (k + 1/2) l0`` filling the box [lo, hi] (ordered with the last axis fastest)."""
    lo = np.asarray(lo, dtype=float)
    hi = np.asarray(hi, dtype=float)
    counts = [cell_count(h - lo_, l0, f"box extent along axis {a}") for a, (lo_, h) in enumerate(zip(lo, hi))]
    axes = [lo[a] + (np.arange(n) + 0.5) * l0 for a, n in enumerate(counts)]
    mesh = np.meshgrid(*axes, indexing="ij")
    return np.column_stack([m.ravel() for m in mesh])


def box_walls(lo, hi, l0: float, layers: int, walled, *, slip_faces=(), face_velocity=None) -> ParticleArrays:
    """Wall (first layer) and dummy particles around the box [lo, hi].

    Parameters
    ----------
    lo, hi : sequence of float
        Corners of the box the fluid may occupy (m).
    l0 : float
    layers : int
        Number of particle layers behind each wall (first = wall, the others dummy).
    walled : sequence of (bool, bool)
        Per axis: is there a wall at the low / high face (False on periodic axes and open tops). Along
        an axis with one open side the walls are extended to a whole number of spacings.
    slip_faces : iterable of (axis, side)
        Faces whose particles follow the Navier slip law (side 0 = low, 1 = high).
    face_velocity : dict, optional
        ``{(axis, side): velocity vector}`` for moving walls.
    """
    lo = np.asarray(lo, dtype=float)
    hi = np.asarray(hi, dtype=float)
    dim = len(lo)
    face_velocity = face_velocity or {}
    ranges = []
    for a in range(dim):
        if walled[a][0] and walled[a][1] or not (walled[a][0] or walled[a][1]):
            n = cell_count(hi[a] - lo[a], l0, f"box extent along axis {a}")
        else:  # an open side (the top of a tank): the walls reach at least to hi
            n = int(np.ceil((hi[a] - lo[a]) / l0 - 1e-6))
            hi = hi.copy()
            hi[a] = lo[a] + n * l0
        k0 = -layers if walled[a][0] else 0
        k1 = n + layers if walled[a][1] else n
        ranges.append(lo[a] + (np.arange(k0, k1) + 0.5) * l0)
    mesh = np.meshgrid(*ranges, indexing="ij")
    pts = np.column_stack([m.ravel() for m in mesh])
    excess = np.zeros_like(pts)
    sign = np.zeros_like(pts)
    for a in range(dim):
        below = lo[a] - pts[:, a]
        above = pts[:, a] - hi[a]
        if walled[a][0]:
            m = below > 0
            excess[m, a] = below[m]
            sign[m, a] = 1.0
        if walled[a][1]:
            m = above > 0
            excess[m, a] = above[m]
            sign[m, a] = -1.0
    inside = np.all(excess == 0, axis=1)
    pts, excess, sign = pts[~inside], excess[~inside], sign[~inside]
    depth = np.sqrt(np.sum(excess ** 2, axis=1))
    normal = sign * excess / depth[:, None]
    kind = np.where(excess.max(axis=1) < l0, WALL, DUMMY).astype(np.int8)
    nonzero = excess > 0
    single = nonzero.sum(axis=1) == 1
    face_axis = np.argmax(nonzero, axis=1)
    face_side = np.where(sign[np.arange(len(pts)), face_axis] > 0, 0, 1)
    slip = np.zeros(len(pts), dtype=np.int8)
    for axis, side in slip_faces:
        slip[single & (face_axis == axis) & (face_side == side)] = 1
    velocity = np.zeros_like(pts)
    for (axis, side), vel in face_velocity.items():
        m = single & (face_axis == axis) & (face_side == side)
        velocity[m] = np.asarray(vel, dtype=float)
    return make_wall(pts, normal, depth, kind, velocity=velocity, slip=slip)


def wall_layers(re_max_ratio: float) -> int:
    """Layers behind a wall so that a fluid particle half a spacing from it sees a full kernel."""
    return int(np.ceil(re_max_ratio - 0.5))


def fluid_block(lo, hi, l0: float) -> ParticleArrays:
    """Fluid particles on the lattice of the box [lo, hi]."""
    return make_fluid(lattice_points(lo, hi, l0))


def rotation_to_slope(dim: int, slope_deg: float, g: float) -> np.ndarray:
    """Gravity in slope-aligned axes: x down the slope, last axis normal to the bed.

    .. math:: g = g(\\sin\\theta, [0,] -\\cos\\theta)
    """
    th = np.deg2rad(slope_deg)
    vec = np.zeros(dim)
    vec[0] = g * np.sin(th)
    vec[-1] = -g * np.cos(th)
    return vec
