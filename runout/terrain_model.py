"""The ``terrain`` model: prepare a terrain and its release, with no dynamics.

``runout terrain`` writes these products for the terrain and release of any scene; a scene whose
``model`` is ``terrain`` does the same through ``runout simulate``. Products: ``elevation.tif`` (the
grid, overlaying the input DEM exactly), ``release_depth.tif`` (slope-normal m), ``terrain.png``
(hillshade and contours, the paper's Fig. 5 for the valley).
"""

from __future__ import annotations

from pathlib import Path

from runout.effects import EffectRegistry
from runout.models import ModelSpec, RunOptions, register_model
from runout.scene.common import scene_schema
from runout.scene.terrain import build_release, build_terrain, release_spec, terrain_spec

EFFECTS = EffectRegistry("terrain")


def write_terrain_products(terrain, release_section, out_dir: Path, figures: bool = True) -> dict:
    """Write the terrain's GeoTIFF, the release field and the figure; return their figures.

    Parameters
    ----------
    terrain : dem_terrains.Terrain
    release_section : Section or None
        Validated ``[release]``; ``None`` writes the terrain only.
    out_dir : Path
    figures : bool
        Also write ``terrain.png``.
    """
    # lazy for start-up speed: numpy, matplotlib and rasterio load when the terrain is written, not when
    # the model is registered to validate a scene
    import numpy as np

    from dem_terrains import figures as terrain_figures
    from dem_terrains.release import release_summary

    out_dir.mkdir(parents=True, exist_ok=True)
    grid = terrain.grid
    # the release first: a DEM without CRS takes the .prj CRS of release polygons (before any GeoTIFF)
    release = build_release(terrain, release_section) if release_section is not None else None
    terrain.write_geotiff("topographic__elevation", out_dir / "elevation.tif")
    z = grid.at_node["topographic__elevation"]
    summary = {
        "terrain": terrain.name,
        "terrain_source": str(terrain.source),
        "shape_rows_cols": list(grid.shape),
        "cell_size_m": float(terrain.cell_size_m),
        "xy_of_lower_left_m": [float(v) for v in grid.xy_of_lower_left],
        "elevation_range_m": [float(np.nanmin(z)), float(np.nanmax(z))],
        "nodata_nodes": int(terrain.nodata_mask.sum()),
        "crs": terrain.crs.to_string() if terrain.crs is not None else None,
    }
    if release_section is not None:
        terrain.write_geotiff("snow__release_depth", out_dir / "release_depth.tif")
        info = release_summary(terrain, density_kg_m3=release_section.density_kg_per_m3)
        summary.update({
            "release_area_m2": info.area_m2,
            "release_volume_m3": info.volume_m3,
            "release_mass_kg": info.mass_kg,
            "release_centroid_m": [info.centroid_x_m, info.centroid_y_m],
        })
    if figures:
        terrain_figures.plot_terrain(terrain, out_dir / "terrain.png", release=release,
                                     title=f"{terrain.name}")
    return summary


def run(scene, options: RunOptions) -> dict:
    terrain = build_terrain(scene.terrain)
    return write_terrain_products(terrain, scene.release, options.out_dir, scene.output.figures)


SCHEMA = scene_schema("terrain", EFFECTS, {
    "terrain": terrain_spec(),
    "release": release_spec(optional=True),
})

MODEL = register_model(ModelSpec(name="terrain", doc=__doc__.splitlines()[0], schema=SCHEMA,
                                 effects=EFFECTS, run=run))
