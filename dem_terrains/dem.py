"""Real DEMs: GeoTIFF and ESRI ASCII grids read through rasterio into a :class:`~dem_terrains.Terrain`.

The raster is flipped vertically into Landlab's lower-left node order and ``xy_of_lower_left`` is the
centre of the bottom-left pixel, ``(T.c + T.a/2, T.f + T.e (nrows - 1/2))`` (physics.md §1.3); the CRS and
transform are kept so that results overlay the input exactly. Nodata cells become closed nodes
(``BC_NODE_IS_CLOSED``) with elevation NaN.

ESRI ASCII grids: GDAL's AAIGrid driver reads both ``xllcorner/yllcorner`` (lower-left corner of the
lower-left cell) and ``xllcenter/yllcenter`` (its centre) and returns the corner-based transform in both
cases (for ``xllcenter`` it subtracts half a cell), so no special handling is needed here; the tests pin
this behaviour. The values are read as float64 (``AAIGRID_DATATYPE=Float64``) so that decimals in the file
are not rounded to float32.

Coordinates must be metres: a raster in a geographic CRS (degrees, e.g. EPSG:4326) is refused with a
hint to reproject it. A raster without a CRS takes the one of a ``.prj`` file beside it (same stem), as
GIS programs do for ASCII grids; :func:`dem_terrains.release.rasterize_polygons` also gives a terrain
without CRS the ``.prj`` CRS of its release polygons.

Non-square pixels are resampled to square cells when ``resample_to_m`` is given (bilinear,
``rasterio.warp.reproject``); otherwise they are an error, as are rotated or sheared transforms.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import rasterio
from affine import Affine
from rasterio.crs import CRS
from rasterio.errors import RasterioError
from rasterio.warp import Resampling, reproject

from dem_terrains._validate import as_positive
from dem_terrains.errors import InputError
from dem_terrains.raster import grid_from_raster, lower_left_node_xy, raster_to_nodes
from dem_terrains.sampler import BicubicSampler
from dem_terrains.terrain import ELEVATION, Terrain
from dem_terrains.vector import check_metric_crs, sidecar_crs

#: Relative tolerance on |a| == |e| for square pixels.
SQUARE_RTOL = 1e-9
#: A resampled cell counts as valid when its bilinear validity weight is at least this.
VALID_WEIGHT = 1.0 - 1e-9
#: Stand-in CRS for resampling rasters without a CRS (source and destination are the same, so the
#: warp is the identity transformation; the terrain keeps ``crs=None``).
_LOCAL_CRS = CRS.from_epsg(3857)


def read_dem(path: str | os.PathLike, *, resample_to_m: float | None = None) -> Terrain:
    """Read a GeoTIFF or ESRI ASCII DEM into a :class:`Terrain` whose surface is a bicubic sampler.

    Parameters
    ----------
    path : path-like
        DEM file (any single-band raster GDAL reads; GeoTIFF ``.tif`` and ESRI ASCII ``.asc`` are tested).
    resample_to_m : float, optional
        Resample to square cells of this size (m) with bilinear interpolation. The new nodes start at the
        centre of the input's lower-left pixel and stay inside the hull of the input pixel centres. Needed
        for non-square pixels; optional otherwise (e.g. 4.9977 m → 5 m as AvaFrame does).

    Returns
    -------
    Terrain
        ``grid`` with ``topographic__elevation`` (NaN and closed at nodata), ``surface`` a
        :class:`~dem_terrains.sampler.BicubicSampler`, ``crs`` and ``transform`` of the (resampled) raster.

    Raises
    ------
    InputError
        Missing or unreadable file, a geographic CRS (degrees), rotated/sheared or not north-up
        transform, non-square pixels without
        ``resample_to_m``, fewer than 2 x 2 pixels, or no valid pixel.
    """
    path = Path(path)
    cell = None if resample_to_m is None else as_positive("read_dem", "resample_to_m", resample_to_m)
    data, transform, crs, nodata = _read_band(path)
    if crs is None:
        crs = sidecar_crs(path)
    check_metric_crs(crs, f"DEM {path}")
    _check_north_up(path, transform)
    missing = ~np.isfinite(data)
    if nodata is not None and np.isfinite(nodata):
        missing |= data == nodata
    data[missing] = np.nan
    source = str(path)
    if cell is not None:
        data, transform = _resample_square(data, transform, crs, cell)
        missing = np.isnan(data)
        source = f"{path} (resampled bilinear to {cell:g} m)"
    else:
        _check_square(path, transform)
    if min(data.shape) < 2:
        raise InputError(f"DEM {path}: {data.shape[1]} x {data.shape[0]} pixels is too small; expected at "
                         "least 2 x 2")
    if missing.all():
        raise InputError(f"DEM {path}: every pixel is nodata (nodata={nodata!r})")
    return _terrain_from_raster(data, missing, transform, crs, name=path.stem, source=source)


def raster_shape(path: str | os.PathLike) -> tuple[int, int, tuple[float, float]]:
    """``(rows, cols, (xres, yres))`` of a raster from its header (the pixels are not read).

    Raises
    ------
    InputError
        Missing or unreadable file.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(f"DEM file {path} does not exist or is not a file")
    try:
        with rasterio.open(path) as src:
            return src.height, src.width, (abs(src.transform.a), abs(src.transform.e))
    except RasterioError as exc:
        raise InputError(f"DEM file {path} cannot be read as a raster: {exc}") from None


