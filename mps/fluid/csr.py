"""Row primitives of a CSR matrix (``indptr``, ``indices``, ``data``), inlined into the solvers' kernels
(:mod:`mps.fluid.linalg`, :mod:`mps.fluid.amg`).

Each sums the entries of one row in storage order, so every kernel built on them gives the same bits
whatever its threading.
"""

from __future__ import annotations

from numba import njit


@njit(cache=True, inline="always")
def row_dot(indptr, indices, data, i, v):
    """:math:`(A v)_i = \\sum_s a_{is} v_{j(s)}` over row ``i`` in storage order."""
    total = 0.0
    for s in range(indptr[i], indptr[i + 1]):
        total += data[s] * v[indices[s]]
    return total


@njit(cache=True, inline="always")
def row_diagonal(indptr, indices, data, i):
    """:math:`a_{ii}`: the sum of row ``i``'s entries in column ``i`` (0 when it stores none)."""
    total = 0.0
    for s in range(indptr[i], indptr[i + 1]):
        if indices[s] == i:
            total += data[s]
    return total
