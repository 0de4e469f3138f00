"""Runout of a peak field along a thalweg (AvaFrame ana3AIMEC definitions), for the flow's summary.

The study layer's AIMEC analysis lives in ``runout.hazard.aimec``, which a model may not import
(studies sit above models). Until its reusable part moves to a lower layer, this module computes the
same quantities (docs/flow.md): cells within ``domain_width_m / 2`` of the line and between its ends
count; s_start / s_runout are the smallest / largest arc length of a cell above the threshold;
runout angle = atan((z(s_start) - z(s_runout)) / (s_runout - s_start)), z on the line. Without a given
line the thalweg is the path of steepest descent traced from the release's highest cell.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from runout.errors import InputError


def read_line(path: str | Path) -> np.ndarray:
    """Vertices (n, 2) of the first line of a shapefile (AvaFrame ``path_aimec.shp``) or GeoJSON file."""
    path = Path(path)
    if path.suffix.lower() == ".shp":
        import shapefile

        with shapefile.Reader(str(path)) as reader:
            shapes = [s for s in reader.shapes() if s.points]
        if not shapes:
            raise InputError(f"{path}: no line in the shapefile")
        parts = list(shapes[0].parts) + [len(shapes[0].points)]
        return np.asarray(shapes[0].points[parts[0]:parts[1]], dtype=float)[:, :2]
    import json

    data = json.loads(path.read_text())
    for feature in data.get("features", [data]):
        geom = feature.get("geometry", feature)
        if geom.get("type") == "LineString":
            return np.asarray(geom["coordinates"], dtype=float)[:, :2]
    raise InputError(f"{path}: no LineString in the file")


def project(line: np.ndarray, x: np.ndarray, y: np.ndarray):
    """Arc length s, signed distance l and 'between the ends' of points relative to the polyline."""
    seg = np.diff(line, axis=0)
    keep = np.any(seg != 0, axis=1)
    a, seg = line[:-1][keep], seg[keep]
    s0 = np.concatenate([[0.0], np.cumsum(np.hypot(seg[:, 0], seg[:, 1]))])
    p = np.column_stack([x, y])
    best = np.full(len(p), np.inf)
    s = np.zeros(len(p))
    l = np.zeros(len(p))
    tpar = np.zeros(len(p))
    kbest = np.zeros(len(p), int)
    for k in range(len(seg)):
        d = seg[k]
        L2 = d @ d
        rel = p - a[k]
        t = rel @ d / L2
        tc = np.clip(t, 0, 1)
        foot = a[k] + tc[:, None] * d
        dist2 = ((p - foot) ** 2).sum(axis=1)
        better = dist2 < best
        best[better] = dist2[better]
        s[better] = s0[k] + tc[better] * np.sqrt(L2)
        cross = d[0] * rel[:, 1] - d[1] * rel[:, 0]
        l[better] = np.sign(cross[better]) * np.sqrt(dist2[better])
        tpar[better] = t[better]
        kbest[better] = k
    inside = ~(((kbest == 0) & (tpar < 0)) | ((kbest == len(seg) - 1) & (tpar > 1)))
    return s, l, inside, s0, np.vstack([a, a[-1] + seg[-1]])


def runout(values, terrain, line: np.ndarray, *, threshold: float = 1.0, domain_width_m: float = 600.0) -> dict:
    """Runout figures of node ``values`` (e.g. peak pressure, kPa) along ``line`` (n, 2)."""
    x, y = terrain.node_xy()
    v = np.asarray(values, float).reshape(-1)
    hit = np.isfinite(v) & (v > threshold)
    if not hit.any():
        return {"threshold": threshold, "reached": False}
    s, l, inside, s0, verts = project(line, x[hit], y[hit])
    keep = inside & (np.abs(l) <= 0.5 * domain_width_m)
    if not keep.any():
        return {"threshold": threshold, "reached": False}
    s_start, s_run = float(s[keep].min()), float(s[keep].max())
    pts = np.column_stack([np.interp([s_start, s_run], s0, verts[:, 0]), np.interp([s_start, s_run], s0, verts[:, 1])])
    z = terrain.surface.evaluate(pts[:, 0], pts[:, 1]).z
    dz, ds = float(z[0] - z[1]), s_run - s_start
    return {"threshold": threshold, "reached": True, "s_start_m": s_start, "s_runout_m": s_run,
            "delta_s_xy_m": ds, "z_start_m": float(z[0]), "z_runout_m": float(z[1]), "delta_z_m": dz,
            "runout_angle_deg": float(np.degrees(np.arctan2(dz, ds))),
            "x_runout_m": float(pts[1, 0]), "y_runout_m": float(pts[1, 1]),
            "area_above_threshold_m2": float(hit.sum() * terrain.cell_size_m ** 2)}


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
