"""The release masses of a flow: every connected release region is its own mass (they flow together)."""

from __future__ import annotations

import numpy as np


def release_masses(terrain, depth, density_kg_per_m3: float) -> list[dict]:
    """Per connected release region (8-connectivity): cells, volume (m³, h dx² / cos θ), mass, centroid."""
    from scipy import ndimage

    from runout.flow.geometry import cell_geometry
    from runout.flow import kernels as K

    geo, wall = cell_geometry(terrain)
    h = np.asarray(depth, float).reshape(terrain.shape)
    labels, n = ndimage.label(h > 0, structure=np.ones((3, 3)))
    x, y = (a.reshape(terrain.shape) for a in terrain.node_xy())
    vol = h / geo[K.G_COS] * terrain.cell_size_m ** 2
    out = []
    for k in range(1, n + 1):
        m = labels == k
        v = float(vol[m].sum())
        out.append({"cells": int(m.sum()), "volume_m3": v, "mass_kg": v * density_kg_per_m3,
                    "centroid_x_m": float((vol[m] * x[m]).sum() / v), "centroid_y_m": float((vol[m] * y[m]).sum() / v)})
    return out
