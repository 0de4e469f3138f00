"""α–β on an AvaFrame avalanche directory or on a terrain with a path, and its runout on a thalweg.

AvaFrame layout (com2AB's inputs): ``Inputs/<dem>.asc|.tif``, ``Inputs/LINES/*AB*.shp`` (one or more
profiles), ``Inputs/POINTS/*.shp`` (split points, optional). :func:`ab_runout_on_thalweg` turns the α
point into a runout angle along ``path_aimec`` with ana3AIMEC's definitions (start: the top of the
release on the thalweg), which is what a calibration to the α–β estimate matches (as AvaFrame's
com3Hybrid takes μ from the α–β angle of the flow path).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from runout.analysis.alphabeta import (
    alpha_beta_on_terrain,
    parameter_set,
    read_lines,
    read_points,
)
from runout.errors import InputError


def avaframe_ab_inputs(directory: str | Path) -> tuple[Path, Path, Path | None]:
    """DEM, AB path file and split point file (or None) of an AvaFrame directory."""
    root = Path(directory)
    inputs = root / "Inputs"
    if not inputs.is_dir():
        raise InputError(f"{root}: not an AvaFrame avalanche directory (no Inputs/ folder)")
    dems = sorted(p for p in inputs.iterdir() if p.is_file() and p.suffix.lower() in (".asc", ".tif", ".tiff"))
    if len(dems) != 1:
        raise InputError(f"{inputs}: expected one DEM (.asc or .tif), found {len(dems)}")
    lines = sorted((inputs / "LINES").glob("*AB*.shp")) if (inputs / "LINES").is_dir() else []
    if len(lines) != 1:
        raise InputError(f"{inputs / 'LINES'}: expected one *AB*.shp path file, found {len(lines)}")
    points = sorted((inputs / "POINTS").glob("*.shp")) if (inputs / "POINTS").is_dir() else []
    return dems[0], lines[0], (points[0] if points else None)


def ab_for_avaframe(directory, terrain=None, *, set_name: str = "austria", step_m: float = 10.0):
    """(terrain, [(profile, ABResult), ...]) of an AvaFrame directory (the DEM is read if not given)."""
    dem, line_file, point_file = avaframe_ab_inputs(directory)
    if terrain is None:
        import dem_terrains

        terrain = dem_terrains.read_dem(dem)
    split = read_points(point_file) if point_file is not None else None
    return terrain, alpha_beta_on_terrain(terrain, read_lines(line_file), parameter_set(set_name),
                                          split_points=split, step_m=step_m)


def ab_runout_on_thalweg(result, frame, release_nodes, *, key: str = "alpha") -> dict:
    """The α–β runout point ``key`` projected onto the thalweg of ``frame`` (a ThalwegFrame).

    Returns ``s_runout_m`` (station of the point), ``s_start_m`` (smallest station of the release nodes
    in the band), ``runout_angle_deg`` = atan((z(s_start) - z(s_runout)) / (s_runout - s_start)) with z
    on the thalweg (ana3AIMEC); NaN where the point is not on the path.
    """
    pt = result.points[key]
    nan = {"s_runout_m": float("nan"), "s_start_m": float("nan"), "runout_angle_deg": float("nan")}
    if not np.isfinite(pt["s_m"]):
        return nan
    s, _, inside = frame.thalweg.project([pt["x_m"]], [pt["y_m"]])
    rel = np.asarray(release_nodes, dtype=np.int64)
    rel = rel[frame.in_band[rel]] if rel.size else rel
    if not inside[0] or rel.size == 0:
        return nan
    s_run, s_start = float(s[0]), float(frame.s[rel].min())
    ends = frame.thalweg.point_at([s_start, s_run])
    z = frame.elevation_at(ends[:, 0], ends[:, 1])
    return {"s_runout_m": s_run, "s_start_m": s_start,
            "runout_angle_deg": math.degrees(math.atan2(float(z[0] - z[1]), s_run - s_start))}
