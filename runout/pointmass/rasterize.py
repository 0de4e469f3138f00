"""Hazard rasters from paths: the nodes a point passes and the largest speed there.

A step from ``(xa, ya, Va)`` to ``(xb, yb, Vb)`` is sampled every half cell (speed interpolated
linearly); each sample belongs to its nearest node. A *visit* ``(node, speed)`` is appended whenever a
point enters a new node (while it stays in a node, that entry's speed is raised). At the end of a member
its visits are reduced to distinct nodes with their largest speed (:func:`compact_visits`); from these,
``max_speed``, ``max_pressure`` (rho V^2) and ``footprint`` of a run, and reach probabilities and
percentiles of an ensemble, are built.
"""

from __future__ import annotations

import math

from numba import njit

from runout.pointmass.layout import G_DX, G_NCOLS, G_NROWS, G_X0, G_Y0


@njit(cache=True, inline="always", error_model="numpy")
def nearest_node_xy(x0, y0, inv_dx, ncols, nrows, x, y):
    """Index of the grid node nearest to ``(x, y)`` (clamped), from scalar geometry (``inv_dx = 1/dx``)."""
    i = int(math.floor((x - x0) * inv_dx + 0.5))
    j = int(math.floor((y - y0) * inv_dx + 0.5))
    i = min(max(i, 0), ncols - 1)
    j = min(max(j, 0), nrows - 1)
    return j * ncols + i


@njit(cache=True, inline="always", error_model="numpy")
def nearest_node(geo, x, y):
    """Index of the grid node nearest to ``(x, y)`` (clamped to the grid)."""
    return nearest_node_xy(geo[G_X0], geo[G_Y0], 1.0 / geo[G_DX], int(geo[G_NCOLS]), int(geo[G_NROWS]), x, y)


@njit(cache=True, inline="always", error_model="numpy")
def visit(nodes, speeds, count, last, node, speed):
    """Record that a point is at ``node`` with ``speed``; returns ``(count, last)``.

    ``last`` is the index of the point's current entry (-1 for none). The buffers must have room
    (:func:`visit_room`); arrays are never returned, so the hot loop does no reference counting.
    """
    if last >= 0 and nodes[last] == node:
        if speed > speeds[last]:
            speeds[last] = speed
        return count, last
    nodes[count] = node
    speeds[count] = speed
    return count + 1, count


@njit(cache=True, inline="always", error_model="numpy")
def segment_samples(inv_dx, xa, ya, xb, yb):
    """Number of half-cell samples of the segment a -> b (at least 1) on a grid of ``inv_dx = 1/dx``."""
    length = math.sqrt((xb - xa) ** 2 + (yb - ya) ** 2)
    return max(1, int(math.ceil(2.0 * length * inv_dx)))


@njit(cache=True, inline="always", error_model="numpy")
def _sift_down(nodes, speeds, root, end):
    """Restore the max-heap order of ``nodes[:end]`` (speeds move with their nodes) below ``root``."""
    while True:
        child = 2 * root + 1
        if child >= end:
            return
        if child + 1 < end and nodes[child + 1] > nodes[child]:
            child += 1
        if nodes[root] >= nodes[child]:
            return
        nodes[root], nodes[child] = nodes[child], nodes[root]
        speeds[root], speeds[child] = speeds[child], speeds[root]
        root = child


@njit(cache=True, inline="always", error_model="numpy")
def sort_visits(nodes, speeds, count):
    """Sort the first ``count`` visits by node, in place (heap sort: O(n log n), small to compile)."""
    for root in range(count // 2 - 1, -1, -1):
        _sift_down(nodes, speeds, root, count)
    for end in range(count - 1, 0, -1):
        nodes[0], nodes[end] = nodes[end], nodes[0]
        speeds[0], speeds[end] = speeds[end], speeds[0]
        _sift_down(nodes, speeds, 0, end)


@njit(cache=True, inline="always", error_model="numpy")
def compact_visits(nodes, speeds, count):
    """Reduce ``count`` visits to distinct nodes (ascending) with their largest speed; returns the count.

    The order of equal nodes after sorting does not matter: the largest speed is kept.
    """
    if count == 0:
        return 0
    sort_visits(nodes, speeds, count)
    k = 0
    for j in range(1, count):
        if nodes[j] == nodes[k]:
            if speeds[j] > speeds[k]:
                speeds[k] = speeds[j]
        else:
            k += 1
            nodes[k] = nodes[j]
            speeds[k] = speeds[j]
    return k + 1
