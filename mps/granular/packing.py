"""Initial particle arrangements: random dense blocks and draped lattices.

:func:`random_block` fills a box with randomly placed grains at a target solid fraction and pushes
overlapping grains apart (Jacobi overlap removal, each grain moved by half of every overlap, clamped
to the box) until no overlap exceeds a small fraction of a diameter. The result is a disordered,
nearly touching packing that settles under gravity in a few contact times — a stand-in for the
settled snow of the paper, whose particle generation is not described.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from mps.core.neighbors import NeighborList


def sample_radii(rng: np.random.Generator, n: int, diameter: float, spread: float) -> np.ndarray:
    """Radii uniform in ``diameter/2 * (1 +- spread)``."""
    if spread == 0.0:
        return np.full(n, 0.5 * diameter)
    return 0.5 * diameter * rng.uniform(1.0 - spread, 1.0 + spread, n)


@njit(cache=True, parallel=True)
def _push_apart(x, rad, indptr, indices, lo, hi, out):
    """Displacement removing half of every overlap of each grain, and the largest overlap."""
    n, dim = x.shape
    worst = np.zeros(n)
    for i in prange(n):
        for a in range(dim):
            out[i, a] = 0.0
        for s in range(indptr[i], indptr[i + 1]):
            j = indices[s]
            d2 = 0.0
            for a in range(dim):
                d2 += (x[j, a] - x[i, a]) ** 2
            rsum = rad[i] + rad[j]
            if d2 < rsum * rsum:
                d = math.sqrt(d2)
                overlap = rsum - d
                if overlap > worst[i]:
                    worst[i] = overlap
                if d > 0.0:
                    for a in range(dim):
                        out[i, a] -= 0.5 * overlap * (x[j, a] - x[i, a]) / d
                else:
                    out[i, 0] += 0.5 * overlap * (1.0 if i < j else -1.0)
    big = 0.0
    for i in range(n):
        if worst[i] > big:
            big = worst[i]
    for i in prange(n):
        for a in range(dim):
            y = x[i, a] + out[i, a]
            y = max(lo[a] + rad[i], min(hi[a] - rad[i], y))
            x[i, a] = y
    return big


def random_block(rng: np.random.Generator, lo, hi, diameter: float, spread: float, packing_fraction: float,
                 *, tolerance: float = 2e-3, max_iterations: int = 3000) -> tuple[np.ndarray, np.ndarray]:
    """Random grains filling the box ``[lo, hi]`` (2 or 3 axes) at a target solid fraction.

    Parameters
    ----------
    rng : numpy Generator
    lo, hi : sequence of float
        Box corners (m).
    diameter, spread : float
        Mean diameter (m) and relative half-width of its uniform distribution.
    packing_fraction : float
        Target solid area (2-D) or volume (3-D) fraction.
    tolerance : float
        Stop when no overlap exceeds ``tolerance * diameter``.

    Returns
    -------
    positions : ndarray of shape (N, d)
    radii : ndarray of shape (N,)
    """
    lo = np.asarray(lo, dtype=float)
    hi = np.asarray(hi, dtype=float)
    dim = lo.size
    size = hi - lo
    if np.any(size < diameter * (1 + spread)):
        raise ValueError(f"box {size} is smaller than one grain ({diameter} m)")
    volume = float(np.prod(size))
    if dim == 3:
        grain = math.pi / 6.0 * diameter ** 3 * (1.0 + spread ** 2)  # E[d^3] of the uniform law
    else:
        grain = math.pi / 4.0 * diameter ** 2 * (1.0 + spread ** 2 / 3.0)
    n = max(1, int(round(packing_fraction * volume / grain)))
    radii = sample_radii(rng, n, diameter, spread)
    # start from a jittered lattice of n sites: even coverage, then random
    spacing = (volume / n) ** (1.0 / dim)
    counts = np.maximum(1, np.round(size / spacing).astype(int))
    while np.prod(counts) < n:
        counts[np.argmax(size / counts)] += 1
    cells = np.stack(np.meshgrid(*[np.arange(c) for c in counts], indexing="ij"), -1).reshape(-1, dim)
    pick = np.sort(rng.choice(len(cells), size=n, replace=False))
    step = size / counts
    x = lo + (cells[pick] + 0.5 + rng.uniform(-0.3, 0.3, (n, dim))) * step
    x = np.clip(x, lo + radii[:, None], hi - radii[:, None])
    x = np.ascontiguousarray(x)
    neighbors = NeighborList(2.0 * radii.max(), 0.3 * diameter)
    out = np.zeros_like(x)
    for _ in range(max_iterations):
        neighbors.update(x)
        worst = _push_apart(x, radii, neighbors.indptr, neighbors.indices, lo, hi, out)
        if worst <= tolerance * diameter:
            break
    return x, radii


def draped_lattice(rng: np.random.Generator, xy_lo, xy_hi, thickness: float, diameter: float, spread: float,
                   surface) -> tuple[np.ndarray, np.ndarray]:
    """A simple cubic lattice of grains lying on a terrain: columns at ``(x, y)``, bottom at ``z(x, y)``.

    Lattice spacing is the largest diameter, so no two grains overlap whatever the slope (neighbours in
    adjacent columns are at least one spacing apart horizontally).

    Parameters
    ----------
    surface : evaluator with ``evaluate(x, y)`` (``dem_terrains`` protocol)
    """
    spacing = diameter * (1.0 + spread) * 1.001
    xs = np.arange(xy_lo[0] + 0.5 * spacing, xy_hi[0] - 0.5 * spacing + 1e-12, spacing)
    ys = np.arange(xy_lo[1] + 0.5 * spacing, xy_hi[1] - 0.5 * spacing + 1e-12, spacing)
    layers = max(1, int(math.floor(thickness / spacing)))
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    sample = surface.evaluate(gx.ravel(), gy.ravel())
    if np.any(sample.status != 0):
        raise ValueError("the release lies partly outside the terrain or on nodata")
    slope = np.sqrt(sample.zx ** 2 + sample.zy ** 2)
    base = sample.z + 0.5 * spacing * np.sqrt(1.0 + slope ** 2)
    pts = []
    for k in range(layers):
        pts.append(np.column_stack([gx.ravel(), gy.ravel(), base + k * spacing]))
    x = np.concatenate(pts)
    radii = sample_radii(rng, len(x), diameter, spread)
    return x, radii
