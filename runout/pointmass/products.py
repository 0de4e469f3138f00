"""Products of a point-mass run: path table, GeoJSON paths, hazard GeoTIFFs and the figure.

* ``path.csv``: one row per recorded step of every point (``t_s, point_id, parent_id, x_m, y_m, z_m, s_m,
  speed_mps, mass_kg``, plus ``s_horizontal_m``, ``carries_mass`` and the point's ``end_reason`` on its
  last row); ``s_m`` is the slid distance along the surface from the release.
* ``paths.geojson``: one LineString (x, y, z) per point with its properties and the terrain's CRS
  (a ``crs`` member naming it; absent for unreferenced terrains).
* GeoTIFFs on the terrain's node raster (:meth:`dem_terrains.Terrain.write_geotiff`, they overlay the
  input DEM): ``max_speed.tif`` (m/s), ``max_pressure.tif`` (kPa, ``rho V^2 / 1000`` with the scene's
  flow density), ``footprint.tif`` (1 where a point passed, else 0).
* ``figure.png``: hillshade and contours with the main path, the branches and the spread envelope
  (the paper's Fig. 6).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from runout.io.atomic import write_text
from runout.pointmass import layout as L

PATH_COLUMNS = ("t_s", "point_id", "parent_id", "x_m", "y_m", "z_m", "s_m", "speed_mps", "mass_kg",
                "s_horizontal_m", "carries_mass", "end_reason")


def write_path_csv(run, path: Path) -> Path:
    """Write every recorded step of every point (sorted by point, then time).

    Cells are formatted column by column (``repr`` of each float, ``str`` of each int: the text
    :func:`runout.io.table.write_csv` writes) instead of cell by cell from numpy scalars: a run records
    ~10^4-10^5 rows, and the per-cell conversions took ~0.5 s of a short run.
    """
    rec = run.records
    order = np.lexsort((np.arange(len(rec)), rec[:, L.R_ID]))
    rec = rec[order]
    floats = [[repr(v) for v in rec[:, k].tolist()]
              for k in (L.R_T, L.R_X, L.R_Y, L.R_Z, L.R_S, L.R_V, L.R_M, L.R_SH)]
    ints = [[str(v) for v in rec[:, k].astype(np.int64).tolist()] for k in (L.R_ID, L.R_PARENT, L.R_WEIGHT)]
    reasons = [L.REASON_NAMES[r] if r else "" for r in rec[:, L.R_REASON].astype(np.int64).tolist()]
    t, x, y, z, s, v, m, sh = floats
    pid, parent, weight = ints
    # every cell is a number or a reason name (no comma, quote or line break): the lines csv.writer writes
    lines = [",".join(PATH_COLUMNS)]
    lines.extend(map(",".join, zip(t, pid, parent, x, y, z, s, v, m, sh, weight, reasons)))
    lines.append("")
    return write_text(path, "\n".join(lines))


def paths_geojson(run) -> dict:
    """GeoJSON FeatureCollection of the point paths (3-D coordinates, m)."""
    features = []
    for pid in run.point_ids():
        r = run.point_records(int(pid))
        coords = [[float(x), float(y), float(z)] for x, y, z in r[:, [L.R_X, L.R_Y, L.R_Z]]]
        geometry = {"type": "LineString", "coordinates": coords} if len(coords) > 1 else \
            {"type": "Point", "coordinates": coords[0]}
        features.append({"type": "Feature", "geometry": geometry, "properties": {
            "point_id": int(pid), "parent_id": int(r[0, L.R_PARENT]),
            "role": "main" if pid == 0 else "branch",
            "carries_mass": bool(r[0, L.R_WEIGHT]),
            "end_reason": L.REASON_NAMES[int(r[-1, L.R_REASON])],
            "max_speed_mps": float(r[:, L.R_V].max()),
            "end_time_s": float(r[-1, L.R_T]),
        }})
    collection = {"type": "FeatureCollection", "name": "runout_paths", "features": features}
    crs = run.terrain.crs
    if crs is not None:
        epsg = crs.to_epsg()
        name = f"urn:ogc:def:crs:EPSG::{epsg}" if epsg else crs.to_wkt()
        collection["crs"] = {"type": "name", "properties": {"name": name}}
    return collection


def write_rasters(run, out_dir: Path) -> dict:
    """Write ``max_speed.tif``, ``max_pressure.tif`` and ``footprint.tif``; return their paths."""
    terrain = run.terrain
    vmax = run.node_max_speed()
    reached = np.isfinite(vmax)
    pressure = run.flow_density_kg_per_m3 * vmax ** 2 / 1000.0
    paths = {
        "max_speed": terrain.write_geotiff(vmax, out_dir / "max_speed.tif", description="avalanche__max_speed",
                                           units="m/s"),
        "max_pressure": terrain.write_geotiff(pressure, out_dir / "max_pressure.tif",
                                              description="avalanche__max_pressure", units="kPa"),
        "footprint": terrain.write_geotiff(reached.astype(float), out_dir / "footprint.tif", nodata=255,
                                           dtype="uint8", description="avalanche__footprint", units="1"),
    }
    return {k: str(v) for k, v in paths.items()}


def write_products(run, out_dir: Path, *, figures: bool = True, paths: bool = True) -> dict:
    """Write every product of ``run`` into ``out_dir`` and return the summary figures."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    summary = run.summary()
    products = write_rasters(run, out_dir)
    if paths:
        products["path_csv"] = str(write_path_csv(run, out_dir / "path.csv"))
        products["paths_geojson"] = str(write_text(out_dir / "paths.geojson",
                                                   json.dumps(paths_geojson(run)) + "\n"))
    if figures:
        from runout.pointmass.figure import plot_run

        products["figure"] = str(plot_run(run, out_dir / "figure.png"))
    summary["products"] = {k: Path(v).name for k, v in products.items()}
    return summary
