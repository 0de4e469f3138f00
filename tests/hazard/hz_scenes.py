"""Inputs shared by the hazard tests: a synthetic DEM written as a GeoTIFF, and scene builders.

Kernel specialisations are compiled once per (terrain kernel, effect set): every point-mass run of these
tests and of tests/compare uses the bicubic DEM sampler with friction, viscous and turbulent drag
(:data:`EFFECTS`; a zero coefficient is physically the same as an absent effect), so the two suites
compile one point-mass kernel between them.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
AVAFRAME = REPO / "examples" / "avaframe"
G = 9.81
#: the synthetic DEM: AvaFrame's parabola (C^1 at the foot), scaled down
DX = 5.0
LENGTH = 1500.0
WIDTH = 300.0
Z0 = 600.0
MEAN_SLOPE_DEG = 34.0
#: the effect set of every point-mass run in tests/hazard and tests/compare (one kernel)
#: with the avaframe builder's scenes (friction, turbulent drag): add the zero viscous drag
ZERO_VISCOUS = "effects.viscous_drag.b_per_unit_mass_per_s=0.0"
X0_MAP = 500000.0     # a projected CRS (EPSG:31287, as the AvaFrame cases): map x of the DEM's left edge
Y0_MAP = 300000.0     # map y of the valley axis


def parabola_z(u):
    """AvaFrame parabola z = A u^2 + B u + C down to u = f, 0 beyond (u: distance from the top)."""
    f = Z0 / math.tan(math.radians(MEAN_SLOPE_DEG))
    a, b = Z0 / f ** 2, -2.0 * Z0 / f
    u = np.asarray(u, dtype=float)
    return np.where(u < f, a * u * u + b * u + Z0, 0.0)


def write_parabola_dem(path: Path) -> Path:
    """The parabola as a north-up GeoTIFF in EPSG:31287 (x down the valley, pixel centres on nodes)."""
    import rasterio
    from affine import Affine

    ncols = int(LENGTH / DX) + 1
    nrows = int(WIDTH / DX) + 1
    x = np.arange(ncols) * DX
    z = np.tile(parabola_z(x), (nrows, 1))
    transform = Affine(DX, 0.0, X0_MAP - 0.5 * DX, 0.0, -DX, Y0_MAP + 0.5 * WIDTH + 0.5 * DX)
    with rasterio.open(path, "w", driver="GTiff", height=nrows, width=ncols, count=1, dtype="float64",
                       crs="EPSG:31287", transform=transform, nodata=-9999.0) as dst:
        dst.write(z, 1)
    return path


def hazard_scene(dem: Path, *, mu=0.4, start_x=60.0, c=0.0, **tables) -> dict:
    """A hazard scene on the parabola DEM: a point release on the axis, friction (and zero drags)."""
    data = {
        "model": "hazard",
        "terrain": {"kind": "dem", "path": str(dem)},
        "release": {"kind": "point", "x_m": X0_MAP + start_x, "y_m": Y0_MAP, "thickness_m": 1.0},
        "effects": {"friction": {"mu": mu}, "viscous_drag": {"b_per_unit_mass_per_s": 0.0},
                    "turbulent_drag": {"c_per_unit_mass_per_m": c}},
        "numerics": {"dt_s": 0.05, "t_max_s": 200.0},
        "hazard": {"thalweg_points_m": [[X0_MAP, Y0_MAP], [X0_MAP + LENGTH, Y0_MAP]], "footprint_width_m": 40.0},
        "output": {"figures": False},
    }
    for key, value in tables.items():
        data[key] = value
    return data


def energy_line_speed(x_from_top, mu: float, start_x: float = 60.0) -> np.ndarray:
    """Speed of a Coulomb-only point mass on the axis of the parabola (energy line, physics.md 2.4):
    V^2 / 2 = g (z(x0) - z(x)) - mu g (x - x0)."""
    v2 = 2 * G * (parabola_z(start_x) - parabola_z(x_from_top) - mu * (np.asarray(x_from_top) - start_x))
    return np.sqrt(np.maximum(v2, 0.0))


def write_avaframe_case(root: Path, dem: Path, release_x=(40.0, 90.0), half_width=40.0) -> Path:
    """An AvaFrame-style directory on the parabola DEM: Inputs/<dem>.tif, REL (a rectangle across the axis,
    1 m thick), LINES/path_aimec.shp and pathAB.shp (the axis), no reference yet."""
    import shutil

    import shapefile

    inputs = root / "Inputs"
    for sub in ("REL", "LINES"):
        (inputs / sub).mkdir(parents=True, exist_ok=True)
    shutil.copy(dem, inputs / "dem.tif")
    x0, x1 = (X0_MAP + v for v in release_x)
    with shapefile.Writer(str(inputs / "REL" / "rel"), shapeType=shapefile.POLYGON) as w:
        w.field("thickness", "N", decimal=2)
        w.poly([[(x0, Y0_MAP - half_width), (x0, Y0_MAP + half_width), (x1, Y0_MAP + half_width),
                 (x1, Y0_MAP - half_width), (x0, Y0_MAP - half_width)]])
        w.record(1.0)
    for name in ("path_aimec", "pathAB"):
        with shapefile.Writer(str(inputs / "LINES" / name), shapeType=shapefile.POLYLINE) as w:
            w.field("name", "C")
            w.line([[(X0_MAP + 10.0, Y0_MAP), (X0_MAP + LENGTH - 10.0, Y0_MAP)]])
            w.record(name)
    return root
