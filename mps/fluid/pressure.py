r"""Free surface and the pressure Poisson equation (PPE) of the semi-implicit MPS step.

PPE (Koshizuka & Oka 1996, with compressibility :math:`\alpha` and relaxation :math:`\gamma`,
Kondo & Koshizuka 2011):

.. math::

    \frac{1}{\rho}\langle\nabla^2 P\rangle_i - \frac{\alpha}{\Delta t^2} P_i = b_i, \qquad
    b_i^{\mathrm{baseline}} = -\frac{\gamma}{\Delta t^2}\frac{n^*_i - n^0}{n^0}

The improved sources that were tried (mixed, Tanaka & Masunaga 2010; higher order, Khayyer & Gotoh
2009) were not kept: on the hydrostatic test they raised the pressure noise or diverged (docs/mps.md).

Surface particles (Dirichlet :math:`P = 0`) keep an identity row with no off-diagonal entries and their
columns are dropped from the other rows, so the matrix :math:`A = -(\text{operator})` is symmetric
positive definite and keeps the size of the unknown set (fluid + wall) from step to step, which lets a
solver reuse its AMG hierarchy.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from mps.fluid.operators import pair
from mps.fluid.particles import DUMMY
from mps.fluid.weights import weight


@njit(cache=True, parallel=True)
def free_surface(n, count, n0, count0, beta, beta_count, nrows, out):
    """Surface flag: :math:`n_i < \\beta n^0` and neighbour count :math:`N_i < \\beta_N N^0`.

    The number-density test alone flags interior particles whose density dips in the noise; the
    neighbour count (Tanaka & Masunaga 2010) is an integer and confirms the particle really lacks
    neighbours on one side.
    """
    for i in prange(nrows):
        out[i] = n[i] < beta * n0 and count[i] < beta_count * count0


@njit(cache=True, parallel=True)
def _ppe_counts(x, kind, surface, indptr, indices, re, per, box, nunk, counts):
    # no ``continue`` at the top of the prange body: numba's parallel loop then ran 1.5x instead of 1.8x
    # faster on 2 threads
    re2 = re * re
    for i in prange(nunk):
        c = 1
        if not surface[i]:
            for s in range(indptr[i], indptr[i + 1]):
                j = indices[s]
                if j < nunk and not surface[j]:
                    r0, r1, r2, rr = pair(x, i, j, per, box)
                    if rr < re2:
                        c += 1
        counts[i] = c


@njit(cache=True, parallel=True)
def _ppe_fill(x, kind, surface, indptr, indices, re, coef, diag_extra, surface_diag, per, box, nunk,
              rowptr, cols, vals):
    re2 = re * re
    for i in prange(nunk):
        k = rowptr[i]
        diag = surface_diag
        if not surface[i]:
            k += 1
            diag = diag_extra
            for s in range(indptr[i], indptr[i + 1]):
                j = indices[s]
                if kind[j] != DUMMY:
                    r0, r1, r2, rr = pair(x, i, j, per, box)
                    if rr < re2:
                        a = coef * weight(np.sqrt(rr), re)
                        diag += a
                        if j < nunk and not surface[j]:
                            cols[k] = j
                            vals[k] = -a
                            k += 1
        cols[rowptr[i]] = i
        vals[rowptr[i]] = diag


def assemble_ppe(x, kind, surface, indptr, indices, re, coef, diag_extra, per, box, nunk, workspace=None):
    """CSR arrays of the SPD pressure matrix.

    Parameters
    ----------
    coef : float
        :math:`2d/(\\lambda n^0 \\rho)` so that :math:`a_{ij} = \\mathrm{coef}\\, w_{ij}`.
    diag_extra : float
        :math:`\\alpha/\\Delta t^2`.
    nunk : int
        Number of unknowns (fluid + wall particles, which come first).
    workspace : dict, optional
        Arrays kept between calls (the caller's): the matrix is written into them where they are large
        enough, so a step does not allocate (and fault in) fresh megabytes; the returned arrays are then
        views of them, valid until the next call.

    Returns
    -------
    rowptr, cols, vals : ndarrays
    """
    ws = {} if workspace is None else workspace
    counts = _buffer(ws, "counts", nunk, np.int64)
    _ppe_counts(x, kind, surface, indptr, indices, re, per, box, nunk, counts)
    rowptr = _buffer(ws, "rowptr", nunk + 1, np.int64)
    rowptr[0] = 0
    np.cumsum(counts, out=rowptr[1:])
    cols = _buffer(ws, "cols", rowptr[-1], np.int64)
    vals = _buffer(ws, "vals", rowptr[-1], np.float64)
    # typical diagonal keeps the identity rows of the surface on the scale of the rest
    surface_diag = max(diag_extra, coef)
    _ppe_fill(x, kind, surface, indptr, indices, re, coef, diag_extra, surface_diag, per, box, nunk,
              rowptr, cols, vals)
    return rowptr, cols, vals


def _buffer(workspace: dict, name: str, size: int, dtype) -> np.ndarray:
    """The first ``size`` entries of ``workspace[name]``, reallocated 25 % larger when too small."""
    size = int(size)
    array = workspace.get(name)
    if array is None or len(array) < size:
        array = np.empty(size + size // 4 + 16, dtype=dtype)
        workspace[name] = array
    return array[:size]


@njit(cache=True, parallel=True)
def baseline_rhs(n, n0, gamma, dt, surface, nunk, out):
    """Right-hand side :math:`-b_i = \\frac{\\gamma}{\\Delta t^2}\\frac{n^*_i - n^0}{n^0}` (0 at the surface)."""
    c = gamma / (dt * dt * n0)
    for i in prange(nunk):
        out[i] = 0.0 if surface[i] else c * (n[i] - n0)


@njit(cache=True, parallel=True)
def clamp_pressure(p, surface, nunk):
    """:math:`P \\leftarrow \\max(P, 0)`; surface particles get 0."""
    for i in prange(nunk):
        if surface[i] or p[i] < 0.0:
            p[i] = 0.0


@njit(cache=True, parallel=True)
def _viscous_pressure_fluid(mu, div, surface, omega, nfluid, p_visc):
    for i in prange(nfluid):
        if surface[i]:
            p_visc[i] = 0.0
            continue
        value = p_visc[i] - omega * mu[i] * div[i]
        p_visc[i] = value if value > 0.0 else 0.0


@njit(cache=True, parallel=True)
def _viscous_pressure_walls(x, kind, surface, indptr, indices, re, gvec, rho, per, box, nfluid, nunk, p_visc):
    re2 = re * re
    dim = x.shape[1]
    for i in prange(nfluid, nunk):
        if surface[i]:
            p_visc[i] = 0.0
            continue
        total = 0.0
        wsum = 0.0
        for s in range(indptr[i], indptr[i + 1]):
            j = indices[s]
            if j >= nfluid:
                continue
            r0, r1, r2, rr = pair(x, i, j, per, box)
            if rr < re2:
                w = weight(np.sqrt(rr), re)
                # r = x_j - x_i: the wall lies -r from the fluid particle
                gr = -(gvec[0] * r0 + gvec[1] * r1)
                if dim == 3:
                    gr -= gvec[2] * r2
                total += w * (p_visc[j] + rho * gr)
                wsum += w
        value = total / wsum if wsum > 0.0 else 0.0
        p_visc[i] = value if value > 0.0 else 0.0


def viscous_pressure_update(x, kind, mu, div, surface, indptr, indices, re, omega, gvec, rho, per, box,
                            nfluid, nunk, p_visc):
    """Uzawa step of the Stokes pressure carried into the viscous predictor.

    Fluid (Uzawa with the viscous Schur complement :math:`S^{-1}\\approx\\mu`, Cahouet & Chabard 1988):

    .. math:: P_{v,i} \\leftarrow \\max(0,\\; P_{v,i} - \\omega\\,\\mu_i\\,(\\nabla\\cdot u^*)_i)

    with the divergence from the corrected velocity gradient (exact for linear fields in any particle
    arrangement, so rows of particles sliding past each other add no noise). Wall particles take the
    hydrostatic extrapolation of their fluid neighbours (Adami, Hu & Adams 2012):
    :math:`P_w = \\sum_f w_{wf}[P_f + \\rho\\, g\\cdot(x_w - x_f)] / \\sum_f w_{wf}`. Surface particles get 0.
    """
    _viscous_pressure_fluid(mu, div, surface, omega, nfluid, p_visc)
    _viscous_pressure_walls(x, kind, surface, indptr, indices, re, gvec, rho, per, box, nfluid, nunk, p_visc)
