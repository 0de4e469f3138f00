"""dem_terrains: terrain surfaces for avalanche models.

Exact analytic surfaces (:mod:`dem_terrains.analytic`), real DEMs read through rasterio
(:mod:`dem_terrains.dem`), a C¹ bicubic sampler (:mod:`dem_terrains.sampler`), the :class:`Terrain`
object (:mod:`dem_terrains.terrain`), release areas (:mod:`dem_terrains.release`), figures
(:mod:`dem_terrains.figures`) and a sampler benchmark (:mod:`dem_terrains.bench`).
Every surface follows the evaluator protocol of ``docs/CONTRACTS.md`` (:mod:`dem_terrains.surface`).
"""

import importlib

#: module -> the public names it defines; they are imported on first use, so that
#: ``import dem_terrains.errors`` stays free of numpy, numba, landlab and rasterio
_MODULES = {
    "dem_terrains.analytic": ("AnalyticSurface", "Bowl", "Flat", "HockeyStick", "InclinedPlane", "Parabola",
                              "ParabolicValley", "add_bowl", "add_flat", "add_hockey_stick",
                              "add_inclined_plane", "add_parabola", "add_parabolic_valley", "add_surface"),
    "dem_terrains.dem": ("read_dem",),
    "dem_terrains.release": ("ReleaseSummary", "rasterize_polygons", "release_point", "release_polygons",
                             "release_rectangle", "release_summary"),
    "dem_terrains.sampler": ("BicubicSampler",),
    "dem_terrains.surface": ("STATUS_NODATA", "STATUS_OK", "STATUS_OUTSIDE", "SurfaceEvaluator",
                             "SurfaceSample", "evaluate_points"),
    "dem_terrains.terrain": ("Terrain",),
}
_EXPORTS = {name: module for module, names in _MODULES.items() for name in names}

__all__ = [
    "AnalyticSurface", "BicubicSampler", "Bowl", "Flat", "HockeyStick", "InclinedPlane", "Parabola",
    "ParabolicValley", "ReleaseSummary", "STATUS_NODATA", "STATUS_OK", "STATUS_OUTSIDE", "SurfaceEvaluator",
    "SurfaceSample", "Terrain", "add_bowl", "add_flat", "add_hockey_stick", "add_inclined_plane", "add_parabola",
    "add_parabolic_valley", "add_surface", "evaluate_points", "rasterize_polygons", "read_dem",
    "release_point", "release_polygons", "release_rectangle", "release_summary",
]


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'dem_terrains' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(list(globals()) + list(_EXPORTS))
