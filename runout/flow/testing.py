"""Small terrains for tests and benchmarks of the flow model: planes of any direction, DEM arrays."""

from __future__ import annotations

import numpy as np


def terrain_from_array(z: np.ndarray, spacing_m: float, *, xmin_m: float = 0.0, ymin_m: float = 0.0,
                       nodata: np.ndarray | None = None, name: str = "array"):
    """A :class:`dem_terrains.Terrain` of node elevations ``z`` (rows south to north), bicubic sampler."""
    from landlab import RasterModelGrid

    from dem_terrains import BicubicSampler, Terrain
    from dem_terrains.raster import grid_transform

    z = np.asarray(z, dtype=float)
    grid = RasterModelGrid(z.shape, xy_spacing=spacing_m, xy_of_lower_left=(xmin_m, ymin_m))
    values = z.reshape(-1).copy()
    mask = np.zeros(values.size, bool) if nodata is None else np.asarray(nodata, bool).reshape(-1)
    values[mask] = np.nan
    grid.add_field("topographic__elevation", values, at="node")
    if mask.any():
        grid.status_at_node[mask] = grid.BC_NODE_IS_CLOSED
    return Terrain(grid, BicubicSampler.from_grid(grid), transform=grid_transform(grid), nodata_mask=mask,
                   name=name, source="array")


def plane(nrows: int, ncols: int, spacing_m: float, slope_deg: float, direction_deg: float = 0.0,
          z0_m: float = 1000.0):
    """Node elevations of a plane falling at ``slope_deg`` towards ``direction_deg`` (counter-clockwise from +x)."""
    y, x = np.mgrid[0:nrows, 0:ncols] * spacing_m
    a = np.radians(direction_deg)
    return z0_m - np.tan(np.radians(slope_deg)) * (x * np.cos(a) + y * np.sin(a))
