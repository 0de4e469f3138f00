"""The thalweg of a release without a given line: the path of steepest descent over the DEM.

The runout along a line (AvaFrame ana3AIMEC definitions) is :func:`runout.analysis.frame.runout_on_terrain`;
this module only traces the line it is measured along when the scene names none (``output.runout_line``):
the D8 steepest-descent path from the release's highest cell down to a pit or the grid edge.
"""

from __future__ import annotations

import numpy as np


def steepest_descent_line(terrain, start_node: int, max_steps: int = 100000) -> np.ndarray:
    """Polyline of steepest descent over the D8 neighbours from ``start_node`` down to a pit or the edge."""
    nr, nc = terrain.shape
    z = np.where(terrain.nodata_mask, np.inf, terrain.elevation).reshape(nr, nc)
    r, c = divmod(int(start_node), nc)
    x, y = terrain.node_xy()
    pts = [(x[start_node], y[start_node])]
    dx = terrain.cell_size_m
    for _ in range(max_steps):
        best, nxt = 0.0, None
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                rr, cc = r + dr, c + dc
                if (dr or dc) and 0 <= rr < nr and 0 <= cc < nc:
                    drop = (z[r, c] - z[rr, cc]) / (dx * np.hypot(dr, dc))
                    if drop > best:
                        best, nxt = drop, (rr, cc)
        if nxt is None:
            break
        r, c = nxt
        node = r * nc + c
        pts.append((x[node], y[node]))
    if len(pts) < 2:
        pts.append((pts[0][0] + dx, pts[0][1]))
    return np.asarray(pts, dtype=float)
