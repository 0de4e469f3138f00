r"""Viscous term: explicit update or backward-Euler implicit solve, variable viscosity, wall ghosts.

.. math::

    \Big(\frac{\partial u}{\partial t}\Big)_i = \frac{2d}{\lambda n^0 \rho}\sum_j \mu_{ij}(u_j - u_i) w_{ij},
    \qquad \mu_{ij} = \frac{2\mu_i\mu_j}{\mu_i + \mu_j}

(the pairwise harmonic mean keeps the flux between a stiff and a soft particle bounded by the soft
one, as resistances in series). Wall and dummy neighbours enter with ghost velocities
(:func:`mps.fluid.operators.wall_factors`): :math:`u_j - u_i \to -F_{ig}(u_i - u_w)` with
:math:`F = \beta_t(I - nn^T) + \beta_n nn^T` and :math:`\mu_{ig} = \mu_i`; the Navier slip of the bed
sits in :math:`\beta_t`.

Explicit Euler is stable only for small diffusion numbers :math:`\nu\Delta t/l_0^2`; the implicit form
(physics.md §4.4)

.. math:: (I - \Delta t\,\nu L)\,u^* = u^n + \Delta t\,a

is solved as one SPD system in the ``N_fluid * d`` interleaved velocity components (the wall terms
couple the components of a particle through :math:`F`; off-diagonal blocks are multiples of I).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from mps.fluid.operators import pair, wall_factors
from mps.fluid.particles import FLUID
from mps.fluid.weights import weight


@njit(cache=True, inline="always")
def harmonic(a, b):
    s = a + b
    return 2.0 * a * b / s if s > 0.0 else 0.0


@njit(cache=True, parallel=True)
def explicit_viscosity(x, u, kind, normal, depth, wvel, slipflag, mu, beta_s, slip_on, d_min,
                       indptr, indices, re, coef, dt, per, box, nfluid, out):
    """``out = u + dt * (viscous acceleration)`` for the fluid; ``coef`` = :math:`2d/(\\lambda n^0\\rho)`."""
    re2 = re * re
    dim = x.shape[1]
    for i in prange(nfluid):
        acc = np.zeros(3)
        for s in range(indptr[i], indptr[i + 1]):
            j = indices[s]
            r0, r1, r2, rr = pair(x, i, j, per, box)
            if rr >= re2:
                continue
            w = weight(np.sqrt(rr), re)
            if kind[j] == FLUID:
                c = harmonic(mu[i], mu[j]) * w
                for a in range(dim):
                    acc[a] += c * (u[j, a] - u[i, a])
            else:
                c = mu[i] * w
                bt, bn = wall_factors(r0, r1, r2, normal[j], depth[j], mu[i], beta_s,
                                      slip_on and slipflag[j] == 1, d_min)
                rel_n = 0.0
                for a in range(dim):
                    rel_n += (u[i, a] - wvel[j, a]) * normal[j, a]
                for a in range(dim):
                    rel = u[i, a] - wvel[j, a]
                    acc[a] -= c * (bt * (rel - rel_n * normal[j, a]) + bn * rel_n * normal[j, a])
        for a in range(dim):
            out[i, a] = u[i, a] + dt * coef * acc[a]


@njit(cache=True, parallel=True)
def _counts(x, kind, indptr, indices, re, per, box, nfluid, counts):
    re2 = re * re
    for i in prange(nfluid):
        c = 0
        for s in range(indptr[i], indptr[i + 1]):
            j = indices[s]
            if kind[j] != FLUID:
                continue
            r0, r1, r2, rr = pair(x, i, j, per, box)
            if rr < re2:
                c += 1
        counts[i] = c


@njit(cache=True, parallel=True)
def _fill(x, u, kind, normal, depth, wvel, slipflag, mu, beta_s, slip_on, d_min, indptr, indices, re,
          scale, per, box, nfluid, rowptr, cols, vals, rhs):
    re2 = re * re
    dim = x.shape[1]
    for i in prange(nfluid):
        block = np.zeros((3, 3))
        brhs = np.zeros(3)
        k = 0
        diag = 1.0
        for s in range(indptr[i], indptr[i + 1]):
            j = indices[s]
            r0, r1, r2, rr = pair(x, i, j, per, box)
            if rr >= re2:
                continue
            w = weight(np.sqrt(rr), re)
            if kind[j] == FLUID:
                c = scale * harmonic(mu[i], mu[j]) * w
                diag += c
                for a in range(dim):
                    pos = rowptr[i * dim + a] + dim + k
                    cols[pos] = j * dim + a
                    vals[pos] = -c
                k += 1
            else:
                c = scale * mu[i] * w
                bt, bn = wall_factors(r0, r1, r2, normal[j], depth[j], mu[i], beta_s,
                                      slip_on and slipflag[j] == 1, d_min)
                for a in range(dim):
                    for b in range(dim):
                        f = bn * normal[j, a] * normal[j, b]
                        if a == b:
                            f += bt * (1.0 - normal[j, a] * normal[j, b])
                        else:
                            f -= bt * normal[j, a] * normal[j, b]
                        block[a, b] += c * f
                        brhs[a] += c * f * wvel[j, b]
        for a in range(dim):
            start = rowptr[i * dim + a]
            for b in range(dim):
                cols[start + b] = i * dim + b
                vals[start + b] = block[a, b] + (diag if a == b else 0.0)
            rhs[i * dim + a] = u[i, a] + brhs[a]


def assemble_implicit(x, u, kind, normal, depth, wvel, slipflag, mu, beta_s, slip_on, d_min,
                      indptr, indices, re, coef, dt, per, box, nfluid):
    """CSR matrix and right-hand side of :math:`(I - \\Delta t\\,\\nu L) u^* = u` (interleaved components).

    Each row (i, a) stores first the d entries of particle i's diagonal block, then one entry per
    fluid neighbour.
    """
    dim = x.shape[1]
    counts = np.empty(nfluid, dtype=np.int64)
    _counts(x, kind, indptr, indices, re, per, box, nfluid, counts)
    per_row = np.repeat(counts + dim, dim)
    rowptr = np.zeros(nfluid * dim + 1, dtype=np.int64)
    np.cumsum(per_row, out=rowptr[1:])
    cols = np.empty(rowptr[-1], dtype=np.int64)
    vals = np.empty(rowptr[-1], dtype=np.float64)
    rhs = np.empty(nfluid * dim, dtype=np.float64)
    _fill(x, u, kind, normal, depth, wvel, slipflag, mu, beta_s, slip_on, d_min, indptr, indices, re,
          dt * coef, per, box, nfluid, rowptr, cols, vals, rhs)
    return rowptr, cols, vals, rhs
