"""Cell-list neighbour search producing compressed sparse row (CSR) neighbour lists.

Shared by the MPS and granular solvers. Particles are binned into cells at least ``radius`` wide; the
neighbours of particle i are the particles j != i with |x_j - x_i| < radius (minimum image along
periodic axes), listed in ``indices[indptr[i]:indptr[i+1]]`` in increasing cell order and, within a
cell, increasing particle index. The order depends only on the positions, never on the number of
threads, so results are deterministic.

A :class:`NeighborList` with a *skin* lists pairs within ``radius + skin`` and is rebuilt only when some
particle has moved more than ``skin / 2`` since the last build (Verlet list); callers then test the real
distance inside their kernels.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

_MAX_CELLS_PER_PARTICLE = 8


@njit(cache=True)
def minimum_image(d, length, periodic):
    """Wrap a coordinate difference ``d`` into [-L/2, L/2) along a periodic axis.

    .. math:: d \\leftarrow d - L\\,\\mathrm{round}(d/L)
    """
    if periodic:
        return d - length * np.floor(d / length + 0.5)
    return d


@njit(cache=True)
def _bin(positions, origin, width, ncell, periodic, box):
    n, dim = positions.shape
    cell = np.empty(n, dtype=np.int64)
    for i in range(n):
        c = 0
        stride = 1
        for a in range(dim):
            x = positions[i, a] - origin[a]
            if periodic[a]:
                x = x - box[a] * np.floor(x / box[a])
            k = int(x / width[a])
            if k < 0:
                k = 0
            if k >= ncell[a]:
                k = ncell[a] - 1
            c += k * stride
            stride *= ncell[a]
        cell[i] = c
    total = 1
    for a in range(dim):
        total *= ncell[a]
    start = np.zeros(total + 1, dtype=np.int64)
    for i in range(n):
        start[cell[i] + 1] += 1
    for c in range(total):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    order = np.empty(n, dtype=np.int64)
    for i in range(n):  # stable counting sort: index order inside each cell
        order[fill[cell[i]]] = i
        fill[cell[i]] += 1
    return cell, start, order


@njit(cache=True)
def _axis_range(k, ncell, periodic):
    """First offset and count of neighbouring cells along one axis (no duplicates when wrapped)."""
    if periodic and ncell < 3:
        return -k, ncell
    lo = -1
    hi = 1
    if not periodic:
        if k == 0:
            lo = 0
        if k == ncell - 1:
            hi = 0
    return lo, hi - lo + 1


@njit(cache=True)
def _visit(i, positions, radius2, cell, start, order, ncell, periodic, box, out, write, offset, binned, half):
    """Count (and write) the neighbours of i (only j > i when ``half``); ``binned[s]`` is the position of
    ``order[s]`` (cell order, so the candidates of a cell are read from contiguous memory)."""
    dim = positions.shape[1]
    c = cell[i]
    k0 = c % ncell[0]
    k1 = (c // ncell[0]) % ncell[1] if dim > 1 else 0
    k2 = c // (ncell[0] * ncell[1]) if dim > 2 else 0
    lo0, n0 = _axis_range(k0, ncell[0], periodic[0])
    lo1, n1 = _axis_range(k1, ncell[1], periodic[1]) if dim > 1 else (0, 1)
    lo2, n2 = _axis_range(k2, ncell[2], periodic[2]) if dim > 2 else (0, 1)
    count = 0
    for o2 in range(n2):
        c2 = (k2 + lo2 + o2) % ncell[2] if dim > 2 else 0
        for o1 in range(n1):
            c1 = (k1 + lo1 + o1) % ncell[1] if dim > 1 else 0
            for o0 in range(n0):
                c0 = (k0 + lo0 + o0) % ncell[0]
                cc = c0 + ncell[0] * (c1 + ncell[1] * c2)
                for s in range(start[cc], start[cc + 1]):
                    j = order[s]
                    if j == i or (half and j < i):
                        continue
                    r2 = 0.0
                    for a in range(dim):
                        d = minimum_image(binned[s, a] - positions[i, a], box[a], periodic[a])
                        r2 += d * d
                    if r2 < radius2:
                        if write:
                            out[offset + count] = j
                        count += 1
    return count


@njit(parallel=True, cache=True)
def _csr(positions, radius, cell, start, order, ncell, periodic, box, half=False):
    n = positions.shape[0]
    radius2 = radius * radius
    counts = np.zeros(n, dtype=np.int64)
    dummy = np.empty(0, dtype=np.int64)
    binned = np.empty_like(positions)
    for s in prange(n):
        for a in range(positions.shape[1]):
            binned[s, a] = positions[order[s], a]
    for i in prange(n):
        counts[i] = _visit(i, positions, radius2, cell, start, order, ncell, periodic, box, dummy, False, 0, binned,
                           half)
    indptr = np.zeros(n + 1, dtype=np.int64)
    for i in range(n):
        indptr[i + 1] = indptr[i] + counts[i]
    indices = np.empty(indptr[n], dtype=np.int64)
    for i in prange(n):
        _visit(i, positions, radius2, cell, start, order, ncell, periodic, box, indices, True, indptr[i], binned, half)
    return indptr, indices


@njit(cache=True, inline="always")
def _open_runs(c, ncell, dim):
    """Cell coordinates of cell ``c`` and the offset ranges of its neighbour cells (no periodic axis)."""
    k0 = c % ncell[0]
    k1 = (c // ncell[0]) % ncell[1] if dim > 1 else 0
    k2 = c // (ncell[0] * ncell[1]) if dim > 2 else 0
    lo0 = -1 if k0 > 0 else 0
    hi0 = 1 if k0 < ncell[0] - 1 else 0
    lo1 = -1 if k1 > 0 else 0
    hi1 = 1 if k1 < ncell[1] - 1 else 0
    lo2 = 0
    hi2 = 0
    if dim > 2:
        lo2 = -1 if k2 > 0 else 0
        hi2 = 1 if k2 < ncell[2] - 1 else 0
    return k0, k1, k2, lo0, hi0, lo1, hi1, lo2, hi2


@njit(cache=True, inline="always")
def _candidate(s, i, px, py, pz, radius2, order, bx, by, bz, half, dim):
    """Particle index of candidate slot ``s`` (cell order) and whether it is a neighbour of i
    (within the radius; j > i only for a half list), without a branch on the distance."""
    dx = bx[s] - px
    dy = by[s] - py
    r2 = dx * dx + dy * dy
    if dim > 2:
        dz = bz[s] - pz
        r2 += dz * dz
    j = order[s]
    keep = j > i if half else j != i
    return j, (r2 < radius2) & keep


@njit(cache=True, error_model="numpy")
def _count_open(i, px, py, pz, radius2, cell, start, order, ncell, bx, by, bz, half, dim):
    """Neighbours of i without periodic axes (only j > i when ``half``): the cells of one row along x
    are consecutive in cell order, so each (z, y) offset is one contiguous run of candidates, read
    from coordinate arrays in cell order (branch-free, vectorisable)."""
    k0, k1, k2, lo0, hi0, lo1, hi1, lo2, hi2 = _open_runs(cell[i], ncell, dim)
    count = 0
    for o2 in range(lo2, hi2 + 1):
        for o1 in range(lo1, hi1 + 1):
            base = k0 + ncell[0] * ((k1 + o1) + ncell[1] * (k2 + o2))
            for s in range(start[base + lo0], start[base + hi0 + 1]):
                _, hit = _candidate(s, i, px, py, pz, radius2, order, bx, by, bz, half, dim)
                count += hit
    return count


@njit(cache=True, error_model="numpy")
def _fill_open(i, px, py, pz, radius2, cell, start, order, ncell, bx, by, bz, half, dim, out, offset, total):
    """Write the ``total`` neighbours :func:`_count_open` counts, in the same order (every candidate is
    written at the next free place and kept by advancing it, so there is no unpredictable branch)."""
    k0, k1, k2, lo0, hi0, lo1, hi1, lo2, hi2 = _open_runs(cell[i], ncell, dim)
    count = 0
    for o2 in range(lo2, hi2 + 1):
        for o1 in range(lo1, hi1 + 1):
            base = k0 + ncell[0] * ((k1 + o1) + ncell[1] * (k2 + o2))
            for s in range(start[base + lo0], start[base + hi0 + 1]):
                if count == total:
                    return count
                j, hit = _candidate(s, i, px, py, pz, radius2, order, bx, by, bz, half, dim)
                out[offset + count] = j
                count += hit
    return count


@njit(parallel=True, cache=True)
def _csr_open(positions, radius, cell, start, order, ncell, half):
    """:func:`_csr` without periodic axes: the same lists in the same order, about three times faster."""
    n, dim = positions.shape
    radius2 = radius * radius
    bx = np.empty(n)
    by = np.empty(n)
    bz = np.zeros(n)
    for s in prange(n):
        bx[s] = positions[order[s], 0]
        by[s] = positions[order[s], 1]
        if dim > 2:
            bz[s] = positions[order[s], 2]
    counts = np.zeros(n, dtype=np.int64)
    for i in prange(n):
        pz = positions[i, 2] if dim > 2 else 0.0
        counts[i] = _count_open(i, positions[i, 0], positions[i, 1], pz, radius2, cell, start, order, ncell,
                                bx, by, bz, half, dim)
    indptr = np.zeros(n + 1, dtype=np.int64)
    for i in range(n):
        indptr[i + 1] = indptr[i] + counts[i]
    indices = np.empty(indptr[n], dtype=np.int64)
    for i in prange(n):
        pz = positions[i, 2] if dim > 2 else 0.0
        _fill_open(i, positions[i, 0], positions[i, 1], pz, radius2, cell, start, order, ncell, bx, by, bz, half,
                   dim, indices, indptr[i], counts[i])
    return indptr, indices


def _grid(positions: np.ndarray, radius: float, periodic: np.ndarray, box_lo: np.ndarray,
          box: np.ndarray):
    n, dim = positions.shape
    origin = np.empty(3)
    width = np.full(3, 1.0)
    ncell = np.ones(3, dtype=np.int64)
    for a in range(dim):
        if periodic[a]:
            origin[a] = box_lo[a]
            ncell[a] = max(1, int(np.floor(box[a] / radius)))
            width[a] = box[a] / ncell[a]
        else:
            lo = positions[:, a].min() if n else 0.0
            hi = positions[:, a].max() if n else 0.0
            origin[a] = lo
            ncell[a] = max(1, int(np.floor((hi - lo) / radius)) + 1)
            width[a] = radius
    while np.prod(ncell[:dim]) > _MAX_CELLS_PER_PARTICLE * max(n, 1) + 27:
        # sparse clouds (splashes): coarser cells keep memory bounded; the result is unchanged
        for a in range(dim):
            if not periodic[a] and ncell[a] > 1:
                width[a] *= 2.0
                ncell[a] = max(1, int(np.floor((positions[:, a].max() - origin[a]) / width[a])) + 1)
        if all(periodic[a] or ncell[a] == 1 for a in range(dim)):
            break
    return origin, width, ncell


def neighbor_csr(positions: np.ndarray, radius: float, *, periodic=None, box_lo=None, box=None,
                 half: bool = False):
    """Neighbours within ``radius`` of every particle as CSR arrays.

    Parameters
    ----------
    positions : ndarray of shape (N, d), d = 2 or 3
    radius : float
        Search radius (strict: pairs with distance < radius).
    periodic : sequence of bool of length d, optional
        Periodic axes; needs ``box_lo`` and ``box`` (lower corner and lengths of the periodic box).
    half : bool
        List only neighbours j > i (each pair once, in the row of its lower index); the rows are the
        full rows with the entries j < i removed, in the same order.

    Returns
    -------
    indptr : ndarray of shape (N + 1,), int64
    indices : ndarray of shape (nnz,), int64
    """
    positions = np.ascontiguousarray(positions, dtype=np.float64)
    if positions.ndim != 2 or positions.shape[1] not in (2, 3):
        raise ValueError(f"positions must have shape (N, 2) or (N, 3), got {positions.shape}")
    if not radius > 0:
        raise ValueError(f"radius must be > 0, got {radius}")
    dim = positions.shape[1]
    per = np.zeros(3, dtype=np.bool_)
    lo = np.zeros(3)
    length = np.ones(3)
    if periodic is not None:
        per[:dim] = np.asarray(periodic, dtype=bool)
        if per.any():
            if box_lo is None or box is None:
                raise ValueError("periodic axes need box_lo and box")
            lo[:dim] = box_lo
            length[:dim] = box
            if np.any(length[:dim][per[:dim]] <= 0):
                raise ValueError("periodic box lengths must be > 0")
    origin, width, ncell = _grid(positions, radius, per, lo, length)
    cell, start, order = _bin(positions, origin[:dim].copy(), width[:dim].copy(), ncell, per, length)
    if not per.any():
        return _csr_open(positions, float(radius), cell, start, order, ncell, bool(half))
    return _csr(positions, float(radius), cell, start, order, ncell, per, length, bool(half))


class NeighborList:
    """Verlet neighbour list with a skin, rebuilt only when particles have moved far enough.

    Parameters
    ----------
    radius : float
        Interaction radius.
    skin : float
        Extra search distance; the list stays valid while no particle has moved more than skin/2.
    periodic, box_lo, box, half :
        As in :func:`neighbor_csr`.

    Attributes
    ----------
    builds : int
        Number of rebuilds so far (reported by the solvers).
    """

    def __init__(self, radius: float, skin: float = 0.0, *, periodic=None, box_lo=None, box=None,
                 half: bool = False):
        self.radius = float(radius)
        self.skin = float(skin)
        self.half = bool(half)
        self.periodic, self.box_lo, self.box = periodic, box_lo, box
        self.indptr = self.indices = None
        self._reference = None
        self.builds = 0

    def update(self, positions: np.ndarray, force: bool = False, moved2: float | None = None) -> bool:
        """Rebuild if needed; return True when a rebuild happened.

        ``moved2``, when given, is the largest squared displacement from :attr:`reference`, already
        computed by the caller (e.g. inside its integration kernel); it replaces the check here.
        """
        if not force and self._reference is not None and self._reference.shape == positions.shape:
            moved = _max_displacement2(self._reference, positions) if moved2 is None else moved2
            if moved < (0.5 * self.skin) ** 2:
                return False
        self.indptr, self.indices = neighbor_csr(positions, self.radius + self.skin, periodic=self.periodic,
                                                 box_lo=self.box_lo, box=self.box, half=self.half)
        self._reference = positions.copy()
        self.builds += 1
        return True

    @property
    def reference(self):
        """Positions at the last build (None before the first); :meth:`update` compares with them."""
        return self._reference

    def get_state(self) -> dict:
        """The list and its reference positions as arrays (for checkpoints; see :meth:`set_state`)."""
        if self._reference is None:
            return {"builds": np.array(self.builds)}
        return {"indptr": self.indptr, "indices": self.indices, "reference": self._reference,
                "builds": np.array(self.builds)}

    def set_state(self, state: dict) -> None:
        """Restore :meth:`get_state`: the next :meth:`update` decides exactly as the saved list would."""
        self.builds = int(np.asarray(state["builds"]))
        if "reference" in state:
            self.indptr = np.array(state["indptr"], dtype=np.int64)
            self.indices = np.array(state["indices"], dtype=np.int64)
            self._reference = np.array(state["reference"], dtype=np.float64)
        else:
            self.indptr = self.indices = self._reference = None


@njit(cache=True)
def _max_displacement2(a, b):
    best = 0.0
    for i in range(a.shape[0]):
        d = 0.0
        for k in range(a.shape[1]):
            d += (a[i, k] - b[i, k]) ** 2
        if d > best:
            best = d
    return best