def _read_band(path: Path) -> tuple[np.ndarray, Affine, CRS | None, float | None]:
    """Band 1 as float64, transform, CRS (None when absent) and nodata value of a raster file."""
    if not path.is_file():
        raise InputError(f"DEM file {path} does not exist or is not a file")
    try:
        with rasterio.Env(AAIGRID_DATATYPE="Float64"):
            with rasterio.open(path) as src:
                data = src.read(1, out_dtype=np.float64)
                transform = src.transform
                crs = src.crs if src.crs else None
                nodata = src.nodata
    except RasterioError as exc:
        raise InputError(f"DEM file {path} cannot be read as a raster: {exc}") from None
    return data, transform, crs, nodata


def _check_north_up(path: Path, t: Affine) -> None:
    if t.b != 0.0 or t.d != 0.0:
        raise InputError(f"DEM {path}: rotated or sheared transform (b={t.b!r}, d={t.d!r}) is not supported; "
                         "expected a north-up raster (b = d = 0); warp it first, e.g. with gdalwarp")
    if not (t.a > 0.0 and t.e < 0.0):
        raise InputError(f"DEM {path}: transform with pixel size a={t.a!r}, e={t.e!r} is not north-up; "
                         "expected a > 0 and e < 0")


def _check_square(path: Path, t: Affine) -> None:
    if abs(abs(t.a) - abs(t.e)) > SQUARE_RTOL * abs(t.a):
        raise InputError(f"DEM {path}: non-square pixels ({abs(t.a)!r} m x {abs(t.e)!r} m) are not supported "
                         "directly; set resample_to_m to resample to square cells")


def _resample_square(data: np.ndarray, t: Affine, crs: CRS | None, cell: float) -> tuple[np.ndarray, Affine]:
    """Bilinear resampling to square cells of ``cell`` m, anchored at the lower-left pixel centre.

    A destination node is valid only if every source pixel contributing to it is valid (the bilinear
    interpolation of the validity mask is 1).
    """
    nrows, ncols = data.shape
    x0, y0 = lower_left_node_xy(t, nrows)
    new_cols = int(math.floor((ncols - 1) * t.a / cell + 1e-9)) + 1
    new_rows = int(math.floor((nrows - 1) * -t.e / cell + 1e-9)) + 1
    dst_t = Affine(cell, 0.0, x0 - 0.5 * cell, 0.0, -cell, y0 + (new_rows - 0.5) * cell)
    warp_crs = crs if crs is not None else _LOCAL_CRS
    valid = np.isfinite(data)
    src = data
    out = np.full((new_rows, new_cols), np.nan)
    weight = np.zeros((new_rows, new_cols))
    common = dict(src_transform=t, dst_transform=dst_t, src_crs=warp_crs, dst_crs=warp_crs,
                  resampling=Resampling.bilinear, tolerance=0.0)
    reproject(src, out, src_nodata=np.nan, dst_nodata=np.nan, **common)
    reproject(valid.astype(np.float64), weight, **common)
    out[~(weight >= VALID_WEIGHT)] = np.nan
    return out, dst_t


def _terrain_from_raster(data: np.ndarray, missing: np.ndarray, transform: Affine, crs, *, name: str,
                         source: str) -> Terrain:
    grid = grid_from_raster(data, transform)
    z = raster_to_nodes(data)
    mask = raster_to_nodes(missing)
    grid.add_field(ELEVATION, z, at="node", units="m")
    grid.status_at_node[mask] = grid.BC_NODE_IS_CLOSED
    surface = BicubicSampler.from_grid(grid, ELEVATION, name=name)
    return Terrain(grid, surface, transform=transform, crs=crs, nodata_mask=mask, name=name, source=source)
