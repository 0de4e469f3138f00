r"""Collision safety net (Koshizuka & Oka 1996; MPS-Basic): pairs closer than :math:`\alpha_c l_0`
that approach each other exchange the normal relative velocity with restitution :math:`e`.

For fluid i and neighbour j with unit vector :math:`n = r_{ij}/|r_{ij}|` and approach speed
:math:`v_n = (u_i - u_j)\cdot n > 0`:

.. math:: \Delta u_i = -\frac{m_j}{m_i + m_j}(1 + e)\, v_n\, n

(equal masses: factor 1/2; a wall neighbour has infinite mass: factor 1). Velocity changes are
computed from the old velocities of all pairs (Jacobi), so the result does not depend on the order of
particles or threads; positions move by :math:`\Delta t\,\Delta u`. The number of corrected pairs is
returned so runs can report how often the net was needed.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from mps.fluid.operators import pair
from mps.fluid.particles import FLUID


@njit(cache=True, parallel=True)
def _impulses(x, u, kind, indptr, indices, dist, e, per, box, nfluid, du, hits):
    dist2 = dist * dist
    dim = x.shape[1]
    for i in prange(nfluid):
        r = np.zeros(3)
        d = np.zeros(3)
        count = 0
        for s in range(indptr[i], indptr[i + 1]):
            j = indices[s]
            r[0], r[1], r[2], rr = pair(x, i, j, per, box)
            if rr >= dist2 or rr == 0.0:
                continue
            inv = 1.0 / np.sqrt(rr)
            vn = 0.0
            for a in range(dim):
                vn += (u[i, a] - u[j, a]) * r[a] * inv
            if vn <= 0.0:
                continue
            share = 0.5 if kind[j] == FLUID else 1.0
            for a in range(dim):
                d[a] -= share * (1.0 + e) * vn * r[a] * inv
            count += 1
        for a in range(dim):
            du[i, a] = d[a]
        hits[i] = count


def collide(x, u, kind, indptr, indices, dist, e, dt, per, box, nfluid) -> int:
    """Apply the collision correction in place; return the number of (fluid-side) pair events."""
    dim = x.shape[1]
    du = np.zeros((nfluid, dim))
    hits = np.zeros(nfluid, dtype=np.int64)
    _impulses(x, u, kind, indptr, indices, dist, e, per, box, nfluid, du, hits)
    total = int(hits.sum())
    if total:
        u[:nfluid] += du
        x[:nfluid] += dt * du
    return total
