"""Products of a hazard study, written atomically into the output directory.

GeoTIFFs on the terrain's node raster (:meth:`dem_terrains.Terrain.write_geotiff`: same transform, CRS
and shape as the input DEM, so they overlay it in GIS):

* ``reach_probability.tif``: fraction of members whose footprint covers the cell (0..1);
* ``max_speed.tif`` (m/s) and ``max_pressure.tif`` (kPa, rho V^2 / 1000): largest over all members;
* ``max_speed_p{q}.tif``, ``max_pressure_p{q}.tif``: member percentiles (a member that does not reach a
  cell counts as 0 there);
* ``comparison.tif`` (uint8, with a reference): 0 neither, 1 only ours, 2 only the reference, 3 both
  above the threshold; ``reference_ppr.tif``: the reference's peak pressure resampled onto our grid.

Tables and documents: ``members.csv`` (varied values and figures per member), ``calibration.csv`` (every
calibration trial), ``comparison.json``, ``paths.geojson`` (the nominal run's paths, with the CRS),
``hazard_map.png``.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from runout.io.atomic import write_text
from runout.io.table import write_csv
from runout.run import write_json


def comparison_codes(ours, theirs, threshold: float) -> np.ndarray:
    """0 neither, 1 only ours, 2 only theirs, 3 both above ``threshold``."""
    a = np.nan_to_num(np.asarray(ours, dtype=float), nan=-np.inf) > threshold
    b = np.nan_to_num(np.asarray(theirs, dtype=float), nan=-np.inf) > threshold
    return a.astype(np.uint8) + 2 * b.astype(np.uint8)


def member_rows(ensemble) -> tuple[list[str], list[list]]:
    """Header and rows of ``members.csv``."""
    figs = ensemble.evaluation.figures
    cols = ("runout_angle_deg", "s_runout_m", "delta_s_xy_m", "travel_angle_deg", "runout_length_m",
            "max_speed_mps", "kernel_max_speed_mps", "max_speed_bound_mps", "stop_time_s", "final_x_m", "final_y_m")
    header = ["member", *ensemble.columns]
    if ensemble.mass_factors is not None:
        header.append("mass_factor")
    header += [*cols, "end_reason"]
    rows = []
    for m in range(ensemble.evaluation.results.size):
        row = [m, *[float(v) for v in ensemble.values[m]]]
        if ensemble.mass_factors is not None:
            row.append(float(ensemble.mass_factors[m]))
        row += [float(figs[c][m]) for c in cols] + [figs["end_reason"][m]]
        rows.append(row)
    return header, rows


def field_units(key: str) -> str | None:
    """Units of a hazard raster named ``key`` (max_pressure*: kPa, max_speed*: m/s, probabilities: 1)."""
    for prefix, units in (("max_pressure", "kPa"), ("max_speed", "m/s"), ("reach_probability", "1")):
        if key.startswith(prefix):
            return units
    return None


def write_products(setup, out_dir: Path, *, fields: dict, theirs, comparison: dict, ensemble, calibration,
                   nominal_run, figures: bool = True, paths: bool = True) -> dict:
    """Write every product; return their file names by kind."""
    terrain = setup.terrain
    names = {}
    for key, field in fields.items():
        if key == "comparison_key":
            continue
        names[key] = terrain.write_geotiff(field, out_dir / f"{key}.tif", units=field_units(key)).name
    if theirs is not None:
        names["reference_ppr"] = terrain.write_geotiff(theirs, out_dir / "reference_ppr.tif",
                                                       description="reference peak pressure", units="kPa").name
        codes = comparison_codes(fields[fields["comparison_key"]], theirs, setup.threshold_kpa)
        names["comparison"] = terrain.write_geotiff(codes.astype(float), out_dir / "comparison.tif", nodata=255,
                                                    dtype="uint8", units="1",
                                                    description="comparison code (ours/reference above the "
                                                                "threshold)").name
    header, rows = member_rows(ensemble)
    names["members"] = write_csv(out_dir / "members.csv", header, rows).name
    if calibration is not None:
        hist = calibration.history
        names["calibration"] = write_csv(out_dir / "calibration.csv",
                                         ["trial", "mu", "drag", "runout_angle_deg", "max_speed_mps"],
                                         [[i, h["mu"], h["drag"] if h["drag"] is not None else "",
                                           h["runout_angle_deg"], h["max_speed_mps"]]
                                          for i, h in enumerate(hist)]).name
    names["comparison_json"] = write_json(out_dir / "comparison.json", comparison).name
    if paths:
        from runout.pointmass.products import paths_geojson

        names["paths"] = write_text(out_dir / "paths.geojson", json.dumps(paths_geojson(nominal_run)) + "\n").name
    if figures:
        from runout.hazard.figure import plot_hazard_map

        names["hazard_map"] = plot_hazard_map(setup, fields, theirs, comparison, nominal_run,
                                              out_dir / "hazard_map.png").name
    return names
