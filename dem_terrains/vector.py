"""Polygon input: ESRI shapefiles (pyshp) and GeoJSON files (json), with their CRS.

Both readers return :class:`PolygonFeature` objects whose ``geometry`` is a GeoJSON-like ``Polygon`` or
``MultiPolygon`` mapping with 2-D coordinates (z and m values are dropped), holes included, ready for
``rasterio.features.rasterize``.

CRS. A shapefile's CRS comes from its ``.prj`` sibling (ESRI WKT); a GeoJSON file's from its legacy
``"crs"`` member (``{"type": "name", "properties": {"name": "EPSG:31287"}}``). Without either the CRS is
unknown (None) and is assumed to match the DEM. :func:`crs_match` compares two CRSs: equal as objects,
or identified with the same EPSG code, or the same PROJ parameters apart from datum-shift details.
"""

from __future__ import annotations

import contextlib
import json
import os
import struct
from dataclasses import dataclass, field
from pathlib import Path

import shapefile
from rasterio.crs import CRS
from rasterio.errors import CRSError

from dem_terrains.errors import InputError

_POLYGON_TYPES = {shapefile.POLYGON, shapefile.POLYGONZ, shapefile.POLYGONM}
_SHAPEFILE_SUFFIXES = (".shp",)
_GEOJSON_SUFFIXES = (".geojson", ".json")
_IGNORED_PROJ_KEYS = {"towgs84", "no_defs", "wktext", "type", "nadgrids"}


@dataclass(frozen=True)
class PolygonFeature:
    """One polygon record.

    Attributes
    ----------
    geometry : dict
        GeoJSON-like ``{"type": "Polygon" | "MultiPolygon", "coordinates": ...}``, 2-D coordinates.
    properties : dict
        Attribute values of the record.
    index : int
        Position of the record in the file (0-based).
    """

    geometry: dict
    properties: dict = field(default_factory=dict)
    index: int = 0


