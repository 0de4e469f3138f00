"""A thalweg (flow path polyline) with arc length, and the projection of points onto it.

The AvaFrame analysis module (ana3AIMEC) measures runout along a thalweg ``path_aimec``: every raster
cell gets a curvilinear coordinate s (arc length of its foot point on the line) and l (signed distance
from the line, positive to the left of the direction of travel). Here the projection is exact: each
point goes to its nearest point on the polyline; points whose nearest point lies beyond either end of
the line are outside the analysis domain.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from runout.errors import InputError


@dataclass(frozen=True)
class Thalweg:
    """A polyline with cumulative arc length.

    Attributes
    ----------
    xy : ndarray of shape (n, 2)
        Vertices in the map coordinates of the DEM.
    s : ndarray of shape (n,)
        Horizontal arc length at each vertex (m), s[0] = 0.
    """

    xy: np.ndarray
    s: np.ndarray

    @classmethod
    def from_points(cls, points) -> "Thalweg":
        xy = np.asarray(points, dtype=float)[:, :2]
        if xy.ndim != 2 or len(xy) < 2:
            raise InputError("a thalweg needs at least two vertices")
        keep = np.concatenate([[True], np.any(np.diff(xy, axis=0) != 0, axis=1)])
        xy = xy[keep]
        if len(xy) < 2:
            raise InputError("a thalweg needs at least two distinct vertices")
        s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(xy, axis=0).T))])
        return cls(xy=xy, s=s)

    @classmethod
    def from_file(cls, path: str | Path) -> "Thalweg":
        """Read the first line of a shapefile (AvaFrame ``Inputs/LINES/path_aimec.shp``) or GeoJSON."""
        path = Path(path)
        if not path.is_file():
            raise InputError(f"{path}: thalweg file not found")
        if path.suffix.lower() == ".shp":
            import shapefile

            try:
                with shapefile.Reader(str(path)) as reader:
                    shapes = [s for s in reader.shapes() if s.points]
            except shapefile.ShapefileException as exc:
                raise InputError(f"{path}: cannot read shapefile: {exc}") from None
            if not shapes:
                raise InputError(f"{path}: no line in the shapefile")
            parts = list(shapes[0].parts) + [len(shapes[0].points)]
            return cls.from_points(shapes[0].points[parts[0]:parts[1]])
        import json

        data = json.loads(path.read_text())
        features = data.get("features", [data])
        for feature in features:
            geometry = feature.get("geometry", feature)
            if geometry.get("type") == "LineString":
                return cls.from_points(geometry["coordinates"])
            if geometry.get("type") == "MultiLineString":
                return cls.from_points(geometry["coordinates"][0])
        raise InputError(f"{path}: no LineString in the GeoJSON file")

    @property
    def length_m(self) -> float:
        return float(self.s[-1])

    def point_at(self, s) -> np.ndarray:
        """Map coordinates of the points at arc lengths ``s`` (clipped to the line)."""
        s = np.clip(np.asarray(s, dtype=float), 0.0, self.length_m)
        return np.column_stack([np.interp(s, self.s, self.xy[:, 0]), np.interp(s, self.s, self.xy[:, 1])])

    def project(self, x, y) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Curvilinear coordinates of points.

        Returns
        -------
        s : ndarray
            Arc length of the nearest point on the line (m).
        l : ndarray
            Signed distance to the line, positive on the left of the direction of travel (m).
        inside : ndarray of bool
            False where the nearest point is an end of the line approached from beyond it.
        """
        p = np.column_stack([np.ravel(x), np.ravel(y)]).astype(float)
        a = self.xy[:-1]
        d = np.diff(self.xy, axis=0)
        seg_len2 = (d ** 2).sum(axis=1)
        rel = p[:, None, :] - a[None, :, :]
        t = (rel * d[None]).sum(axis=2) / seg_len2[None]
        tc = np.clip(t, 0.0, 1.0)
        foot = a[None] + tc[..., None] * d[None]
        dist2 = ((p[:, None, :] - foot) ** 2).sum(axis=2)
        k = np.argmin(dist2, axis=1)
        rows = np.arange(len(p))
        tk, tck = t[rows, k], tc[rows, k]
        s = self.s[k] + tck * np.sqrt(seg_len2[k])
        cross = d[k, 0] * rel[rows, k, 1] - d[k, 1] * rel[rows, k, 0]
        l = np.sign(cross) * np.sqrt(dist2[rows, k])
        last = len(d) - 1
        inside = ~(((k == 0) & (tk < 0)) | ((k == last) & (tk > 1)))
        return s, l, inside
