"""Runout along a thalweg from a peak-field raster, as AvaFrame's ana3AIMEC defines it.

Definitions (AvaFrame ana3AIMEC defaults: ``runoutResType = ppr``, ``thresholdValue = 1`` kPa,
``domainWidth = 600`` m):

- only cells within ``domain_width_m / 2`` of the thalweg and inside its ends count;
- s_runout is the largest s of a cell whose value exceeds the threshold, s_start the smallest;
- ΔS_xy = s_runout - s_start, Δz = z(s_start) - z(s_runout) with z taken on the thalweg;
- runout angle = atan(Δz / ΔS_xy).

This is the projection form of the analysis (each cell projected onto the line); AvaFrame resamples
the raster onto a curvilinear grid instead. The two agree within about 5 m and 0.06° on the reference
cases (shared data README).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass

import numpy as np

from runout.analysis.thalweg import Thalweg


@dataclass(frozen=True)
class RunoutAlongThalweg:
    """Result of :func:`runout_along_thalweg` (lengths in m, angle in degrees, area in m²)."""

    s_start_m: float
    s_runout_m: float
    delta_s_xy_m: float
    z_release_m: float
    z_runout_m: float
    delta_z_m: float
    runout_angle_deg: float
    x_runout_m: float
    y_runout_m: float
    area_above_threshold_m2: float
    threshold: float

    def to_dict(self) -> dict:
        return asdict(self)


def cell_centres(transform, shape: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """Map coordinates of the pixel centres of a north-up raster (rows top first)."""
    rows, cols = np.indices(shape)
    x = transform.c + (cols + 0.5) * transform.a
    y = transform.f + (rows + 0.5) * transform.e
    return x, y


def runout_along_thalweg(values: np.ndarray, x: np.ndarray, y: np.ndarray, cell_area_m2: float,
                         thalweg: Thalweg, elevation_at: Callable[[np.ndarray, np.ndarray], np.ndarray],
                         *, threshold: float = 1.0, domain_width_m: float = 600.0,
                         start_mask: np.ndarray | None = None) -> RunoutAlongThalweg:
    """Runout of a peak field (e.g. peak pressure in kPa) along a thalweg.

    Parameters
    ----------
    values, x, y : ndarray of the same shape
        Field values and the map coordinates of their cells; NaN means no data.
    cell_area_m2 : float
        Horizontal area of one cell.
    thalweg : Thalweg
    elevation_at : callable
        ``elevation_at(x, y) -> z`` of the terrain (the DEM sampler).
    threshold : float
        Cells with values above it count as reached.
    domain_width_m : float
        Width of the analysis band centred on the thalweg.
    start_mask : ndarray of bool, optional
        Cells that count for s_start in addition to those above the threshold (the release area of a
        model whose field does not exceed the threshold there, such as a point mass starting at the
        release centroid). They do not count for s_runout or the area.

    Returns
    -------
    RunoutAlongThalweg

    Raises
    ------
    ValueError
        If no cell inside the band exceeds the threshold.
    """
    values = np.asarray(values, dtype=float)
    hit = np.isfinite(values) & (values > threshold)
    s, l, inside = thalweg.project(x[hit], y[hit])
    keep = inside & (np.abs(l) <= 0.5 * domain_width_m)
    if not np.any(keep):
        raise ValueError(f"no cell above {threshold} within {domain_width_m / 2} m of the thalweg")
    s = s[keep]
    s_start, s_runout = float(s.min()), float(s.max())
    if start_mask is not None:
        start = np.asarray(start_mask, dtype=bool)
        s0, l0, in0 = thalweg.project(x[start], y[start])
        k0 = in0 & (np.abs(l0) <= 0.5 * domain_width_m)
        if np.any(k0):
            s_start = min(s_start, float(s0[k0].min()))
    return runout_result(s_start, s_runout, thalweg, elevation_at, float(hit.sum() * cell_area_m2),
                         threshold)


def runout_result(s_start: float, s_runout: float, thalweg: Thalweg, elevation_at, area_m2: float,
                  threshold: float) -> RunoutAlongThalweg:
    """The :class:`RunoutAlongThalweg` of the stations ``s_start`` and ``s_runout`` on ``thalweg``.

    Elevations are taken on the thalweg (``elevation_at`` at its points), as ana3AIMEC does:
    runout angle = atan((z(s_start) - z(s_runout)) / (s_runout - s_start)).
    """
    ends = thalweg.point_at([s_start, s_runout])
    z_start, z_runout = (float(v) for v in np.asarray(elevation_at(ends[:, 0], ends[:, 1]), dtype=float))
    ds, dz = s_runout - s_start, z_start - z_runout
    return RunoutAlongThalweg(
        s_start_m=s_start, s_runout_m=s_runout, delta_s_xy_m=ds, z_release_m=z_start,
        z_runout_m=z_runout, delta_z_m=dz,
        runout_angle_deg=float(np.degrees(np.arctan2(dz, ds))),
        x_runout_m=float(ends[1, 0]), y_runout_m=float(ends[1, 1]),
        area_above_threshold_m2=float(area_m2), threshold=float(threshold))


@dataclass(frozen=True)
class FootprintOverlap:
    """Areas (m²) where both, only ours, only theirs exceed the threshold, and their ratios."""

    both_m2: float
    only_ours_m2: float
    only_theirs_m2: float

    @property
    def union_m2(self) -> float:
        return self.both_m2 + self.only_ours_m2 + self.only_theirs_m2

    @property
    def jaccard(self) -> float:
        """Intersection over union (1 = identical footprints)."""
        return self.both_m2 / self.union_m2 if self.union_m2 > 0 else float("nan")

    def to_dict(self) -> dict:
        return {**asdict(self), "union_m2": self.union_m2, "jaccard": self.jaccard}


def footprint_overlap(ours: np.ndarray, theirs: np.ndarray, cell_area_m2: float,
                      threshold: float = 1.0) -> FootprintOverlap:
    """Compare two fields on the same raster: where both, only ours, only theirs exceed ``threshold``."""
    a = np.nan_to_num(np.asarray(ours, dtype=float), nan=-np.inf) > threshold
    b = np.nan_to_num(np.asarray(theirs, dtype=float), nan=-np.inf) > threshold
    if a.shape != b.shape:
        raise ValueError(f"fields differ in shape: {a.shape} vs {b.shape}")
    return FootprintOverlap(both_m2=float((a & b).sum() * cell_area_m2),
                            only_ours_m2=float((a & ~b).sum() * cell_area_m2),
                            only_theirs_m2=float((~a & b).sum() * cell_area_m2))


def footprint_iou(ours: np.ndarray, theirs: np.ndarray, cell_area_m2: float = 1.0,
                  threshold: float = 1.0) -> float:
    """Intersection over union of the areas where two fields on the same raster exceed ``threshold``.

    IoU = |A ∩ B| / |A ∪ B| with A = {ours > threshold}, B = {theirs > threshold} (NaN counts as not
    reached); NaN when neither exceeds it.
    """
    return footprint_overlap(ours, theirs, cell_area_m2, threshold).jaccard