def read_polygons(path: str | os.PathLike) -> tuple[list[PolygonFeature], CRS | None]:
    """Read the polygons of a shapefile (``.shp``) or GeoJSON file (``.geojson``/``.json``).

    Parameters
    ----------
    path : path-like
        Vector file.

    Returns
    -------
    features : list of PolygonFeature
        Polygon and multipolygon records (null geometries are skipped).
    crs : rasterio CRS or None
        CRS of the file, None when the file does not declare one.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in _SHAPEFILE_SUFFIXES + _GEOJSON_SUFFIXES:
        raise InputError(f"polygon file {path}: suffix {path.suffix!r} is not allowed; expected one of "
                         f"{_SHAPEFILE_SUFFIXES + _GEOJSON_SUFFIXES}")
    if not path.is_file():
        raise InputError(f"polygon file {path} does not exist or is not a file")
    if suffix in _SHAPEFILE_SUFFIXES:
        return _read_shapefile(path), _prj_crs(path)
    return _read_geojson(path)


def crs_match(a: CRS | None, b: CRS | None) -> bool:
    """True if either CRS is unknown (None) or both describe the same coordinate system."""
    if a is None or b is None:
        return True
    if a == b:
        return True
    epsg_a, epsg_b = a.to_epsg(), b.to_epsg()
    if epsg_a is not None and epsg_b is not None:
        return epsg_a == epsg_b
    try:
        da = {k: v for k, v in a.to_dict().items() if k not in _IGNORED_PROJ_KEYS}
        db = {k: v for k, v in b.to_dict().items() if k not in _IGNORED_PROJ_KEYS}
    except CRSError:
        return False
    return bool(da) and da == db


def _flat2d(coords):
    """Drop z (and m) from nested coordinate lists."""
    if coords and isinstance(coords[0], (int, float)):
        return (float(coords[0]), float(coords[1]))
    return [_flat2d(c) for c in coords]


def _sibling(path: Path, suffix: str) -> Path | None:
    """The ``suffix`` sibling of a shapefile (lower- or upper-case), or None."""
    for candidate in (path.with_suffix(suffix), path.with_suffix(suffix.upper())):
        if candidate.is_file():
            return candidate
    return None


def _read_shapefile(path: Path) -> list[PolygonFeature]:
    dbf_path = _sibling(path, ".dbf")
    if dbf_path is None:
        raise InputError(f"shapefile {path}: the attribute table {path.with_suffix('.dbf').name} is missing")
    shx_path = _sibling(path, ".shx")
    try:
        # open the files here so that they are closed even when pyshp fails while parsing them
        with contextlib.ExitStack() as stack:
            shp = stack.enter_context(open(path, "rb"))
            dbf = stack.enter_context(open(dbf_path, "rb"))
            shx = stack.enter_context(open(shx_path, "rb")) if shx_path is not None else None
            reader = shapefile.Reader(shp=shp, dbf=dbf, shx=shx)
            kind = reader.shapeType
            names = [f[0] for f in reader.fields[1:]]
            records = [list(r) for r in reader.records()]
            shapes = [s.__geo_interface__ if s.shapeType != shapefile.NULL else None for s in reader.shapes()]
    except (shapefile.ShapefileException, OSError, ValueError, struct.error) as exc:
        raise InputError(f"shapefile {path} cannot be read: {exc}") from None
    if kind not in _POLYGON_TYPES and kind != shapefile.NULL:
        type_name = shapefile.SHAPETYPE_LOOKUP.get(kind, str(kind))
        raise InputError(f"shapefile {path}: shape type {type_name} is not allowed; expected polygons")
    features = []
    for k, (geo, rec) in enumerate(zip(shapes, records)):
        if geo is None:
            continue
        geometry = {"type": geo["type"], "coordinates": _flat2d(geo["coordinates"])}
        features.append(PolygonFeature(geometry, dict(zip(names, rec)), k))
    return features


def check_metric_crs(crs: CRS | None, what: str) -> None:
    """Raise :class:`InputError` when ``crs`` is geographic (degrees would be read as metres).

    ``what`` names the file in the message (e.g. ``"DEM path/to/dem.tif"``).
    """
    if crs is not None and crs.is_geographic:
        name = crs.to_string() or crs.to_wkt()[:60]
        raise InputError(f"{what}: CRS {name} is geographic (degrees), but coordinates must be metres; reproject "
                         "it to a projected metric CRS first (e.g. gdalwarp -t_srs EPSG:<UTM zone> -tr 10 10)")


def sidecar_crs(path: str | os.PathLike) -> CRS | None:
    """The CRS of the ``.prj`` file beside ``path`` (same stem), or None when there is none.

    Raises
    ------
    InputError
        If the ``.prj`` file is not WKT.
    """
    return _prj_crs(Path(path))


def _prj_crs(path: Path) -> CRS | None:
    prj = _sibling(path, ".prj")
    if prj is None:
        return None
    text = prj.read_text(encoding="utf-8", errors="replace").strip()
    if not text:
        return None
    try:
        return CRS.from_wkt(text)
    except CRSError as exc:
        raise InputError(f"projection file {prj} cannot be parsed as WKT: {exc}") from None


def _read_geojson(path: Path) -> tuple[list[PolygonFeature], CRS | None]:
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputError(f"GeoJSON file {path} cannot be read: {exc}") from None
    if not isinstance(doc, dict) or "type" not in doc:
        raise InputError(f"GeoJSON file {path}: expected a JSON object with a 'type' member")
    kind = doc["type"]
    if kind == "FeatureCollection":
        items = doc.get("features", [])
    elif kind == "Feature":
        items = [doc]
    else:
        items = [{"type": "Feature", "geometry": doc, "properties": {}}]
    features = []
    for k, item in enumerate(items):
        geometry = item.get("geometry") if isinstance(item, dict) else None
        if geometry is None:
            continue
        gtype = geometry.get("type")
        if gtype not in ("Polygon", "MultiPolygon"):
            raise InputError(f"GeoJSON file {path}: feature {k} has geometry type {gtype!r}; expected Polygon "
                             "or MultiPolygon")
        try:
            coords = _flat2d(geometry["coordinates"])
        except (KeyError, TypeError, IndexError, ValueError):
            raise InputError(f"GeoJSON file {path}: feature {k} has malformed coordinates") from None
        features.append(PolygonFeature({"type": gtype, "coordinates": coords},
                                       dict(item.get("properties") or {}), k))
    return features, _geojson_crs(path, doc)


def _geojson_crs(path: Path, doc: dict) -> CRS | None:
    member = doc.get("crs")
    if not member:
        return None
    try:
        name = member["properties"]["name"]
        return CRS.from_user_input(name)
    except (KeyError, TypeError, CRSError) as exc:
        raise InputError(f"GeoJSON file {path}: 'crs' member {member!r} cannot be understood: {exc}") from None
