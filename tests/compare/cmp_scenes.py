"""The compare tests' scene: compare_plane on its plane written as a DEM (GeoTIFF), coarse and short.

The point mass then runs on the bicubic DEM sampler with friction (mu = 0), viscous drag (the equivalent
drag) and turbulent drag (c = 0): the one kernel specialisation tests/hazard uses too
(tests/hazard/hz_scenes.py), so the two suites compile one point-mass kernel between them.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from runout.scene.load import load_scene


def write_plane_dem(path: Path) -> Path:
    """compare_plane's terrain: 30 degrees from z = 30 m over 40 m, then level to x = 60 m; y -10..10 m."""
    import rasterio
    from affine import Affine

    x = np.arange(61, dtype=float)
    z = np.where(x < 40.0, 30.0 - x * math.tan(math.radians(30.0)), 30.0 - 40.0 * math.tan(math.radians(30.0)))
    data = np.tile(z, (21, 1))
    with rasterio.open(path, "w", driver="GTiff", height=21, width=61, count=1, dtype="float64",
                       transform=Affine(1.0, 0.0, -0.5, 0.0, -1.0, 10.5), nodata=-9999.0) as dst:
        dst.write(data, 1)
    return path


def small_scene(dem: Path, **values):
    """compare_plane on the DEM, l0 = 0.5 m, 2.5 s of MPS, samples every 0.25 s."""
    return load_scene("compare_plane").with_values({
        "terrain": {"kind": "dem", "path": str(dem)},
        "pointmass.effects.friction": {"mu": 0.0},
        "pointmass.effects.turbulent_drag": {"c_per_unit_mass_per_m": 0.0},
        "mps.numerics.l0_m": 0.5, "mps.numerics.t_end_s": 2.5, "compare.sample_interval_s": 0.25, **values})
