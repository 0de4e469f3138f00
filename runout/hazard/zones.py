"""Pressure zones of a hazard map: classes of peak impact pressure, as GeoTIFF and PNG.

The Swiss hazard-zone guidelines for avalanches (BFF/EISLF 1984, *Richtlinien zur Berücksichtigung der
Lawinengefahr bei raumwirksamen Tätigkeiten*) separate the red zone (pressure p ≥ 30 kPa) from the
blue zone (3 kPa ≤ p < 30 kPa) for the design avalanche; the default classes are these two
thresholds. A cell's zone is the number of thresholds its pressure reaches: with ``classes_kpa =
(30, 3)`` 0 is outside, 1 blue (≥ 3 kPa), 2 red (≥ 30 kPa). Any number of thresholds may be given (in
any order; they are sorted).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from runout.errors import InputError

#: default zone thresholds (kPa): red and blue zones of the Swiss guidelines
DEFAULT_CLASSES_KPA = (30.0, 3.0)

#: colours of the classes, lowest first (blue, red; further classes darker)
_COLOURS = ("#3b6fd4", "#d62728", "#7f0000", "#3f0000")


def sorted_classes(classes_kpa) -> np.ndarray:
    """The thresholds in increasing order; an ``InputError`` for none, a non-positive or a repeated one."""
    c = np.sort(np.asarray(classes_kpa, dtype=float).reshape(-1))
    if c.size == 0 or not np.all(np.isfinite(c)) or np.any(c <= 0) or np.any(np.diff(c) <= 0):
        raise InputError(f"hazard.zone_classes_kpa: {list(classes_kpa)!r}: expected distinct thresholds > 0 (kPa)")
    return c


def pressure_zones(pressure_kpa, classes_kpa=DEFAULT_CLASSES_KPA) -> np.ndarray:
    """Zone of every cell: how many of the thresholds its pressure reaches (uint8, 0 = outside).

    NaN (no member reached the cell) is outside.
    """
    c = sorted_classes(classes_kpa)
    p = np.nan_to_num(np.asarray(pressure_kpa, dtype=float), nan=-np.inf)
    return np.searchsorted(c, p, side="right").astype(np.uint8)


def zone_areas(zones: np.ndarray, classes_kpa, cell_area_m2: float) -> dict:
    """Area of each zone (m²) keyed ``">= T kPa"`` (a cell counts in the highest class it reaches)."""
    c = sorted_classes(classes_kpa)
    return {f">= {t:g} kPa": float(np.count_nonzero(zones == k + 1) * cell_area_m2) for k, t in enumerate(c)}


def plot_zones(terrain, zones: np.ndarray, classes_kpa, path: Path, *, title: str = "", dpi: int = 150) -> Path:
    """Write the zone map over the terrain's hillshade as a PNG (atomically); return its path."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.colors import BoundaryNorm, LightSource, ListedColormap
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    from runout.io.atomic import atomic_path

    c = sorted_classes(classes_kpa)
    nrows, ncols = terrain.shape
    dx = terrain.cell_size_m
    x0, y0 = (float(v) for v in terrain.grid.xy_of_lower_left)
    extent = (x0 - 0.5 * dx, x0 + (ncols - 0.5) * dx, y0 - 0.5 * dx, y0 + (nrows - 0.5) * dx)
    z = np.asarray(terrain.elevation, dtype=float).copy()
    z[terrain.nodata_mask] = np.nan
    z = z.reshape(terrain.shape)
    valid = np.isfinite(z)
    filled = np.where(valid, z, np.nanmin(z))
    shade = np.flipud(LightSource(azdeg=315.0, altdeg=45.0).hillshade(np.flipud(filled), dx=dx, dy=dx))
    img = zones.reshape(terrain.shape).astype(float)
    img[img == 0] = np.nan
    colours = [_COLOURS[min(k, len(_COLOURS) - 1)] for k in range(c.size)]
    fig = Figure(figsize=(7.0, 6.0))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    ax.imshow(np.where(valid, shade, np.nan), origin="lower", extent=extent, cmap="gray", vmin=0, vmax=1)
    ax.imshow(img, origin="lower", extent=extent, cmap=ListedColormap(colours),
              norm=BoundaryNorm(np.arange(0.5, c.size + 1.0), c.size), alpha=0.75, interpolation="nearest")
    hit = np.flatnonzero(zones.reshape(-1) > 0)
    if hit.size:
        r, q = np.divmod(hit, ncols)
        pad = 20 * dx
        ax.set_xlim(max(extent[0], x0 + q.min() * dx - pad), min(extent[1], x0 + q.max() * dx + pad))
        ax.set_ylim(max(extent[2], y0 + r.min() * dx - pad), min(extent[3], y0 + r.max() * dx + pad))
    labels = [f"{c[k]:g}–{c[k + 1]:g} kPa" if k + 1 < c.size else f"≥ {c[k]:g} kPa" for k in range(c.size)]
    ax.legend(handles=[Patch(color=col, label=lab) for col, lab in zip(colours, labels)], loc="upper right")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal")
    ax.set_title(title or "pressure zones")
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format="png")
    return Path(path)
