r"""Footprints of point-mass members with a lateral width, and their hazard maps.

A point-mass member reaches a line of nodes (its main point and sub-points, sampled every half cell by
the kernel). A depth-averaged flow covers a band. To compare footprints meaningfully, every visited
node is widened into a segment *across* the local path direction, of total width ``width_m``:

1. the path direction at a visited node is the principal axis of the member's visited nodes within
   ``NEIGHBOUR_CELLS`` cells (the eigenvector of the largest eigenvalue of their 2 x 2 covariance);
2. nodes on the segment ``x ± t p``, ``|t| <= width/2``, ``p`` perpendicular to the axis, sampled every
   half cell (and ``ALONG`` cells ahead and behind, which closes the gaps between the segments of
   neighbouring nodes on a diagonal path), are reached with the speed of the visited node (a plug across the band; a node reached by
   several segments keeps the largest speed).

The band is lateral only: it does not lengthen the path, so the runout along a thalweg is that of the
point itself (a disc would add half the width at the tip). An isolated node (no neighbour) stays a
node. The release nodes are reached by every member (the snow is there at t = 0) with speed 0 unless
a band covers them.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

#: radius (in cells) of the neighbourhood that gives the local path direction
NEIGHBOUR_CELLS = 2
#: along-path offset (cells) of the two extra samples of each segment point; below half a cell, so
#: that the band does not lengthen the path by a node
ALONG = 0.35


@njit(cache=True)
def _grow(nodes, speeds, need):
    size = nodes.size
    while size < need:
        size *= 2
    n2 = np.empty(size, dtype=np.int64)
    v2 = np.empty(size)
    # element loops, not slice assignments: a slice assignment compiles numba's shape-mismatch error with
    # its message formatting (measured: 2.2 s of a cold ``runout hazard``)
    for k in range(nodes.size):
        n2[k] = nodes[k]
        v2[k] = speeds[k]
    return n2, v2


@njit(cache=True)
def lateral_band_kernel(offsets, nodes, speeds, ncols, nrows, half_width_cells, release_nodes, radius):
    """Widen every member's visited nodes into lateral segments; add the release nodes.

    Parameters
    ----------
    offsets : int64 array (n + 1,)
        Member m's visits are ``nodes[offsets[m]:offsets[m + 1]]`` (distinct nodes).
    nodes, speeds : arrays
        Visited node indices (row-major from the lower left, ``j * ncols + i``) and largest speeds.
    ncols, nrows : int
    half_width_cells : float
        Half width of the band in cells.
    release_nodes : int64 array
        Nodes every member reaches (speed 0 unless a band covers them).
    radius : int
        Neighbourhood radius (cells) for the path direction.

    Returns
    -------
    out_offsets, out_nodes, out_speeds
        The widened visits, distinct per member (in the order they were reached, not sorted).
    """
    n_members = offsets.size - 1
    n_nodes = ncols * nrows
    mark = np.empty(n_nodes, dtype=np.int32)        # member that visited the node (input)
    seen = np.empty(n_nodes, dtype=np.int32)        # member that already has the node in its output
    for k in range(n_nodes):                        # -1: none (a loop: np.full costs 0.4 s of compile)
        mark[k] = -1
        seen[k] = -1
    where = np.zeros(n_nodes, dtype=np.int64)       # position of the node in the output
    cap = max(16, 4 * nodes.size + n_members * release_nodes.size)
    out_nodes = np.empty(cap, dtype=np.int64)
    out_speeds = np.empty(cap)
    out_offsets = np.zeros(n_members + 1, dtype=np.int64)
    count = 0
    steps = int(math.ceil(2.0 * half_width_cells))
    for m in range(n_members):
        a, b = offsets[m], offsets[m + 1]
        for k in range(a, b):
            mark[nodes[k]] = m
        need = count + (b - a) * 3 * (2 * steps + 1) + release_nodes.size
        if need > out_nodes.size:
            out_nodes, out_speeds = _grow(out_nodes, out_speeds, need)
        for k in range(a, b):
            node = nodes[k]
            v = speeds[k]
            i0 = node % ncols
            j0 = node // ncols
            # principal axis of the visited neighbourhood
            sxx = 0.0
            sxy = 0.0
            syy = 0.0
            cnt = 0
            for dj in range(-radius, radius + 1):
                j = j0 + dj
                if j < 0 or j >= nrows:
                    continue
                for di in range(-radius, radius + 1):
                    i = i0 + di
                    if i < 0 or i >= ncols:
                        continue
                    if mark[j * ncols + i] == m:
                        sxx += di * di
                        sxy += di * dj
                        syy += dj * dj
                        cnt += 1
            n_seg = 0
            px = 0.0
            py = 0.0
            if cnt > 1 and steps > 0:
                # largest eigenvector of [[sxx, sxy], [sxy, syy]]
                tr = sxx + syy
                det = sxx * syy - sxy * sxy
                lam = 0.5 * tr + math.sqrt(max(0.25 * tr * tr - det, 0.0))
                if abs(sxy) > 1e-12:
                    ex, ey = lam - syy, sxy
                elif sxx >= syy:
                    ex, ey = 1.0, 0.0
                else:
                    ex, ey = 0.0, 1.0
                norm = math.sqrt(ex * ex + ey * ey)
                px, py = -ey / norm, ex / norm
                n_seg = steps
            for t in range(-n_seg, n_seg + 1):
                d = 0.0 if n_seg == 0 else half_width_cells * t / n_seg
                for a_off in range(-1, 2):
                    if n_seg == 0 and a_off != 0:
                        continue
                    # along-path offsets of +-ALONG cells close the gaps between neighbouring segments
                    e = ALONG * a_off
                    i = int(math.floor(i0 + d * px + e * py + 0.5))
                    j = int(math.floor(j0 + d * py - e * px + 0.5))
                    if i < 0 or i >= ncols or j < 0 or j >= nrows:
                        continue
                    q = j * ncols + i
                    if seen[q] == m:
                        if v > out_speeds[where[q]]:
                            out_speeds[where[q]] = v
                    else:
                        if count >= out_nodes.size:
                            out_nodes, out_speeds = _grow(out_nodes, out_speeds, count + 1)
                        seen[q] = m
                        where[q] = count
                        out_nodes[count] = q
                        out_speeds[count] = v
                        count += 1
        for r in range(release_nodes.size):
            q = release_nodes[r]
            if seen[q] != m:
                seen[q] = m
                where[q] = count
                out_nodes[count] = q
                out_speeds[count] = 0.0
                count += 1
        out_offsets[m + 1] = count
    return out_offsets, out_nodes[:count].copy(), out_speeds[:count].copy()


def widen(results, terrain, width_m: float, release_nodes=None):
    """The member results with every path widened to a lateral band of ``width_m`` (m).

    Parameters
    ----------
    results : runout.pointmass.model.MemberResults
    terrain : dem_terrains.Terrain
    width_m : float
        Total width of the band (0: the nodes of the paths only, plus the release).
    release_nodes : array of int, optional
        Nodes reached by every member (the release).

    Returns
    -------
    MemberResults
        Same ``out`` rows; visits replaced by the widened ones.
    """
    from runout.pointmass.model import MemberResults

    nrows, ncols = terrain.shape
    rel = np.zeros(0, dtype=np.int64) if release_nodes is None else np.asarray(release_nodes, dtype=np.int64)
    offsets, nodes, speeds = lateral_band_kernel(
        np.asarray(results.visit_offsets, dtype=np.int64), np.asarray(results.visit_nodes, dtype=np.int64),
        np.asarray(results.visit_speeds, dtype=np.float64), int(ncols), int(nrows),
        float(width_m) / (2.0 * terrain.cell_size_m), rel, NEIGHBOUR_CELLS)
    return MemberResults(out=results.out, visit_offsets=offsets, visit_nodes=nodes, visit_speeds=speeds,
                         records=results.records, counters=results.counters, n_nodes=results.n_nodes)


def release_width_m(terrain, depth=None) -> float:
    """Width of the release across the fall line: area / length along the mean fall line (m).

    The fall line is the mean downslope direction of the surface gradient over the released nodes;
    the length is the extent of the released nodes along it plus one cell.
    """
    if depth is None:
        depth = terrain.grid.at_node["snow__release_depth"]
    nodes = np.flatnonzero(np.nan_to_num(np.asarray(depth, dtype=float)) > 0)
    if nodes.size == 0:
        return 0.0
    x, y = terrain.node_xy()
    sample = terrain.surface.evaluate(x[nodes], y[nodes])
    gx, gy = np.nanmean(np.asarray(sample.zx, float)), np.nanmean(np.asarray(sample.zy, float))
    norm = math.hypot(gx, gy)
    dx = terrain.cell_size_m
    if norm == 0.0 or not np.isfinite(norm):
        return float(math.sqrt(nodes.size) * dx)
    ex, ey = -gx / norm, -gy / norm
    along = x[nodes] * ex + y[nodes] * ey
    length = float(along.max() - along.min()) + dx
    return float(nodes.size * dx * dx / length)
