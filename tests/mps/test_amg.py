"""The numba smoothed-aggregation AMG (mps.fluid.amg): aggregates, the Galerkin product, the solution
against a direct solve, and bitwise the same result with 1 and 2 threads on systems large enough for
the parallel loops."""

import numba
import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from mps.fluid import amg
from mps.fluid.linalg import SPDSolver


def _lattice_system(side: int, radius: float = 3.1, shift: float = 1e-3, surface_every: int = 0):
    """SPD matrix of an MPS-like Laplacian on a side x side lattice (weights re/r - 1) plus a diagonal
    shift; with ``surface_every``, every so many rows become identity rows with their columns dropped
    (the Dirichlet rows of a free surface)."""
    idx = np.arange(side * side).reshape(side, side)
    rows, cols, vals = [], [], []
    reach = int(radius)
    for dx in range(-reach, reach + 1):
        for dy in range(-reach, reach + 1):
            r = np.hypot(dx, dy)
            if 0 < r < radius:
                a = idx[max(0, dx):side + min(0, dx), max(0, dy):side + min(0, dy)].ravel()
                b = idx[max(0, -dx):side + min(0, -dx), max(0, -dy):side + min(0, -dy)].ravel()
                rows.append(a), cols.append(b), vals.append(np.full(a.size, -(radius / r - 1.0)))
    off = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                        shape=(side * side, side * side))
    diag = -np.asarray(off.sum(axis=1)).ravel() + shift
    matrix = (off + sp.diags(diag)).tocsr()
    if surface_every:
        keep = np.ones(side * side, dtype=bool)
        keep[::surface_every] = False
        mask = sp.diags(keep.astype(float))
        matrix = (mask @ matrix @ mask + sp.diags((~keep).astype(float) * diag.mean())).tocsr()
    matrix.eliminate_zeros()
    return matrix


def _csr(matrix):
    return matrix.indptr.astype(np.int64), matrix.indices.astype(np.int64), matrix.data.astype(np.float64)


def test_aggregates_cover_every_connected_row_once_and_leave_isolated_rows_out():
    matrix = _lattice_system(30, surface_every=7)
    indptr, indices, data = _csr(matrix)
    agg, nagg = amg.aggregate(indptr, indices, data, matrix.shape[0])
    isolated = np.diff(indptr) == 1  # only the diagonal entry
    assert np.all(agg[isolated] == -1) and np.all(agg[~isolated] >= 0)
    assert set(np.unique(agg[~isolated])) == set(range(nagg))
    assert 900 / 60 < nagg < 900 / 5  # neighbourhoods of ~28 rows: a strong coarsening


def test_galerkin_product_and_transpose_match_scipy():
    matrix = _lattice_system(24)
    indptr, indices, data = _csr(matrix)
    n = matrix.shape[0]
    agg, nagg = amg.aggregate(indptr, indices, data, n)
    dinv = 1.0 / matrix.diagonal()
    pptr, pind, pval = amg.prolongator(indptr, indices, data, agg, nagg, dinv, 1.3)
    p = sp.csr_matrix((pval, pind, pptr), shape=(n, nagg))
    # P = (I - 4/3 / rho D^-1 A) T with T the normalised aggregate indicator
    sizes = np.bincount(agg, minlength=nagg)
    t = sp.csr_matrix((1.0 / np.sqrt(sizes[agg]), (np.arange(n), agg)), shape=(n, nagg))
    expected = t - (amg.OMEGA / 1.3) * sp.diags(dinv) @ matrix @ t
    assert abs(p - expected).max() < 1e-12
    rptr, rind, rval = amg.transpose(pptr, pind, pval, nagg)
    assert abs(sp.csr_matrix((rval, rind, rptr), shape=(nagg, n)) - p.T).max() == 0.0
    cptr, cind, cval = amg.product(*amg.product(rptr, rind, rval, indptr, indices, data, n), pptr, pind, pval, nagg)
    galerkin = sp.csr_matrix((cval, cind, cptr), shape=(nagg, nagg))
    assert abs(galerkin - p.T @ matrix @ p).max() < 1e-10 * abs(matrix).max()


@pytest.mark.parametrize("side, surface_every", [(80, 0), (120, 11)])
def test_amg_pcg_matches_a_direct_solve_and_does_not_depend_on_threads(side, surface_every):
    matrix = _lattice_system(side, surface_every=surface_every)
    assert matrix.shape[0] > 2 * amg.PARALLEL_ROWS and matrix.shape[0] > 4 * amg.GS_BLOCK
    rng = np.random.default_rng(7)
    b = rng.standard_normal(matrix.shape[0])
    exact = spla.spsolve(matrix.tocsc(), b)
    results = []
    previous = numba.get_num_threads()
    try:
        for threads in (1, 2):
            numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
            solver = SPDSolver("test", 1e-10, 500, method="amg")
            x = np.zeros_like(b)
            stats = solver.solve(*_csr(matrix), b, x)
            results.append((x, stats.iterations))
    finally:
        numba.set_num_threads(previous)
    (x1, it1), (x2, it2) = results
    assert np.array_equal(x1, x2) and it1 == it2
    assert it1 < 30  # Jacobi CG needs several hundred on these systems
    assert np.max(np.abs(x1 - exact)) <= 1e-7 * np.max(np.abs(exact))


def test_small_and_unconnected_systems_are_solved_directly_or_by_the_smoother():
    rng = np.random.default_rng(3)
    small = _lattice_system(12)  # 144 rows: one level, its dense inverse
    diagonal = sp.diags(rng.random(3000) + 1.0).tocsr()  # no connections: no coarse level, smoothed only
    for matrix in (small, diagonal):
        b = rng.standard_normal(matrix.shape[0])
        x = np.zeros_like(b)
        stats = SPDSolver("test", 1e-10, 100, method="amg").solve(*_csr(matrix), b, x)
        assert stats.iterations <= 2
        assert np.max(np.abs(matrix @ x - b)) <= 1e-9 * np.max(np.abs(b))
    assert amg.Hierarchy(*_csr(small), 144).levels == 1
    assert amg.Hierarchy(*_csr(diagonal), 3000).coarse.size == 0
