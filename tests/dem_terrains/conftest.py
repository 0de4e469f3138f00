"""Shared fixtures of the dem_terrains tests."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import rasterio
import shapefile
from affine import Affine
from rasterio.crs import CRS

REPO = Path(__file__).resolve().parents[2]
AVAFRAME = REPO / "examples" / "avaframe"


@pytest.fixture
def avaframe_dir() -> Path:
    """The AvaFrame test data shipped in examples/avaframe."""
    return AVAFRAME


def _write_tif(path: Path, data: np.ndarray, transform: Affine, *, crs=CRS.from_epsg(31287), nodata=None,
              dtype="float32") -> Path:
    """Write a single-band GeoTIFF (test helper)."""
    with rasterio.open(path, "w", driver="GTiff", height=data.shape[0], width=data.shape[1], count=1,
                       dtype=dtype, crs=crs, transform=transform, nodata=nodata) as dst:
        dst.write(data.astype(dtype), 1)
    return path


def _write_asc(path: Path, data: np.ndarray, header: dict) -> Path:
    """Write an ESRI ASCII grid by hand (test helper); ``header`` keys in file order after ncols/nrows."""
    lines = [f"ncols {data.shape[1]}", f"nrows {data.shape[0]}"]
    lines += [f"{k} {v}" for k, v in header.items()]
    lines += [" ".join(f"{v:.4f}" for v in row) for row in data]
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.fixture
def write_tif():
    """Fixture returning the GeoTIFF writer ``write_tif(path, data, transform, *, crs, nodata, dtype)``."""
    return _write_tif


@pytest.fixture
def write_asc():
    """Fixture returning the ESRI ASCII writer ``write_asc(path, data, header)``."""
    return _write_asc


def _write_shapefile(path: Path, shapes: list, records: list[dict], *, shape_type=shapefile.POLYGON,
                     prj: str | None = None) -> Path:
    """Write a shapefile with pyshp (test helper).

    ``shapes`` holds, per record, a list of rings (outer rings clockwise, holes counter-clockwise) for
    polygons, or a list of points for a point shapefile. The files are opened and closed here because
    pyshp 3.1 leaves its own ``.dbf`` handle open (a ResourceWarning).
    """
    path = Path(path).with_suffix(".shp")
    with open(path, "wb") as shp, open(path.with_suffix(".shx"), "wb") as shx, \
            open(path.with_suffix(".dbf"), "wb") as dbf:
        w = shapefile.Writer(shp=shp, shx=shx, dbf=dbf, shapeType=shape_type)
        names = sorted({k for r in records for k in r})
        for name in names:
            w.field(name, "N", decimal=3)
        if not names:
            w.field("id", "N")
        for k, (shape, record) in enumerate(zip(shapes, records)):
            if shape_type == shapefile.POINT:
                w.point(*shape)
            else:
                w.poly(shape)
            w.record(**({n: record.get(n) for n in names} if names else {"id": k}))
        w.close()
    if prj is not None:
        path.with_suffix(".prj").write_text(prj)
    return path


@pytest.fixture
def write_shapefile():
    """Fixture returning ``write_shapefile(path, shapes, records, *, shape_type, prj)``."""
    return _write_shapefile
