"""The :class:`Terrain`: a Landlab grid, its surface evaluator and its georeferencing.

See ``docs/CONTRACTS.md`` ("dem_terrains.Terrain"). A terrain is built from an analytic surface
(:meth:`Terrain.from_analytic`) or read from a DEM file (:func:`dem_terrains.dem.read_dem`, which imports this module, not the other way
round). Its ``transform`` describes the *node raster*: pixel centres are the grid
nodes, north-up, so anything computed at nodes can be written back as a GeoTIFF that overlays the input
DEM exactly (:meth:`Terrain.write_geotiff`).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import rasterio
from affine import Affine
from landlab import RasterModelGrid

from dem_terrains.atomic import atomic_path
from dem_terrains.errors import InputError
from dem_terrains.raster import grid_transform, nodes_to_raster

ELEVATION = "topographic__elevation"


class Terrain:
    """Gridded terrain with an exact or interpolating surface evaluator.

    Parameters
    ----------
    grid : RasterModelGrid
        Grid with ``topographic__elevation`` at nodes; nodata nodes closed with elevation NaN.
    surface : SurfaceEvaluator
        Analytic surface or :class:`~dem_terrains.sampler.BicubicSampler` (the evaluator protocol).
    transform : affine.Affine
        North-up transform of the node raster (pixel centres = nodes).
    crs : rasterio.crs.CRS, optional
        Coordinate reference system (None for analytic or unreferenced terrains).
    nodata_mask : ndarray of bool, shape (number_of_nodes,), optional
        True at nodata nodes (default: NaN elevations).
    name : str
        Short name.
    source : str
        Where the terrain came from (file path or the analytic surface's repr).
    """

    def __init__(self, grid: RasterModelGrid, surface, *, transform: Affine, crs=None, nodata_mask=None,
                 name: str = "terrain", source: str = ""):
        if ELEVATION not in grid.at_node:
            raise InputError(f"Terrain: the grid has no node field {ELEVATION!r}")
        if nodata_mask is None:
            nodata_mask = np.isnan(grid.at_node[ELEVATION])
        mask = np.asarray(nodata_mask, dtype=bool).reshape(-1)
        if mask.size != grid.number_of_nodes:
            raise InputError(f"Terrain: nodata_mask has {mask.size} values; expected one per node "
                             f"({grid.number_of_nodes})")
        self._grid = grid
        self._surface = surface
        self._transform = transform
        self._crs = crs
        self._nodata_mask = mask
        self._nodata_mask.setflags(write=False)
        self._name = str(name)
        self._source = str(source)

    # -- constructors -----------------------------------------------------------------------------
    @classmethod
    def from_analytic(cls, surface, spacing_m: float | None = None) -> "Terrain":
        """Terrain of an analytic surface, gridded at ``spacing_m`` (default: the surface's spacing).

        The surface itself (its exact formula) is the terrain's evaluator; the transform puts the pixel
        centres on the nodes: ``Affine(dx, 0, xmin - dx/2, 0, -dx, ymax + dx/2)``.

        Examples
        --------
        >>> from dem_terrains import ParabolicValley
        >>> t = Terrain.from_analytic(ParabolicValley())
        >>> t.grid.shape, t.transform.c, t.transform.f
        ((31, 51), -5.0, 305.0)
        """
        grid = surface.to_grid(spacing_m)
        return cls(grid, surface, transform=grid_transform(grid), crs=None,
                   nodata_mask=np.zeros(grid.number_of_nodes, dtype=bool), name=surface.name,
                   source=f"analytic:{surface!r}")

    # -- attributes -------------------------------------------------------------------------------
    @property
    def grid(self) -> RasterModelGrid:
        """Landlab grid with ``topographic__elevation`` at nodes."""
        return self._grid

    @property
    def surface(self):
        """Surface evaluator (``kernel``, ``fparams``, ``table``, ``evaluate``)."""
        return self._surface

    @property
    def transform(self) -> Affine:
        """North-up affine transform of the node raster (pixel centres = nodes)."""
        return self._transform

    @property
    def crs(self):
        """rasterio CRS, or None."""
        return self._crs

    def assign_crs(self, crs) -> None:
        """Give a terrain without a CRS the CRS ``crs`` (e.g. of a ``.prj`` beside its inputs).

        Raises
        ------
        ValueError
            If the terrain already has a CRS (a CRS is never replaced silently).
        """
        if self._crs is not None:
            raise ValueError(f"terrain {self._name!r} already has the CRS {self._crs.to_string()!r}")
        self._crs = crs

    @property
    def nodata_mask(self) -> np.ndarray:
        """Read-only bool array at nodes, True at nodata."""
        return self._nodata_mask

    @property
    def name(self) -> str:
        """Short name."""
        return self._name

    @property
    def source(self) -> str:
        """Origin of the terrain (path or analytic description)."""
        return self._source

    @property
    def cell_size_m(self) -> float:
        """Node spacing dx = dy (m)."""
        return float(self._grid.dx)

    @property
    def shape(self) -> tuple[int, int]:
        """``(nrows, ncols)`` of the node grid."""
        return tuple(int(v) for v in self._grid.shape)

    @property
    def elevation(self) -> np.ndarray:
        """Node elevations (m), NaN at nodata (the grid field itself)."""
        return self._grid.at_node[ELEVATION]

    def node_xy(self) -> tuple[np.ndarray, np.ndarray]:
        """Coordinates ``(x, y)`` of the nodes (m), arrays of shape (number_of_nodes,)."""
        return np.asarray(self._grid.x_of_node, float), np.asarray(self._grid.y_of_node, float)

    def __repr__(self) -> str:
        return (f"Terrain(name={self._name!r}, shape={self.shape}, cell_size_m={self.cell_size_m!r}, "
                f"crs={None if self._crs is None else self._crs.to_string()!r}, source={self._source!r})")

    # -- output -----------------------------------------------------------------------------------
    def node_values(self, values) -> np.ndarray:
        """A node field name or array at nodes, as a float64 array of shape (number_of_nodes,)."""
        if isinstance(values, str):
            if values not in self._grid.at_node:
                raise InputError(f"Terrain {self._name!r}: {values!r} is not a node field; available: "
                                 f"{sorted(self._grid.at_node.keys())}")
            values = self._grid.at_node[values]
        arr = np.asarray(values, dtype=np.float64)
        if arr.size != self._grid.number_of_nodes:
            raise InputError(f"Terrain {self._name!r}: values of shape {arr.shape} are not allowed; expected "
                             f"one value per node ({self._grid.number_of_nodes}, grid shape {self.shape})")
        return arr.reshape(-1)

    def to_raster(self, values) -> np.ndarray:
        """Node values (field name or array) as a north-up raster, NaN at nodata nodes."""
        arr = self.node_values(values).copy()
        arr[self._nodata_mask] = np.nan
        return nodes_to_raster(arr, self.shape)

    def write_geotiff(self, values, path: str | os.PathLike, *, nodata: float = -9999.0,
                      dtype: str = "float32", description: str | None = None,
                      units: str | None = None) -> Path:
        """Write node values as a single-band GeoTIFF that overlays the terrain's DEM exactly.

        Rows are flipped back to north-up; the file has the terrain's transform and CRS. Cells that are
        nodata in the terrain or NaN in ``values`` get ``nodata``. The band carries a description (what
        it holds) and its units (GDAL band unit type, shown by ``gdalinfo`` and GIS programs). The file
        is written atomically.

        Parameters
        ----------
        values : str or array_like
            Node field name or array with one value per node.
        path : path-like
            Output file.
        nodata : float
            Nodata value, representable in ``dtype``.
        dtype : str
            Output data type (``"float32"``, ``"float64"``, ``"int16"``, ``"uint8"``, ...).
        description : str, optional
            Band description; default the field name when ``values`` names a field, else the file stem.
        units : str, optional
            Band units (e.g. ``"m"``, ``"m/s"``, ``"kPa"``, ``"1"``); default the field's units when
            ``values`` names a field with units.

        Returns
        -------
        Path
            ``path``.
        """
        raster = self.to_raster(values)
        if isinstance(values, str):  # a field name (checked by to_raster)
            description = values if description is None else description
            if units is None:
                units = self._grid.field_units(values, at="node") or None
        out_dtype = _raster_dtype(dtype)
        nodata_value = _check_nodata(nodata, out_dtype)
        missing = np.isnan(raster)
        _check_fits(raster[~missing], out_dtype, self._name)
        raster[missing] = nodata_value
        data = raster.astype(out_dtype) if out_dtype.kind == "f" else np.rint(raster).astype(out_dtype)
        path = Path(path)
        with atomic_path(path) as tmp:
            with rasterio.open(tmp, "w", driver="GTiff", height=data.shape[0], width=data.shape[1], count=1,
                               dtype=out_dtype.name, crs=self._crs, transform=self._transform,
                               nodata=nodata_value) as dst:
                dst.write(data, 1)
                dst.set_band_description(1, description if description is not None else path.stem)
                if units:
                    dst.set_band_unit(1, units)
        return path


_ALLOWED_DTYPES = ("uint8", "uint16", "int16", "uint32", "int32", "float32", "float64")


def _raster_dtype(dtype) -> np.dtype:
    try:
        out = np.dtype(dtype)
    except TypeError:
        out = None
    if out is None or out.name not in _ALLOWED_DTYPES:
        raise InputError(f"write_geotiff: dtype={dtype!r} is not allowed; expected one of {_ALLOWED_DTYPES}")
    return out


def _check_nodata(nodata, dtype: np.dtype) -> float:
    try:
        value = float(nodata)
    except (TypeError, ValueError):
        raise InputError(f"write_geotiff: nodata={nodata!r} is not allowed; expected a number") from None
    if dtype.kind == "f":
        if np.isfinite(value) and abs(value) > np.finfo(dtype).max:
            raise InputError(f"write_geotiff: nodata={nodata!r} does not fit dtype {dtype.name}")
        return value
    info = np.iinfo(dtype)
    if not (np.isfinite(value) and value == int(value) and info.min <= value <= info.max):
        raise InputError(f"write_geotiff: nodata={nodata!r} is not allowed for dtype {dtype.name}; expected an "
                         f"integer in [{info.min}, {info.max}]")
    return value


def _check_fits(values: np.ndarray, dtype: np.dtype, name: str) -> None:
    if values.size == 0:
        return
    lo, hi = float(values.min()), float(values.max())
    limits = np.finfo(dtype) if dtype.kind == "f" else np.iinfo(dtype)
    if lo < limits.min or hi > limits.max or not (np.isfinite(lo) and np.isfinite(hi)):
        raise InputError(f"write_geotiff: values of terrain {name!r} range {lo:g}..{hi:g}, which does not fit "
                         f"dtype {dtype.name}")
