r"""Sparse symmetric positive definite solves: numba CG with a Jacobi preconditioner, and CG
preconditioned by a smoothed-aggregation AMG hierarchy (:mod:`mps.fluid.amg`) that is reused while it
converges well.

The Jacobi CG runs serially (deterministic sums, no thread start-up cost on small systems); the AMG
set-up, V-cycle and CG run thread-parallel with sums over fixed blocks, so every solve is bitwise
independent of the number of threads.

Conjugate gradients (Hestenes & Stiefel 1952), preconditioned:

.. math::

    r_0 = b - A x_0,\; z_0 = M^{-1} r_0,\; p_0 = z_0;\quad
    \alpha_k = \frac{r_k^T z_k}{p_k^T A p_k},\; x_{k+1} = x_k + \alpha_k p_k,\;
    r_{k+1} = r_k - \alpha_k A p_k,\; \beta_k = \frac{r_{k+1}^T z_{k+1}}{r_k^T z_k}

stopped when :math:`\|r_k\| \le \mathrm{tol}\,\|b\|`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from numba import njit

from dem_terrains.errors import SimulationError
from mps.fluid.csr import row_diagonal, row_dot


@njit(cache=True)
def spmv(indptr, indices, data, v, out):
    """``out = A v`` for a CSR matrix."""
    n = len(indptr) - 1
    for i in range(n):
        out[i] = row_dot(indptr, indices, data, i, v)


@njit(cache=True)
def dot(a, b):
    """Dot product in index order."""
    acc = 0.0
    for i in range(a.shape[0]):
        acc += a[i] * b[i]
    return acc


@njit(cache=True)
def cg_jacobi(indptr, indices, data, b, x, tol, maxiter):
    """Jacobi-preconditioned CG on CSR ``A``; ``x`` holds the start and receives the solution.

    Serial on purpose: the systems it serves are small (larger ones go to AMG), where the start-up
    of parallel regions on a loaded 2-core machine costs more than the loop, and a serial sum is
    deterministic.

    Returns
    -------
    iterations : int
    relative_residual : float
        :math:`\\|r\\|/\\|b\\|` at exit (0 when b = 0).
    """
    n = b.shape[0]
    dinv = np.empty(n)
    for i in range(n):
        d = row_diagonal(indptr, indices, data, i)
        dinv[i] = 1.0 / d if d > 0.0 else 1.0
    bnorm2 = dot(b, b)
    if bnorm2 == 0.0:
        x[:] = 0.0
        return 0, 0.0
    r = np.empty(n)
    z = np.empty(n)
    ap = np.empty(n)
    spmv(indptr, indices, data, x, ap)
    rz = 0.0
    rr = 0.0
    for i in range(n):
        r[i] = b[i] - ap[i]
        z[i] = dinv[i] * r[i]
        rz += r[i] * z[i]
        rr += r[i] * r[i]
    p = z.copy()
    target = tol * tol * bnorm2
    it = 0
    while rr > target and it < maxiter:
        pap = 0.0
        for i in range(n):
            total = row_dot(indptr, indices, data, i, p)
            ap[i] = total
            pap += p[i] * total
        if pap <= 0.0:
            break
        alpha = rz / pap
        rz_new = 0.0
        rr = 0.0
        for i in range(n):
            x[i] += alpha * p[i]
            r[i] -= alpha * ap[i]
            z[i] = dinv[i] * r[i]
            rz_new += r[i] * z[i]
            rr += r[i] * r[i]
        beta = rz_new / rz
        for i in range(n):
            p[i] = z[i] + beta * p[i]
        rz = rz_new
        it += 1
    return it, np.sqrt(rr / bnorm2)


@dataclass
class SolveStats:
    """Outcome of one linear solve."""

    iterations: int
    residual: float
    method: str
    rebuilt: bool = False


class SPDSolver:
    """CG with Jacobi for small systems, CG + smoothed-aggregation AMG (:mod:`mps.fluid.amg`) for large ones.

    The AMG hierarchy is built from the matrix of the step it is first needed and reused as the
    preconditioner of later matrices of the same size while the iteration count stays within
    ``reuse_factor`` times (+2) the count right after the build; otherwise it is rebuilt at the next
    solve, and also when the size changes or when :meth:`reset` is called (the solver does that at checkpoint steps so that a resumed
    run sees the same hierarchy as the uninterrupted one).

    Parameters
    ----------
    name : str
        For messages.
    tol : float
        Relative residual tolerance.
    maxiter : int
    method : {"auto", "cg", "amg"}
    amg_threshold : int
        ``auto`` uses AMG from this many unknowns on.
    reuse_factor : float
    """

    def __init__(self, name: str, tol: float, maxiter: int, method: str = "auto",
                 amg_threshold: int = 20000, reuse_factor: float = 1.5):
        self.name = name
        self.tol = float(tol)
        self.maxiter = int(maxiter)
        self.method = method
        self.amg_threshold = int(amg_threshold)
        self.reuse_factor = float(reuse_factor)
        self._ml = None
        self._ml_size = -1
        self._ml_iterations = 0
        self._stale = False
        self.builds = 0
        #: wall seconds spent building AMG hierarchies (for the benchmarks)
        self.setup_seconds = 0.0

    def reset(self) -> None:
        """Forget the AMG hierarchy (rebuilt at the next AMG solve)."""
        self._ml = None
        self._ml_size = -1

    def uses_amg(self, n: int) -> bool:
        return self.method == "amg" or (self.method == "auto" and n >= self.amg_threshold)

    def solve(self, indptr, indices, data, b, x) -> SolveStats:
        """Solve ``A x = b`` in place of ``x`` (its content is the warm start)."""
        n = len(b)
        if n == 0:
            return SolveStats(0, 0.0, "none")
        if not self.uses_amg(n):
            it, res = cg_jacobi(indptr, indices, data, b, x, self.tol, self.maxiter)
            stats = SolveStats(int(it), float(res), "cg")
        else:
            stats = self._solve_amg(indptr, indices, data, b, x)
        if not np.isfinite(stats.residual) or stats.residual > max(1e3 * self.tol, 1e-3):
            raise SimulationError(f"{self.name} solve did not converge: relative residual "
                                  f"{stats.residual:.3g} after {stats.iterations} iterations "
                                  f"({stats.method}); reduce the time step")
        return stats

    def _solve_amg(self, indptr, indices, data, b, x) -> SolveStats:
        # lazy for start-up speed: the AMG kernels (25 numba functions) load only when a solve needs them
        from mps.fluid.amg import Hierarchy, amg_pcg

        n = len(b)
        rebuilt = False
        if self._ml is None or self._ml_size != n or self._stale:
            start = time.perf_counter()
            self._ml = Hierarchy(indptr, indices, data, n)
            self.setup_seconds += time.perf_counter() - start
            self._ml_size = n
            self._stale = False
            self.builds += 1
            rebuilt = True
        it, res = amg_pcg(self._ml.arrays(), indptr, indices, data, b, x, self.tol, self.maxiter)
        if rebuilt:
            self._ml_iterations = it
        elif it > self.reuse_factor * self._ml_iterations + 2:
            self._stale = True  # rebuilt at the next solve
        return SolveStats(int(it), float(res), "amg", rebuilt)
