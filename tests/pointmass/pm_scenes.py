"""Scene builders and helpers shared by the point-mass tests (``from pm_scenes import ...``).

Kernel specialisations are compiled once per (terrain kernel, effect set), so the tests share a few
combinations (see docs/pointmass.md, "Testing"): closed forms run on a plane written as a parabolic
valley with curvature 0 with friction, viscous, turbulent drag and entrainment all listed (a zero
coefficient is physically the same as an absent effect), valley tests use the default scene's
effects, DEM tests use friction and turbulent drag through the bicubic sampler.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from runout.scene.load import validate

G = 9.81
REPO = Path(__file__).resolve().parents[2]
AVAFRAME = REPO / "examples" / "avaframe"

#: the effect set of the closed-form tests (one kernel)
CLOSED_FORM_EFFECTS = ("friction", "viscous_drag", "turbulent_drag", "entrainment")


def plane(slope_deg: float, length_m: float = 8000.0, width_m: float = 200.0, spacing_m: float = 100.0,
          **extra) -> dict:
    """An inclined plane dipping in +x: a parabolic valley with zero curvature (valley line y = W/2)."""
    return {"kind": "parabolic_valley", "length_m": length_m, "width_m": width_m, "slope_deg": slope_deg,
            "curvature_per_m": 0.0, "spacing_m": spacing_m, **extra}


def closed_form_effects(mu=0.0, b=0.0, c=0.0, C=None, B=None, alpha_e=0.0, alpha_d=0.0, **entrain) -> dict:
    """Friction, viscous and turbulent drag and entrainment, with the given coefficients."""
    viscous = {"B_N_s_per_m": B} if B is not None else {"b_per_unit_mass_per_s": b}
    turbulent = {"C_kg_per_m": C} if C is not None else {"c_per_unit_mass_per_m": c}
    return {"friction": {"mu": mu}, "viscous_drag": viscous, "turbulent_drag": turbulent,
            "entrainment": {"alpha_e_kg_per_m": alpha_e, "alpha_d_kg_per_s": alpha_d, **entrain}}


def scene(terrain: dict, effects: dict | None = None, start: dict | None = None, release: dict | None = None,
          numerics: dict | None = None, output: dict | None = None, base_dir=None):
    """A validated point-mass scene from parts."""
    data = {"model": "pointmass", "terrain": terrain, "effects": effects or {}}
    if start is not None:
        data["start"] = start
    if release is not None:
        data["release"] = release
    if numerics is not None:
        data["numerics"] = numerics
    if output is not None:
        data["output"] = output
    return validate(data, base_dir=base_dir)


def run(scn):
    """Run a scene's path (recorded)."""
    from runout.pointmass.simulation import run_path

    return run_path(scn)


def alpha_g(slope_deg: float, mu: float) -> float:
    """g (sin theta - mu cos theta)."""
    t = math.radians(slope_deg)
    return G * (math.sin(t) - mu * math.cos(t))


def write_dem(path: Path, z_nodes: np.ndarray, spacing_m: float, x0_m: float = 0.0, y0_m: float = 0.0) -> Path:
    """Write node elevations (Landlab order, rows from the bottom) as a GeoTIFF with pixel centres on nodes."""
    import rasterio

    from dem_terrains.raster import node_transform

    nrows, ncols = z_nodes.shape
    raster = np.flipud(z_nodes).astype("float64")
    transform = node_transform(x0_m, y0_m, spacing_m, nrows)
    with rasterio.open(path, "w", driver="GTiff", height=nrows, width=ncols, count=1, dtype="float64",
                       transform=transform, nodata=-9999.0) as dst:
        dst.write(np.where(np.isnan(raster), -9999.0, raster), 1)
    return path
