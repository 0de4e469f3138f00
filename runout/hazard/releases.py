r"""Release regions of a hazard scene: one point mass per region, and the speed of the snow leaving it.

**One point per region.** The released nodes (``snow__release_depth`` > 0) fall into connected regions
(8-connected on the node raster: two polygons that touch are one region, two apart are two). Each region
starts its own point at its volume-weighted centroid with its own mass, the release mass times its share
of the volume ``h dx² / cos θ`` (as :func:`dem_terrains.release.release_summary` weighs the nodes). A
member of the hazard ensemble is the set of its regions' points, run with the same parameters; its
footprint is the union of theirs (the largest speed where they overlap). One point at the combined
centroid of two separate releases would start in neither (avaHelixChannel).

**Speed of the release cells.** A point mass leaves its release nodes behind at t = 0; a flow's release
cells exceed the pressure threshold because the snow on them moves off (AvaFrame's ppr starts at the top
of the release). The peak speed at a release node is that of the snow passing over it: the slab above it
sliding down the mean slope of the region from rest at its upper edge. With Coulomb friction μ (the
member's) the energy line of physics.md §2.4 in the horizontal projection gives

.. math::
    V_n^2 = 2 g\, d_n \, (\tan\theta_r - \mu), \qquad d_n = (\mathbf{p}_n - \mathbf{p}_{top}) \cdot
    \mathbf{e}_r + \Delta x

with e_r the mean fall line of the region, tan θ_r its mean slope along it, p_top the highest point of
the region along e_r and Δx one cell (the snow has crossed the node when it leaves it). Drag is left out
(it is small at these speeds: an upper bound); the speed is capped by the member's own maximum speed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

G = 9.81


@dataclass(frozen=True)
class ReleaseRegion:
    """A connected release region.

    Attributes
    ----------
    nodes : ndarray of int
        Its nodes.
    x_m, y_m : float
        Volume-weighted centroid (where its point starts).
    mass_fraction : float
        Its share of the release volume.
    fall_x, fall_y : float
        Mean downslope direction (unit, horizontal).
    tan_slope : float
        Mean slope along it, -grad z . e (-).
    distance_m : ndarray
        d_n of every node: distance from the region's top along the fall line plus one cell (m).
    """

    nodes: np.ndarray
    x_m: float
    y_m: float
    mass_fraction: float
    fall_x: float
    fall_y: float
    tan_slope: float
    distance_m: np.ndarray


def release_regions(terrain, depth) -> list[ReleaseRegion]:
    """The connected regions of the nodes with ``depth > 0`` (largest volume first)."""
    from scipy import ndimage

    h = np.nan_to_num(np.asarray(depth, dtype=float)).reshape(-1)
    released = (h > 0) & ~np.asarray(terrain.nodata_mask).reshape(-1)
    if not released.any():
        return []
    labels, count = ndimage.label(released.reshape(terrain.shape), structure=np.ones((3, 3), dtype=int))
    labels = labels.reshape(-1)
    x, y = terrain.node_xy()
    nodes_all = np.flatnonzero(released)
    sample = terrain.surface.evaluate(x[nodes_all], y[nodes_all])
    zx = np.nan_to_num(np.asarray(sample.zx, dtype=float))
    zy = np.nan_to_num(np.asarray(sample.zy, dtype=float))
    weight_all = h[nodes_all] * np.sqrt(1.0 + zx * zx + zy * zy)      # h / cos(theta)
    total = float(weight_all.sum())
    dx = terrain.cell_size_m
    regions = []
    lab = labels[nodes_all]
    for k in range(1, count + 1):
        sel = lab == k
        nodes, w = nodes_all[sel], weight_all[sel]
        gx, gy = float(zx[sel].mean()), float(zy[sel].mean())
        norm = math.hypot(gx, gy)
        ex, ey = (-gx / norm, -gy / norm) if norm > 0 else (1.0, 0.0)
        along = x[nodes] * ex + y[nodes] * ey
        regions.append(ReleaseRegion(
            nodes=nodes.astype(np.int64), x_m=float(np.dot(w, x[nodes]) / w.sum()),
            y_m=float(np.dot(w, y[nodes]) / w.sum()), mass_fraction=float(w.sum() / total),
            fall_x=ex, fall_y=ey, tan_slope=norm, distance_m=along - along.min() + dx))
    regions.sort(key=lambda r: -r.mass_fraction)
    return regions
