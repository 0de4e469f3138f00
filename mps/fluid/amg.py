r"""Smoothed-aggregation algebraic multigrid as the preconditioner of CG, in numba: set-up, V-cycle and
CG are thread-parallel and give bitwise the same result with any number of threads.

Set-up (Vaněk, Mandel & Brezina 1996), level by level until at most :data:`MAX_COARSE` rows are left:

1. aggregates of the matrix graph (every off-diagonal entry a strong connection), in the three
   passes of the paper: a node whose neighbours are all free founds an aggregate of itself and its
   neighbours; a node left over joins the aggregate of its strongest aggregated neighbour; what is
   still free founds aggregates of itself and its free neighbours. Rows without off-diagonal entries
   (the Dirichlet rows of the free surface) join no aggregate: the smoother solves them exactly;
2. the tentative prolongator :math:`T` (column :math:`J` is the normalised indicator of aggregate
   :math:`J`) smoothed by one damped Jacobi step,
   :math:`P = (I - \tfrac{\omega}{\rho} D^{-1} A)\,T` with :math:`\omega = 4/3` and :math:`\rho` an
   estimate of the spectral radius of :math:`D^{-1}A` (:data:`POWER_STEPS` power iterations);
3. the restriction :math:`R = P^T` and the Galerkin coarse matrix :math:`A_c = R A P`.

The coarsest level is solved by its dense inverse (a pseudo-inverse if Cholesky fails).

Smoother: block-hybrid Gauss-Seidel (the "hybrid" smoother of parallel AMG codes; Baker, Falgout,
Kolev & Yang 2011): Gauss-Seidel inside each block of about :data:`GS_BLOCK` consecutive rows, Jacobi
between blocks (columns of other blocks read the iterate from before the sweep),

.. math:: x_i \leftarrow \frac{1}{a_{ii}}\Big(b_i - \sum_{j \in B, j \ne i} a_{ij} x_j^{new}
          - \sum_{j \notin B} a_{ij} x_j^{old}\Big).

Each side of the coarse correction runs one symmetric sweep (forward, then backward) on the finest
level and :data:`COARSE_SWEEPS` on the coarser ones, so the V-cycle is a symmetric operator, as CG
(Hestenes & Stiefel 1952) needs. A sweep writes a second vector instead of copying the old iterate
(forward into a work vector, backward back), and the residual is restricted in one pass as
:math:`R b - (RA) x` with :math:`RA = (AP)^T`. The blocks are fixed by the row count, not by the
threads; every loop writes only its own rows; dot products are sums over fixed chunks of rows added
in chunk order; the aggregation runs serially. Hence the thread count does not change a single bit
of the result.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from mps.fluid.csr import row_diagonal, row_dot

#: rows per chunk of the deterministic dot products (partial sums added in chunk order)
CHUNK = 1024
#: rows per block of the hybrid Gauss-Seidel smoother (fixed, so results do not depend on threads)
GS_BLOCK = 1024
#: levels with fewer rows than this run their loops serially (a parallel region costs more)
PARALLEL_ROWS = 1024
#: vector updates and dot products (a few flops a row) run in parallel from this many rows; below it
#: waking the second thread costs more than the loop (p = z + beta p on 1.4e4 rows: 6 us on one
#: thread, 18 us on two)
VECTOR_PARALLEL = 65536
#: a dense coarsest level from this many rows is applied in parallel (n^2 work)
DENSE_PARALLEL_ROWS = 128
#: symmetric smoothing sweeps on each side of the coarse correction on the levels below the finest
#: (they are about 1/30 of its size each; more sweeps there make up for their inexact coarse solve)
COARSE_SWEEPS = 8
#: a level whose aggregates are more than this fraction of its rows ends the coarsening
COARSENING_LIMIT = 0.8
#: the coarsest level has at most this many rows (solved by its dense inverse)
MAX_COARSE = 500
MAX_LEVELS = 12
#: Jacobi damping of the prolongation smoother (times 1 / spectral radius of D^-1 A)
OMEGA = 4.0 / 3.0
#: power iterations of the spectral-radius estimate
POWER_STEPS = 8


# --- set-up ------------------------------------------------------------------------------------------
@njit(cache=True)
def aggregate(indptr, indices, data, n):
    """Aggregate index of every row (-1: a row without off-diagonal entries) and the aggregate count."""
    agg = np.full(n, -1, dtype=np.int64)
    nagg = 0
    for i in range(n):  # pass 1: free neighbourhoods found aggregates
        if agg[i] >= 0:
            continue
        neighbours = 0
        free = True
        for s in range(indptr[i], indptr[i + 1]):
            j = indices[s]
            if j == i or data[s] == 0.0:
                continue
            neighbours += 1
            if agg[j] >= 0:
                free = False
                break
        if neighbours == 0 or not free:
            continue
        agg[i] = nagg
        for s in range(indptr[i], indptr[i + 1]):
            j = indices[s]
            if j != i and data[s] != 0.0:
                agg[j] = nagg
        nagg += 1
    first = agg.copy()
    for i in range(n):  # pass 2: join the strongest neighbour's aggregate of pass 1
        if agg[i] >= 0:
            continue
        best = -1
        strength = 0.0
        for s in range(indptr[i], indptr[i + 1]):
            j = indices[s]
            if j != i and first[j] >= 0 and abs(data[s]) > strength:
                strength = abs(data[s])
                best = first[j]
        agg[i] = best
    for i in range(n):  # pass 3: what is left founds aggregates with its free neighbours
        if agg[i] >= 0:
            continue
        neighbours = 0
        for s in range(indptr[i], indptr[i + 1]):
            if indices[s] != i and data[s] != 0.0:
                neighbours += 1
        if neighbours == 0:
            continue
        agg[i] = nagg
        for s in range(indptr[i], indptr[i + 1]):
            j = indices[s]
            if j != i and data[s] != 0.0 and agg[j] < 0:
                agg[j] = nagg
        nagg += 1
    return agg, nagg


@njit(cache=True, parallel=True)
def diagonal(indptr, indices, data, n):
    """Diagonal of a CSR matrix (sum of the entries of column i in row i)."""
    d = np.zeros(n)
    for i in prange(n):
        d[i] = row_diagonal(indptr, indices, data, i)
    return d


@njit(cache=True, parallel=True)
def _scaled_spmv(indptr, indices, data, dhalf, v, out):
    """``out = D^-1/2 A D^-1/2 v``."""
    for i in prange(len(indptr) - 1):
        total = 0.0
        for s in range(indptr[i], indptr[i + 1]):
            total += data[s] * dhalf[indices[s]] * v[indices[s]]
        out[i] = dhalf[i] * total


@njit(cache=True)
def spectral_radius(indptr, indices, data, dinv):
    """Estimate of :math:`\\rho(D^{-1}A)` by power iteration on :math:`D^{-1/2}AD^{-1/2}` (same
    spectrum) from a fixed start vector; the last Rayleigh quotient."""
    n = dinv.shape[0]
    dhalf = np.sqrt(np.abs(dinv))
    v = np.empty(n)
    for i in range(n):
        v[i] = 1.0 + ((i * 7919) % 101) / 101.0  # fixed, not orthogonal to the top eigenvector
    w = np.empty(n)
    rho = 1.0
    for _ in range(POWER_STEPS):
        vv = chunk_dot(v, v)
        if vv == 0.0:
            return 1.0
        _scaled_spmv(indptr, indices, data, dhalf, v, w)
        rho = chunk_dot(v, w) / vv
        ww = np.sqrt(chunk_dot(w, w))
        if ww == 0.0:
            return 1.0
        for i in range(n):
            v[i] = w[i] / ww
    return abs(rho) if rho != 0.0 else 1.0


@njit(cache=True, parallel=True)
def _prolongator_rows(indptr, indices, data, agg, tval, dinv, scale, n, counts, write, pptr, pind, pval):
    """Row i of :math:`P = (I - s D^{-1}A)T`: count its distinct columns or write them (in the order
    they first appear)."""
    nchunks = (n + CHUNK - 1) // CHUNK
    for c in prange(nchunks):
        width = 1
        for i in range(c * CHUNK, min(n, (c + 1) * CHUNK)):
            width = max(width, indptr[i + 1] - indptr[i] + 1)
        cols = np.empty(width, dtype=np.int64)
        vals = np.empty(width)
        for i in range(c * CHUNK, min(n, (c + 1) * CHUNK)):
            m = 0
            if agg[i] >= 0:
                cols[0] = agg[i]
                vals[0] = tval[i]
                m = 1
            f = -scale * dinv[i]
            for s in range(indptr[i], indptr[i + 1]):
                j = indices[s]
                if agg[j] < 0:
                    continue
                value = f * data[s] * tval[j]
                hit = -1
                for q in range(m):
                    if cols[q] == agg[j]:
                        hit = q
                        break
                if hit < 0:
                    cols[m] = agg[j]
                    vals[m] = value
                    m += 1
                else:
                    vals[hit] += value
            if write:
                k = pptr[i]
                for q in range(m):
                    pind[k + q] = cols[q]
                    pval[k + q] = vals[q]
            else:
                counts[i] = m


def prolongator(indptr, indices, data, agg, nagg, dinv, rho):
    """CSR arrays of the smoothed prolongator :math:`P = (I - \\tfrac{\\omega}{\\rho}D^{-1}A)T`."""
    n = len(indptr) - 1
    sizes = np.bincount(agg[agg >= 0], minlength=nagg)
    tval = np.where(agg >= 0, 1.0 / np.sqrt(np.maximum(sizes[np.maximum(agg, 0)], 1)), 0.0)
    counts = np.zeros(n, dtype=np.int64)
    empty_i, empty_f = np.zeros(0, dtype=np.int64), np.zeros(0)
    _prolongator_rows(indptr, indices, data, agg, tval, dinv, OMEGA / rho, n, counts, False, counts, empty_i,
                      empty_f)
    pptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(counts, out=pptr[1:])
    pind = np.empty(pptr[-1], dtype=np.int64)
    pval = np.empty(pptr[-1])
    _prolongator_rows(indptr, indices, data, agg, tval, dinv, OMEGA / rho, n, counts, True, pptr, pind, pval)
    return pptr, pind, pval


@njit(cache=True)
def transpose(indptr, indices, data, ncols):
    """CSR of the transpose (rows of the result list their entries in increasing original row)."""
    n = len(indptr) - 1
    tptr = np.zeros(ncols + 1, dtype=np.int64)
    for s in range(indptr[n]):
        tptr[indices[s] + 1] += 1
    for c in range(ncols):
        tptr[c + 1] += tptr[c]
    fill = tptr[:-1].copy()
    tind = np.empty(indptr[n], dtype=np.int64)
    tval = np.empty(indptr[n])
    for i in range(n):
        for s in range(indptr[i], indptr[i + 1]):
            c = indices[s]
            tind[fill[c]] = i
            tval[fill[c]] = data[s]
            fill[c] += 1
    return tptr, tind, tval


@njit(cache=True, parallel=True)
def _product_rows(aptr, aind, aval, bptr, bind, bval, nrows, ncols, counts, write, cptr, cind, cval):
    """Rows of the sparse product C = A B: count their distinct columns or write them (first-appearance
    order; each chunk of rows has its own column marker: ``mark[col]`` is the last row that met col)."""
    nchunks = (nrows + CHUNK - 1) // CHUNK
    for c in prange(nchunks):
        mark = np.full(ncols, -1, dtype=np.int64)
        where = np.empty(ncols, dtype=np.int64)
        for i in range(c * CHUNK, min(nrows, (c + 1) * CHUNK)):
            start = cptr[i] if write else 0
            m = 0
            for s in range(aptr[i], aptr[i + 1]):
                j = aind[s]
                a = aval[s]
                for q in range(bptr[j], bptr[j + 1]):
                    col = bind[q]
                    if mark[col] != i:
                        mark[col] = i
                        if write:
                            where[col] = start + m
                            cind[start + m] = col
                            cval[start + m] = a * bval[q]
                        m += 1
                    elif write:
                        cval[where[col]] += a * bval[q]
            if not write:
                counts[i] = m


def product(aptr, aind, aval, bptr, bind, bval, ncols):
    """CSR arrays of the sparse product of two CSR matrices (``ncols``: columns of the second)."""
    nrows = len(aptr) - 1
    counts = np.zeros(nrows, dtype=np.int64)
    empty_i, empty_f = np.zeros(0, dtype=np.int64), np.zeros(0)
    _product_rows(aptr, aind, aval, bptr, bind, bval, nrows, ncols, counts, False, counts, empty_i, empty_f)
    cptr = np.zeros(nrows + 1, dtype=np.int64)
    np.cumsum(counts, out=cptr[1:])
    cind = np.empty(cptr[-1], dtype=np.int64)
    cval = np.empty(cptr[-1])
    _product_rows(aptr, aind, aval, bptr, bind, bval, nrows, ncols, counts, True, cptr, cind, cval)
    return cptr, cind, cval


@njit(cache=True)
def _dense(indptr, indices, data, n):
    out = np.zeros((n, n))
    for i in range(n):
        for s in range(indptr[i], indptr[i + 1]):
            out[i, indices[s]] += data[s]
    return out


def coarse_inverse(indptr, indices, data, n) -> np.ndarray:
    """Dense inverse of the coarsest matrix (symmetrised) from its Cholesky factor (LAPACK ``potrf``,
    ``potri``); a pseudo-inverse when it is not positive definite (e.g. a pure Neumann problem)."""
    # lazy for start-up speed: scipy.linalg loads only when a hierarchy is built
    from scipy.linalg import lapack

    dense = _dense(indptr, indices, data, n)
    dense = 0.5 * (dense + dense.T)
    factor, info = lapack.dpotrf(dense, lower=1)
    if info == 0:
        inverse, info = lapack.dpotri(factor, lower=1)
    if info != 0:
        return np.ascontiguousarray(np.linalg.pinv(dense, hermitian=True))
    lower = np.tril(inverse)
    return np.ascontiguousarray(lower + np.tril(inverse, -1).T)


@njit(cache=True)
def block_range(i, n):
    """First and end row of the smoother block of row ``i`` of ``n``: ``ceil(n / GS_BLOCK)`` blocks of
    equal size (block k covers ``[k n // nb, (k + 1) n // nb)``)."""
    nb = (n + GS_BLOCK - 1) // GS_BLOCK
    k = (i * nb) // n
    while (k + 1) * n // nb <= i:
        k += 1
    while k * n // nb > i:
        k -= 1
    return k * n // nb, (k + 1) * n // nb


@njit(cache=True)
def smoother_rows(indptr, indices, data, n):
    """The smoother's copy of a matrix: each row without its diagonal, its entries ordered as the
    columns of its own block before it, those after it, then the columns of other blocks.

    Returns ``ptr, lower, upper, ind, val``: the entries of row i are ``ptr[i]:ptr[i + 1]``, its own
    block's columns before i end at ``lower[i]``, after i at ``upper[i]``.
    """
    ptr = np.zeros(n + 1, dtype=np.int64)
    for i in range(n):
        c = 0
        for s in range(indptr[i], indptr[i + 1]):
            if indices[s] != i:
                c += 1
        ptr[i + 1] = ptr[i] + c
    ind = np.empty(ptr[n], dtype=np.uint32)
    val = np.empty(ptr[n])
    lower = np.empty(n, dtype=np.int64)
    upper = np.empty(n, dtype=np.int64)
    for i in range(n):
        lo, hi = block_range(i, n)
        k = ptr[i]
        for part in range(3):
            for s in range(indptr[i], indptr[i + 1]):
                j = indices[s]
                if j == i:
                    continue
                inside = lo <= j < hi
                if (part == 0 and inside and j < i) or (part == 1 and inside and j > i) or (part == 2 and not inside):
                    ind[k] = j
                    val[k] = data[s]
                    k += 1
            if part == 0:
                lower[i] = k
            elif part == 1:
                upper[i] = k
    return ptr, lower, upper, ind, val


class Hierarchy:
    """The levels as concatenated arrays for :func:`amg_pcg` (:meth:`arrays`).

    Level ``l`` has ``n[l]`` rows; its vectors live at ``vec[l]:vec[l + 1]`` of a work array (and of
    ``dinv``, ``s_lower``, ``s_upper``). ``*_row[l]:*_row[l + 1]`` is the slice of a matrix's row
    pointers (absolute offsets into its ``*_ind``, ``*_val``) on level ``l``: the smoother's copy of the
    level matrix ``s_*`` (:func:`smoother_rows`), the prolongator ``p_*`` (``n[l]`` rows), the restriction
    ``r_*`` and the restricted level matrix ``q_*`` = :math:`R_l A_l` (``n[l + 1]`` rows) of every level but
    the last; ``coarse`` is the inverse of the last level's matrix, or empty where the coarsening stopped
    above :data:`MAX_COARSE` rows (a matrix with few connections): that level is then smoothed
    (:data:`COARSE_SWEEPS` symmetric sweeps from 0) instead of solved.
    """

    def __init__(self, indptr, indices, data, n):
        mats = [(np.asarray(indptr, dtype=np.int64), np.asarray(indices, dtype=np.int64),
                 np.asarray(data, dtype=np.float64))]
        sizes = [int(n)]
        prolongators, restrictions, restricted = [], [], []
        while sizes[-1] > MAX_COARSE and len(sizes) < MAX_LEVELS:
            aptr, aind, aval = mats[-1]
            agg, nagg = aggregate(aptr, aind, aval, sizes[-1])
            if nagg == 0 or nagg > COARSENING_LIMIT * sizes[-1]:
                break  # no (or too little) coarsening: the last level is smoothed instead of solved
            d = diagonal(aptr, aind, aval, sizes[-1])
            dinv = np.where(d != 0.0, 1.0 / np.where(d != 0.0, d, 1.0), 0.0)
            rho = spectral_radius(aptr, aind, aval, dinv)
            p = prolongator(aptr, aind, aval, agg, nagg, dinv, rho)
            r = transpose(*p, nagg)
            ap = product(aptr, aind, aval, *p, nagg)
            mats.append(product(*r, *ap, nagg))
            prolongators.append(p)
            restrictions.append(r)
            restricted.append(transpose(*ap, nagg))  # R A = (A P)^T for a symmetric A
            sizes.append(int(nagg))
        self.n = np.array(sizes, dtype=np.int64)
        self.vec = np.zeros(len(sizes) + 1, dtype=np.int64)
        np.cumsum(self.n, out=self.vec[1:])
        self.dinv = np.concatenate([_inverse_diagonal(*m, k) for m, k in zip(mats, sizes)])
        direct = sizes[-1] <= MAX_COARSE
        self.coarse = coarse_inverse(*mats[-1], sizes[-1]) if direct else np.zeros((0, 0))
        smoothers = [smoother_rows(*m, k) for m, k in zip(mats if not direct else mats[:-1], sizes)]
        self.s_row, self.s_ptr, self.s_ind, self.s_val = _concat([(s[0], s[3], s[4]) for s in smoothers])
        shift = [self.s_ptr[self.s_row[k]] for k in range(len(smoothers))]
        self.s_lower = _joined([s[1] + shift[k] for k, s in enumerate(smoothers)])
        self.s_upper = _joined([s[2] + shift[k] for k, s in enumerate(smoothers)])
        self.p_row, self.p_ptr, self.p_ind, self.p_val = _concat(prolongators)
        self.r_row, self.r_ptr, self.r_ind, self.r_val = _concat(restrictions)
        self.q_row, self.q_ptr, self.q_ind, self.q_val = _concat(restricted)
        self.flat = (self.n, self.vec, self.dinv, self.s_row, self.s_ptr, self.s_lower, self.s_upper, self.s_ind,
                     self.s_val, self.p_row, self.p_ptr, self.p_ind, self.p_val, self.r_row, self.r_ptr, self.r_ind,
                     self.r_val, self.q_row, self.q_ptr, self.q_ind, self.q_val, self.coarse)

    def arrays(self) -> tuple:
        return self.flat

    @property
    def levels(self) -> int:
        return len(self.n)


def _joined(parts):
    return np.concatenate(parts) if parts else np.zeros(0, dtype=np.int64)


def _inverse_diagonal(indptr, indices, data, n) -> np.ndarray:
    d = diagonal(indptr, indices, data, n)
    return np.where(d > 0.0, 1.0 / np.where(d > 0.0, d, 1.0), 0.0)


def _concat(matrices):
    """CSR matrices stacked: where each one's row pointers start, the absolute row pointers, 32-bit
    columns (12 instead of 16 bytes an entry in the memory-bound sweeps; unsigned, so numba indexes
    without a negative-index test) and values."""
    rows, ptrs, inds, vals = [0], [], [], []
    nnz = 0
    for ptr, ind, val in matrices:
        ptrs.append(ptr - ptr[0] + nnz)
        inds.append(ind)
        vals.append(val)
        nnz += len(val)
        rows.append(rows[-1] + len(ptr))
    if not ptrs:
        return (np.zeros(1, dtype=np.int64), np.zeros(1, dtype=np.int64), np.zeros(0, dtype=np.uint32),
                np.zeros(0))
    return (np.array(rows, dtype=np.int64), np.concatenate(ptrs), np.concatenate(inds).astype(np.uint32),
            np.concatenate(vals))


# --- V-cycle -----------------------------------------------------------------------------------------
# The kernels take the views of one level (row pointers absolute into ind/val, vectors of the level).
@njit(cache=True, inline="always")
def _forward(ptr, lower, ind, val, lo, hi, xin, xout, b, dinv, zero):
    """Forward Gauss-Seidel over the rows [lo, hi) of one block: rows before i read the new iterate
    ``xout``, the others the old one ``xin`` (``zero``: the old iterate is 0)."""
    for i in range(lo, hi):
        total = 0.0
        for s in range(ptr[i], lower[i]):
            total += val[s] * xout[ind[s]]
        if not zero:
            for s in range(lower[i], ptr[i + 1]):
                total += val[s] * xin[ind[s]]
        xout[i] = dinv[i] * (b[i] - total)


@njit(cache=True, inline="always")
def _backward(ptr, lower, upper, ind, val, lo, hi, xin, xout, b, dinv, r):
    """Backward Gauss-Seidel over the rows [lo, hi) of one block; returns :math:`\\sum r_i x_i` of the
    block (when ``r`` is given: the CG's dot product comes with the last sweep)."""
    dot = 0.0
    for i in range(hi - 1, lo - 1, -1):
        total = 0.0
        for s in range(lower[i], upper[i]):
            total += val[s] * xout[ind[s]]
        for s in range(ptr[i], lower[i]):
            total += val[s] * xin[ind[s]]
        for s in range(upper[i], ptr[i + 1]):
            total += val[s] * xin[ind[s]]
        xout[i] = dinv[i] * (b[i] - total)
        if r.shape[0]:
            dot += r[i] * xout[i]
    return dot


@njit(cache=True, parallel=True)
def _smooth(ptr, lower, upper, ind, val, x, b, dinv, t, zero, r, part, par):
    """One symmetric hybrid Gauss-Seidel sweep of a level, ``x`` in place (``t``: the intermediate
    iterate; ``zero``: x starts at 0). With ``r`` of the level's size, returns :math:`r\\cdot x` (sums of
    the blocks, added in block order)."""
    n = x.shape[0]
    nb = (n + GS_BLOCK - 1) // GS_BLOCK
    if par:
        for k in prange(nb):
            _forward(ptr, lower, ind, val, k * n // nb, (k + 1) * n // nb, x, t, b, dinv, zero)
        for k in prange(nb):
            part[k] = _backward(ptr, lower, upper, ind, val, k * n // nb, (k + 1) * n // nb, t, x, b, dinv, r)
    else:
        for k in range(nb):
            _forward(ptr, lower, ind, val, k * n // nb, (k + 1) * n // nb, x, t, b, dinv, zero)
        for k in range(nb):
            part[k] = _backward(ptr, lower, upper, ind, val, k * n // nb, (k + 1) * n // nb, t, x, b, dinv, r)
    total = 0.0
    for k in range(nb):
        total += part[k]
    return total


@njit(cache=True, parallel=True)
def _restrict(rptr, rind, rval, qptr, qind, qval, b, x, bc, xc, par):
    """Restricted residual :math:`b_c = R(b - A x) = R b - (R A) x` and :math:`x_c = 0` on the next level."""
    if par:
        for i in prange(bc.shape[0]):
            bc[i] = row_dot(rptr, rind, rval, i, b) - row_dot(qptr, qind, qval, i, x)
            xc[i] = 0.0
    else:
        for i in range(bc.shape[0]):
            bc[i] = row_dot(rptr, rind, rval, i, b) - row_dot(qptr, qind, qval, i, x)
            xc[i] = 0.0


@njit(cache=True, parallel=True)
def _prolong(ptr, ind, val, xc, x, par):
    """``x += P x_c``."""
    if par:
        for i in prange(x.shape[0]):
            x[i] += row_dot(ptr, ind, val, i, xc)
    else:
        for i in range(x.shape[0]):
            x[i] += row_dot(ptr, ind, val, i, xc)


@njit(cache=True, parallel=True)
def _dense_apply(m, v, out, par):
    if par:
        for i in prange(out.shape[0]):
            total = 0.0
            for j in range(v.shape[0]):
                total += m[i, j] * v[j]
            out[i] = total
    else:
        for i in range(out.shape[0]):
            total = 0.0
            for j in range(v.shape[0]):
                total += m[i, j] * v[j]
            out[i] = total


@njit(cache=True)
def vcycle(h, r, z, xw, bw, tw, part):
    """``z = M^{-1} r``, one symmetric V-cycle of the hierarchy ``h`` (:meth:`Hierarchy.arrays`);
    returns :math:`r\\cdot z` (chunked in the smoother's blocks).

    Level 0 reads ``r`` and writes ``z``; the coarser levels use the work arrays at their offsets.
    """
    n, vec, dinv, s_row, s_ptr, s_lower, s_upper, s_ind, s_val = h[0], h[1], h[2], h[3], h[4], h[5], h[6], h[7], \
        h[8]
    p_row, p_ptr, p_ind, p_val, r_row, r_ptr, r_ind, r_val = h[9], h[10], h[11], h[12], h[13], h[14], h[15], h[16]
    q_row, q_ptr, q_ind, q_val, coarse = h[17], h[18], h[19], h[20], h[21]
    nlev = n.shape[0]
    none = r[:0]
    for lev in range(nlev):
        v0, v1 = vec[lev], vec[lev + 1]
        x = z if lev == 0 else xw[v0:v1]
        b = r if lev == 0 else bw[v0:v1]
        par = n[lev] >= PARALLEL_ROWS
        if lev == nlev - 1 and coarse.shape[0] == n[lev]:
            _dense_apply(coarse, b, x, n[lev] >= DENSE_PARALLEL_ROWS)
            if nlev == 1:
                return chunk_dot(r, z)
            break
        ptr = s_ptr[s_row[lev]:s_row[lev + 1]]
        lower, upper, d, t = s_lower[v0:v1], s_upper[v0:v1], dinv[v0:v1], tw[v0:v1]
        for sweep in range(1 if lev == 0 and nlev > 1 else COARSE_SWEEPS):
            _smooth(ptr, lower, upper, s_ind, s_val, x, b, d, t, sweep == 0, none, part, par)
        if lev == nlev - 1:  # a last level without a direct solve: smoothed only
            if nlev == 1:
                return chunk_dot(r, z)
            break
        v2 = vec[lev + 2]
        _restrict(r_ptr[r_row[lev]:r_row[lev + 1]], r_ind, r_val, q_ptr[q_row[lev]:q_row[lev + 1]], q_ind, q_val,
                  b, x, bw[v1:v2], xw[v1:v2], par)  # its work grows with the fine level
    dot = 0.0
    for lev in range(nlev - 2, -1, -1):
        v0, v1 = vec[lev], vec[lev + 1]
        x = z if lev == 0 else xw[v0:v1]
        b = r if lev == 0 else bw[v0:v1]
        par = n[lev] >= PARALLEL_ROWS
        ptr = s_ptr[s_row[lev]:s_row[lev + 1]]
        lower, upper, d, t = s_lower[v0:v1], s_upper[v0:v1], dinv[v0:v1], tw[v0:v1]
        _prolong(p_ptr[p_row[lev]:p_row[lev + 1]], p_ind, p_val, xw[v1:vec[lev + 2]], x, par)
        sweeps = 1 if lev == 0 else COARSE_SWEEPS
        for sweep in range(sweeps):
            last = lev == 0 and sweep == sweeps - 1
            dot = _smooth(ptr, lower, upper, s_ind, s_val, x, b, d, t, False, r if last else none, part, par)
    return dot


# --- CG ----------------------------------------------------------------------------------------------
@njit(cache=True, inline="always")
def _sum_parts(part, nc):
    """The in-order sum of the first ``nc`` per-chunk sums (the fixed order that makes a reduction
    independent of the thread count)."""
    total = 0.0
    for c in range(nc):
        total += part[c]
    return total


@njit(cache=True, inline="always")
def _dot_chunk(a, b, lo, hi):
    s = 0.0
    for i in range(lo, hi):
        s += a[i] * b[i]
    return s


@njit(cache=True, parallel=True)
def chunk_dot(a, b):
    """:math:`a\\cdot b` as the in-order sum of per-chunk sums of :data:`CHUNK` rows (in one thread below
    :data:`VECTOR_PARALLEL` rows)."""
    n = a.shape[0]
    nc = (n + CHUNK - 1) // CHUNK
    part = np.empty(nc)
    if n >= VECTOR_PARALLEL:
        for c in prange(nc):
            part[c] = _dot_chunk(a, b, c * CHUNK, min(n, (c + 1) * CHUNK))
    else:
        for c in range(nc):
            part[c] = _dot_chunk(a, b, c * CHUNK, min(n, (c + 1) * CHUNK))
    return _sum_parts(part, nc)


@njit(cache=True, parallel=True)
def _spmv_dot(indptr, indices, data, p, ap, part):
    """``ap = A p``; return :math:`p\\cdot Ap` (chunked sums)."""
    n = p.shape[0]
    nc = (n + CHUNK - 1) // CHUNK
    for c in prange(nc):
        s = 0.0
        for i in range(c * CHUNK, min(n, (c + 1) * CHUNK)):
            total = row_dot(indptr, indices, data, i, p)
            ap[i] = total
            s += p[i] * total
        part[c] = s
    return _sum_parts(part, nc)


@njit(cache=True, parallel=True)
def _residual_norm2(indptr, indices, data, x, b, r, part):
    """``r = b - A x``; return :math:`r\\cdot r`."""
    n = b.shape[0]
    nc = (n + CHUNK - 1) // CHUNK
    for c in prange(nc):
        s = 0.0
        for i in range(c * CHUNK, min(n, (c + 1) * CHUNK)):
            r[i] = b[i] - row_dot(indptr, indices, data, i, x)
            s += r[i] * r[i]
        part[c] = s
    return _sum_parts(part, nc)


@njit(cache=True, inline="always")
def _update_chunk(x, p, r, ap, alpha, lo, hi):
    s = 0.0
    for i in range(lo, hi):
        x[i] += alpha * p[i]
        r[i] -= alpha * ap[i]
        s += r[i] * r[i]
    return s


@njit(cache=True, parallel=True)
def _update(x, p, r, ap, alpha, part):
    """``x += alpha p``, ``r -= alpha A p``; return :math:`r\\cdot r` (chunked sums; in one thread below
    :data:`VECTOR_PARALLEL` rows, where waking a second thread costs more than the loop)."""
    n = x.shape[0]
    nc = (n + CHUNK - 1) // CHUNK
    if n >= VECTOR_PARALLEL:
        for c in prange(nc):
            part[c] = _update_chunk(x, p, r, ap, alpha, c * CHUNK, min(n, (c + 1) * CHUNK))
    else:
        for c in range(nc):
            part[c] = _update_chunk(x, p, r, ap, alpha, c * CHUNK, min(n, (c + 1) * CHUNK))
    return _sum_parts(part, nc)


@njit(cache=True, parallel=True)
def _direction(p, z, beta):
    """``p = z + beta p`` (in one thread below :data:`VECTOR_PARALLEL` rows)."""
    if p.shape[0] >= VECTOR_PARALLEL:
        for i in prange(p.shape[0]):
            p[i] = z[i] + beta * p[i]
    else:
        for i in range(p.shape[0]):
            p[i] = z[i] + beta * p[i]


@njit(cache=True)
def amg_pcg(h, indptr, indices, data, b, x, tol, maxiter):
    """CG on CSR ``A`` preconditioned by :func:`vcycle` of ``h``; ``x`` is the start and the result.

    Stops when :math:`\\|r_k\\| \\le \\mathrm{tol}\\,\\|b\\|`.

    Returns
    -------
    iterations : int
    relative_residual : float
        :math:`\\|b - A x\\|/\\|b\\|`, recomputed from the final ``x`` (0 when b = 0).
    """
    n = b.shape[0]
    part = np.empty((n + CHUNK - 1) // CHUNK)
    bnorm = np.sqrt(chunk_dot(b, b))
    if bnorm == 0.0:
        x[:] = 0.0
        return 0, 0.0
    total = h[1][-1]
    xw, bw, tw = np.zeros(total), np.zeros(total), np.zeros(total)
    gpart = np.empty((n + GS_BLOCK - 1) // GS_BLOCK)
    ap, r, z = np.empty(n), np.empty(n), np.empty(n)
    rnorm = np.sqrt(_residual_norm2(indptr, indices, data, x, b, r, part))
    it = 0
    if rnorm > tol * bnorm:
        rz = vcycle(h, r, z, xw, bw, tw, gpart)
        p = z.copy()
        while it < maxiter:
            pap = _spmv_dot(indptr, indices, data, p, ap, part)
            if pap <= 0.0:
                break
            alpha = rz / pap
            rnorm = np.sqrt(_update(x, p, r, ap, alpha, part))
            it += 1
            if rnorm <= tol * bnorm:
                break
            rz_new = vcycle(h, r, z, xw, bw, tw, gpart)
            _direction(p, z, rz_new / rz)
            rz = rz_new
    return it, np.sqrt(_residual_norm2(indptr, indices, data, x, b, ap, part)) / bnorm
