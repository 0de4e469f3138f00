r"""MPS particle-interaction operators as numba kernels over CSR neighbour lists.

All kernels take positions ``x`` of shape (N, d), the CSR list ``(indptr, indices)`` (a superset of the
pairs within the radius, e.g. a Verlet list with a skin: the true distance is tested here), the radius
of influence ``re`` and the periodic description ``per`` (bool, 3) / ``box`` (lengths, 3). Operators
(Koshizuka & Oka 1996; Koshizuka, Shibata & Murotani 2014):

.. math::

    n_i = \sum_{j} w_{ij}, \qquad
    \langle \nabla \phi \rangle_i = \frac{d}{n^0} \sum_j \frac{\phi_j - \hat\phi_i}{|r_{ij}|^2} r_{ij} w_{ij},
    \qquad
    \langle \nabla\cdot u \rangle_i = \frac{d}{n^0} \sum_j \frac{(u_j - u_i)\cdot r_{ij}}{|r_{ij}|^2} w_{ij},
    \qquad
    \langle \nabla^2 \phi \rangle_i = \frac{2d}{\lambda n^0} \sum_j (\phi_j - \phi_i) w_{ij}

with :math:`\hat\phi_i` the minimum of :math:`\phi` over the neighbourhood (stabilised pressure
gradient). The velocity gradient uses the corrective matrix (Randles & Libersky 1996; Khayyer & Gotoh
2011), exact for linear fields:

.. math::

    (\nabla u)_i = \Big[\sum_j w_{ij} \frac{(u_j - u_i) r_{ij}^T}{|r_{ij}|^2}\Big]
                   \Big[\sum_j w_{ij} \frac{r_{ij} r_{ij}^T}{|r_{ij}|^2}\Big]^{-1}

Wall and dummy neighbours enter the velocity gradient with ghost velocities (:func:`ghost_velocity`).
Loops over particles are parallel (``prange``) and write only their own row: results do not depend on
the number of threads.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from mps.fluid.particles import DUMMY, FLUID
from mps.fluid.weights import weight


@njit(cache=True, inline="always")
def _axis(d, per, length):
    if per:
        return d - length * np.floor(d / length + 0.5)
    return d


@njit(cache=True, inline="always")
def pair(x, i, j, per, box):
    """``(r0, r1, r2, |r|^2)`` of :math:`r = x_j - x_i` (minimum image; ``r2 = 0`` in 2-D)."""
    r0 = _axis(x[j, 0] - x[i, 0], per[0], box[0])
    r1 = _axis(x[j, 1] - x[i, 1], per[1], box[1])
    r2 = 0.0
    if x.shape[1] == 3:
        r2 = _axis(x[j, 2] - x[i, 2], per[2], box[2])
    return r0, r1, r2, r0 * r0 + r1 * r1 + r2 * r2


@njit(cache=True, parallel=True)
def number_density(x, indptr, indices, re, per, box, nrows, n_out, count_out):
    """Number density :math:`n_i` and neighbour count within ``re`` for rows ``[0, nrows)``."""
    re2 = re * re
    for i in prange(nrows):
        total = 0.0
        count = 0
        for s in range(indptr[i], indptr[i + 1]):
            r0, r1, r2, rr = pair(x, i, indices[s], per, box)
            if rr < re2:
                total += weight(np.sqrt(rr), re)
                count += 1
        n_out[i] = total
        count_out[i] = count


@njit(cache=True, parallel=True)
def pressure_gradient(x, p, kind, indptr, indices, re, n0, per, box, nrows, out):
    """Stabilised gradient :math:`\\langle\\nabla p\\rangle_i` (min-pressure form) for rows ``[0, nrows)``.

    Fluid and wall neighbours contribute; dummy particles carry no pressure.
    """
    re2 = re * re
    dim = x.shape[1]
    coef = dim / n0
    for i in prange(nrows):
        pmin = p[i]
        for s in range(indptr[i], indptr[i + 1]):
            j = indices[s]
            if kind[j] == DUMMY or p[j] >= pmin:
                continue
            r0, r1, r2, rr = pair(x, i, j, per, box)
            if rr < re2:
                pmin = p[j]
        g0 = 0.0
        g1 = 0.0
        g2 = 0.0
        for s in range(indptr[i], indptr[i + 1]):
            j = indices[s]
            if kind[j] == DUMMY:
                continue
            r0, r1, r2, rr = pair(x, i, j, per, box)
            if rr < re2:
                f = (p[j] - pmin) * weight(np.sqrt(rr), re) / rr
                g0 += f * r0
                g1 += f * r1
                g2 += f * r2
        out[i, 0] = coef * g0
        out[i, 1] = coef * g1
        if dim == 3:
            out[i, 2] = coef * g2


@njit(cache=True, inline="always")
def _dot_rel(u, i, j, r0, r1, r2):
    d = (u[j, 0] - u[i, 0]) * r0 + (u[j, 1] - u[i, 1]) * r1
    if u.shape[1] == 3:
        d += (u[j, 2] - u[i, 2]) * r2
    return d


@njit(cache=True, parallel=True)
def divergence(x, u, indptr, indices, re, n0, per, box, nrows, out):
    """:math:`\\langle\\nabla\\cdot u\\rangle_i` over all neighbours (walls with their own velocity)."""
    re2 = re * re
    coef = x.shape[1] / n0
    for i in prange(nrows):
        total = 0.0
        for s in range(indptr[i], indptr[i + 1]):
            j = indices[s]
            r0, r1, r2, rr = pair(x, i, j, per, box)
            if rr < re2:
                total += _dot_rel(u, i, j, r0, r1, r2) * weight(np.sqrt(rr), re) / rr
        out[i] = coef * total


@njit(cache=True, parallel=True)
def laplacian(x, phi, kind, indptr, indices, re, factor, per, box, nrows, skip_dummy, out):
    """:math:`\\langle\\nabla^2\\phi\\rangle_i`, ``factor`` = :math:`2d/(\\lambda n^0)`; rows ``[0, nrows)``."""
    re2 = re * re
    for i in prange(nrows):
        total = 0.0
        for s in range(indptr[i], indptr[i + 1]):
            j = indices[s]
            if skip_dummy and kind[j] == DUMMY:
                continue
            r0, r1, r2, rr = pair(x, i, j, per, box)
            if rr < re2:
                total += (phi[j] - phi[i]) * weight(np.sqrt(rr), re)
        out[i] = factor * total


@njit(cache=True, inline="always")
def wall_factors(r0, r1, r2, normal, depth, mu_i, beta_s, slip, d_min):
    """Tangential and normal ghost factors of a fluid particle against one wall particle.

    ``r`` = x_wall - x_fluid. The fluid particle's distance to the wall plane is
    :math:`d_i = -r\\cdot n - d_g` (clamped below by ``d_min``). The ghost velocity extrapolates
    linearly through the fluid value to the wall plane (Morris, Fox & Zhu 1997), with the Navier slip
    length :math:`b = \\mu_i/\\beta_s` for the tangential components on slip walls:

    .. math::

        \\beta_n = \\frac{d_i + d_g}{d_i}, \\qquad
        \\beta_t = \\frac{d_i + d_g}{d_i + b} = \\frac{(d_i + d_g)\\beta_s}{\\beta_s d_i + \\mu_i}

    so that :math:`u_i - u_g = [\\beta_t (I - nn^T) + \\beta_n nn^T](u_i - u_w)`: no slip for
    :math:`\\beta_s \\to \\infty` (:math:`\\beta_t = \\beta_n`), free slip for :math:`\\beta_s = 0`.
    """
    rn = r0 * normal[0] + r1 * normal[1]
    if normal.shape[0] == 3:
        rn += r2 * normal[2]
    di = -rn - depth
    if di < d_min:
        di = d_min
    bn = (di + depth) / di
    if slip:
        bt = (di + depth) * beta_s / (beta_s * di + mu_i)
    else:
        bt = bn
    return bt, bn


@njit(cache=True, inline="always")
def _inverse_into(m, dim, out):
    """Inverse of a 2x2 or 3x3 matrix ``m`` into ``out``; return the determinant."""
    if dim == 2:
        det = m[0, 0] * m[1, 1] - m[0, 1] * m[1, 0]
        if det != 0.0:
            out[0, 0] = m[1, 1] / det
            out[0, 1] = -m[0, 1] / det
            out[1, 0] = -m[1, 0] / det
            out[1, 1] = m[0, 0] / det
        return det
    c00 = m[1, 1] * m[2, 2] - m[1, 2] * m[2, 1]
    c01 = m[1, 2] * m[2, 0] - m[1, 0] * m[2, 2]
    c02 = m[1, 0] * m[2, 1] - m[1, 1] * m[2, 0]
    det = m[0, 0] * c00 + m[0, 1] * c01 + m[0, 2] * c02
    if det != 0.0:
        out[0, 0] = c00 / det
        out[1, 0] = c01 / det
        out[2, 0] = c02 / det
        out[0, 1] = (m[0, 2] * m[2, 1] - m[0, 1] * m[2, 2]) / det
        out[1, 1] = (m[0, 0] * m[2, 2] - m[0, 2] * m[2, 0]) / det
        out[2, 1] = (m[0, 1] * m[2, 0] - m[0, 0] * m[2, 1]) / det
        out[0, 2] = (m[0, 1] * m[1, 2] - m[0, 2] * m[1, 1]) / det
        out[1, 2] = (m[0, 2] * m[1, 0] - m[0, 0] * m[1, 2]) / det
        out[2, 2] = (m[0, 0] * m[1, 1] - m[0, 1] * m[1, 0]) / det
    return det


@njit(cache=True, parallel=True)
def velocity_gradient(x, u, kind, normal, depth, wvel, slipflag, mu, beta_s, slip_on, d_min,
                      indptr, indices, re, n0, per, box, nrows, out):
    """Velocity gradient ``out[i, a, b]`` = du_a/dx_b with the corrective matrix, rows ``[0, nrows)``.

    Wall/dummy neighbours contribute their ghost velocity (:func:`wall_factors`). Where the corrective
    matrix is nearly singular (few neighbours, e.g. a splash) the plain MPS gradient (d/n0) is used.
    """
    re2 = re * re
    dim = x.shape[1]
    for i in prange(nrows):
        r = np.zeros(3)
        du = np.zeros(3)
        m = np.zeros((dim, dim))
        b = np.zeros((dim, dim))
        minv = np.zeros((dim, dim))
        for s in range(indptr[i], indptr[i + 1]):
            j = indices[s]
            r[0], r[1], r[2], rr = pair(x, i, j, per, box)
            if rr >= re2:
                continue
            w = weight(np.sqrt(rr), re) / rr
            if kind[j] == FLUID:
                for a in range(dim):
                    du[a] = u[j, a] - u[i, a]
            else:
                bt, bn = wall_factors(r[0], r[1], r[2], normal[j], depth[j], mu[i], beta_s,
                                      slip_on and slipflag[j] == 1, d_min)
                rel_n = 0.0
                for a in range(dim):
                    rel_n += (u[i, a] - wvel[j, a]) * normal[j, a]
                for a in range(dim):
                    rel = u[i, a] - wvel[j, a]
                    du[a] = -(bt * (rel - rel_n * normal[j, a]) + bn * rel_n * normal[j, a])
            for a in range(dim):
                for c in range(dim):
                    m[a, c] += w * r[a] * r[c]
                    b[a, c] += w * du[a] * r[c]
        scale = n0 / dim
        det = _inverse_into(m, dim, minv)
        if abs(det) > 0.05 * scale ** dim:
            for a in range(dim):
                for c in range(dim):
                    total = 0.0
                    for k in range(dim):
                        total += b[a, k] * minv[k, c]
                    out[i, a, c] = total
        else:
            for a in range(dim):
                for c in range(dim):
                    out[i, a, c] = b[a, c] / scale


@njit(cache=True, parallel=True)
def strain_rate(grad, nrows, out):
    """Shear rate :math:`\\dot\\gamma = \\sqrt{2 D:D}`, :math:`D = (\\nabla u + \\nabla u^T)/2`."""
    dim = grad.shape[1]
    for i in prange(nrows):
        total = 0.0
        for a in range(dim):
            for c in range(dim):
                dac = 0.5 * (grad[i, a, c] + grad[i, c, a])
                total += dac * dac
        out[i] = np.sqrt(2.0 * total)


@njit(cache=True, parallel=True)
def corrected_gradient(x, phi, kind, indptr, indices, re, n0, per, box, nrows, out):
    """Gradient of a scalar with the corrective matrix (exact for linear fields), rows ``[0, nrows)``.

    .. math:: \\langle\\nabla\\phi\\rangle_i = \\Big[\\sum_j w_{ij}\\frac{r_{ij}r_{ij}^T}{|r_{ij}|^2}\\Big]^{-1}
              \\sum_j w_{ij}\\frac{(\\phi_j - \\phi_i) r_{ij}}{|r_{ij}|^2}

    over fluid and wall neighbours (dummy particles carry no pressure). Used for the smooth Stokes
    pressure of the viscous coupling; near-singular matrices fall back to the plain form.
    """
    re2 = re * re
    dim = x.shape[1]
    for i in prange(nrows):
        r = np.zeros(3)
        m = np.zeros((dim, dim))
        b = np.zeros(dim)
        minv = np.zeros((dim, dim))
        for s in range(indptr[i], indptr[i + 1]):
            j = indices[s]
            if kind[j] == DUMMY:
                continue
            r[0], r[1], r[2], rr = pair(x, i, j, per, box)
            if rr >= re2:
                continue
            w = weight(np.sqrt(rr), re) / rr
            for a in range(dim):
                b[a] += w * (phi[j] - phi[i]) * r[a]
                for c in range(dim):
                    m[a, c] += w * r[a] * r[c]
        scale = n0 / dim
        det = _inverse_into(m, dim, minv)
        if abs(det) > 0.05 * scale ** dim:
            for a in range(dim):
                total = 0.0
                for k in range(dim):
                    total += minv[a, k] * b[k]
                out[i, a] = total
        else:
            for a in range(dim):
                out[i, a] = b[a] / scale
