"""The thalweg frame of a terrain: every grid node projected once onto the thalweg.

Calibration and ensembles evaluate the runout along the thalweg of many fields on the same grid. The
projection (s, l, inside) of the nodes does not depend on the field, so :class:`ThalwegFrame` computes it
once; the runout of a field is then a minimum and a maximum over the nodes it reaches. The definitions
are those of :func:`runout.analysis.aimec.runout_along_thalweg` (ana3AIMEC), and the two give identical
results on the same field (tested).
"""

from __future__ import annotations

import numpy as np

from runout.analysis.aimec import RunoutAlongThalweg, runout_result
from runout.analysis.thalweg import Thalweg

#: nodes projected per chunk (bounds the (nodes x segments) temporaries)
_CHUNK = 20_000


class ThalwegFrame:
    """Curvilinear coordinates of the nodes of ``terrain`` along ``thalweg``.

    Parameters
    ----------
    terrain : dem_terrains.Terrain
    thalweg : Thalweg
    domain_width_m : float
        Width of the analysis band centred on the thalweg (ana3AIMEC ``domainWidth``, 600 m).

    Attributes
    ----------
    s, l : ndarray of shape (number_of_nodes,)
        Arc length of the foot point and signed distance from the line (m).
    in_band : ndarray of bool
        Nodes that count for the runout: foot point inside the line's ends, ``|l| <= width / 2``, valid
        terrain.
    """

    def __init__(self, terrain, thalweg: Thalweg, domain_width_m: float = 600.0):
        self.terrain = terrain
        self.thalweg = thalweg
        self.domain_width_m = float(domain_width_m)
        x, y = terrain.node_xy()
        n = x.size
        self.s = np.empty(n)
        self.l = np.empty(n)
        inside = np.empty(n, dtype=bool)
        for a in range(0, n, _CHUNK):
            b = min(a + _CHUNK, n)
            self.s[a:b], self.l[a:b], inside[a:b] = thalweg.project(x[a:b], y[a:b])
        self.in_band = inside & (np.abs(self.l) <= 0.5 * self.domain_width_m) & ~terrain.nodata_mask
        self.cell_area_m2 = terrain.cell_size_m ** 2

    def elevation_at(self, x, y) -> np.ndarray:
        """Terrain elevation at map points (the DEM's bicubic sampler or the analytic formula)."""
        return np.asarray(self.terrain.surface.elevation(np.asarray(x, float), np.asarray(y, float)), float)

    def runout(self, hit, start=None, *, threshold: float = 1.0) -> RunoutAlongThalweg:
        """Runout of the nodes ``hit`` (bool array or node indices above the threshold).

        Parameters
        ----------
        hit : ndarray
            Nodes whose field exceeds the threshold.
        start : ndarray, optional
            Nodes that count for s_start too (the release area).
        threshold : float
            Only recorded in the result.

        Raises
        ------
        ValueError
            If no hit node lies in the analysis band.
        """
        hit_nodes = _as_nodes(hit, self.s.size)
        band = hit_nodes[self.in_band[hit_nodes]]
        if band.size == 0:
            raise ValueError(f"no node above {threshold} within {self.domain_width_m / 2} m of the thalweg")
        s = self.s[band]
        s_start, s_runout = float(s.min()), float(s.max())
        if start is not None:
            start_nodes = _as_nodes(start, self.s.size)
            start_nodes = start_nodes[self.in_band[start_nodes]]
            if start_nodes.size:
                s_start = min(s_start, float(self.s[start_nodes].min()))
        return runout_result(s_start, s_runout, self.thalweg, self.elevation_at,
                             float(hit_nodes.size * self.cell_area_m2), threshold)

    def s_max(self, hit) -> float:
        """Largest station of the hit nodes in the band (NaN if none): the runout station alone."""
        hit_nodes = _as_nodes(hit, self.s.size)
        band = hit_nodes[self.in_band[hit_nodes]]
        return float(self.s[band].max()) if band.size else float("nan")


def runout_on_terrain(values, terrain, thalweg: Thalweg, *, threshold: float = 1.0,
                      domain_width_m: float = 600.0, start=None) -> RunoutAlongThalweg:
    """Runout along ``thalweg`` of a field at the nodes of ``terrain`` (ana3AIMEC definitions).

    Parameters
    ----------
    values : ndarray of shape (number_of_nodes,) or the node raster's shape
        Peak field at the nodes (e.g. peak pressure in kPa); NaN: not reached.
    terrain : dem_terrains.Terrain
    thalweg : Thalweg
    threshold : float
        Nodes with values above it count as reached (1 kPa).
    domain_width_m : float
        Width of the analysis band centred on the thalweg (600 m).
    start : ndarray, optional
        Nodes (mask or indices) that count for s_start in addition (see :meth:`ThalwegFrame.runout`).

    Returns
    -------
    RunoutAlongThalweg
        s_start, s_runout, ΔS_xy = s_runout - s_start, Δz on the thalweg, runout angle atan(Δz/ΔS_xy).

    Raises
    ------
    ValueError
        If no node in the band exceeds the threshold.
    """
    frame = ThalwegFrame(terrain, thalweg, domain_width_m)
    v = np.nan_to_num(np.asarray(values, dtype=float).reshape(-1), nan=-np.inf)
    return frame.runout(np.flatnonzero(v > threshold), start, threshold=threshold)


def _as_nodes(hit, n: int) -> np.ndarray:
    arr = np.asarray(hit)
    if arr.dtype == bool:
        if arr.size != n:
            raise ValueError(f"a node mask needs {n} values, got {arr.size}")
        return np.flatnonzero(arr.reshape(-1))
    return arr.astype(np.int64).reshape(-1)
