r"""Release areas: slope-normal release thickness at nodes, and its area, volume, mass and centroid.

The release functions write the thickness into the node field ``snow__release_depth`` (m, measured normal
to the slope), creating it with zeros if missing, and return the field. Within the released nodes the
value is *set* (not added), so several calls build the union of several releases and a node covered
twice keeps the last thickness. Nodata nodes are never released. A release that covers no valid node is an
:class:`~runout.errors.InputError`.

Polygons (shapefile or GeoJSON, holes and multipolygons included) are rasterised with
``rasterio.features.rasterize`` on the node raster (pixel centres = nodes, ``all_touched=False``): a node
is inside when its centre is inside the polygon (GDAL's centre-point rule).

Release volume and mass (:func:`release_summary`): with h the slope-normal thickness, the snow over a
horizontal cell of area dx² lies on a surface of area dx² / cos θ, so

.. math::

    V = \sum_{nodes} h\, \frac{dx^2}{\cos\theta}, \qquad
    \frac{1}{\cos\theta} = \sqrt{1 + z_x^2 + z_y^2}, \qquad M = \rho V

(the AvaFrame convention). The centroid is the mass-weighted mean of the node positions.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import NamedTuple

import numpy as np
from rasterio.features import rasterize

from dem_terrains._validate import as_finite, as_non_negative, as_positive
from dem_terrains.errors import InputError
from dem_terrains.raster import raster_to_nodes
from dem_terrains.surface import STATUS_OK
from dem_terrains.vector import check_metric_crs, crs_match, read_polygons

RELEASE_DEPTH = "snow__release_depth"
#: share of each node's cell that the release covers (-, 0 to 1); the release area is its sum times dx²
RELEASE_COVER = "snow__release_cover"
#: cells covered by less than this share are not released (rounding of edges that lie on nodes)
COVER_TOLERANCE = 1e-9
ERODIBLE_DEPTH = "snow__erodible_depth"


# -- writing fields -----------------------------------------------------------------------------------
def _field(terrain, name: str, units: str = "m") -> np.ndarray:
    grid = terrain.grid
    if name not in grid.at_node:
        grid.add_zeros(name, at="node", units=units)
    return grid.at_node[name]


def _set(terrain, name: str, covered: np.ndarray, values, what: str, cover=None) -> np.ndarray:
    """Set ``values`` at the valid ``covered`` nodes of field ``name``; raise if none is covered.

    For the release depth, :data:`RELEASE_COVER` gets ``cover`` (default 1: whole cells) at those nodes.
    """
    covered = covered & ~terrain.nodata_mask
    if not covered.any():
        x, y = terrain.node_xy()
        raise InputError(f"{what} covers no valid node of terrain {terrain.name!r} (nodes x {x.min():g}.."
                         f"{x.max():g} m, y {y.min():g}..{y.max():g} m, spacing {terrain.cell_size_m:g} m)")
    field = _field(terrain, name)
    field[covered] = values[covered] if np.ndim(values) else values
    if name == RELEASE_DEPTH:
        share = _field(terrain, RELEASE_COVER, units="-")
        share[covered] = cover[covered] if cover is not None else 1.0
    return field


def release_point(terrain, x_m: float, y_m: float, thickness_m: float, radius_m: float | None = None,
                  *, field: str = RELEASE_DEPTH) -> np.ndarray:
    """Release at the node nearest to ``(x_m, y_m)``, or at all nodes within ``radius_m`` of it.

    Parameters
    ----------
    terrain : Terrain
        Terrain to release on.
    x_m, y_m : float
        Release point (m).
    thickness_m : float
        Slope-normal thickness (m), >= 0.
    radius_m : float, optional
        Disc radius (m), > 0; None: the single nearest node (which must lie within half a cell).
    field : str
        Node field to write.

    Returns
    -------
    ndarray
        The field at nodes.
    """
    owner = "release_point"
    x0 = as_finite(owner, "x_m", x_m)
    y0 = as_finite(owner, "y_m", y_m)
    h = as_non_negative(owner, "thickness_m", thickness_m)
    x, y = terrain.node_xy()
    d2 = (x - x0) ** 2 + (y - y0) ** 2
    if radius_m is None:
        nearest = int(np.argmin(d2))
        half = 0.5 * terrain.cell_size_m * (1.0 + 1e-9)
        if abs(x[nearest] - x0) > half or abs(y[nearest] - y0) > half:
            raise InputError(f"{owner}: point ({x0:g}, {y0:g}) m is outside terrain {terrain.name!r} "
                             f"(nodes x {x.min():g}..{x.max():g} m, y {y.min():g}..{y.max():g} m)")
        covered = np.zeros(x.size, dtype=bool)
        covered[nearest] = True
        what = f"{owner} at ({x0:g}, {y0:g}) m (nearest node {nearest})"
    else:
        r = as_positive(owner, "radius_m", radius_m)
        covered = d2 <= r * r
        what = f"{owner} disc of radius_m={r:g} at ({x0:g}, {y0:g}) m"
    return _set(terrain, field, covered, h, what)


def release_rectangle(terrain, xmin_m: float, xmax_m: float, ymin_m: float, ymax_m: float,
                      thickness_m: float, *, field: str = RELEASE_DEPTH) -> np.ndarray:
    r"""Release over the rectangle ``[xmin, xmax] x [ymin, ymax]``, by the share of each node's cell it covers.

    A node stands for the cell of one spacing ``dx`` around it. Each node gets the thickness times the
    covered fraction of its cell, :math:`f = f_x f_y` with
    :math:`f_x = \mathrm{clip}(\min(x + dx/2, x_{max}) - \max(x - dx/2, x_{min}), 0, dx) / dx`, and
    ``snow__release_cover`` holds ``f``. So the released area :math:`\sum f\,dx^2` and the volume are
    the rectangle's exactly (within the grid) and the centroid is its centre: a 40 m x 40 m rectangle
    with edges on the nodes of a 10 m grid covers 1600 m² (3 x 3 whole cells, 12 half cells on the
    edges, 4 quarter cells at the corners), where counting every node inside with a whole cell gave
    5 x 5 cells, 2500 m².

    Parameters
    ----------
    terrain : Terrain
        Terrain to release on.
    xmin_m, xmax_m, ymin_m, ymax_m : float
        Rectangle (m), ``xmin < xmax`` and ``ymin < ymax``.
    thickness_m : float
        Slope-normal thickness (m), >= 0.
    field : str
        Node field to write.

    Returns
    -------
    ndarray
        The field at nodes.
    """
    owner = "release_rectangle"
    x0, x1 = as_finite(owner, "xmin_m", xmin_m), as_finite(owner, "xmax_m", xmax_m)
    y0, y1 = as_finite(owner, "ymin_m", ymin_m), as_finite(owner, "ymax_m", ymax_m)
    if not x0 < x1:
        raise InputError(f"{owner}: xmin_m={xmin_m!r} must be < xmax_m={xmax_m!r}")
    if not y0 < y1:
        raise InputError(f"{owner}: ymin_m={ymin_m!r} must be < ymax_m={ymax_m!r}")
    h = as_non_negative(owner, "thickness_m", thickness_m)
    x, y = terrain.node_xy()
    dx = terrain.cell_size_m
    cover = _covered_share(x, x0, x1, dx) * _covered_share(y, y0, y1, dx)
    covered = cover > COVER_TOLERANCE
    return _set(terrain, field, covered, h * cover, f"{owner} x {x0:g}..{x1:g} m, y {y0:g}..{y1:g} m",
                cover=cover)


def _covered_share(u: np.ndarray, lo: float, hi: float, dx: float) -> np.ndarray:
    """Share of each cell ``[u - dx/2, u + dx/2]`` inside ``[lo, hi]`` (0 to 1)."""
    return np.clip(np.minimum(u + 0.5 * dx, hi) - np.maximum(u - 0.5 * dx, lo), 0.0, dx) / dx


def rasterize_polygons(terrain, path: str | os.PathLike, field_name: str, attribute: str = "thickness",
                       value: float | None = None) -> np.ndarray:
    """Rasterise the polygons of a shapefile or GeoJSON file into a node field.

    Each polygon's value is its ``attribute`` unless ``value`` overrides it for all polygons. Where
    polygons overlap, the later record wins.

    Parameters
    ----------
    terrain : Terrain
        Terrain whose node raster receives the polygons.
    path : path-like
        ``.shp`` (with ``.dbf``, optional ``.prj``) or ``.geojson``/``.json`` file.
    field_name : str
        Node field to write (e.g. ``snow__erodible_depth``).
    attribute : str
        Attribute holding the value (matched exactly, else case-insensitively).
    value : float, optional
        Value for every polygon (>= 0), overriding the attribute.

    Returns
    -------
    ndarray
        The field at nodes.
    """
    path = Path(path)
    features, crs = read_polygons(path)
    if not features:
        raise InputError(f"polygon file {path} contains no polygon")
    if crs is not None and terrain.crs is None:  # a DEM without CRS takes the release's .prj (avaKot)
        check_metric_crs(crs, f"polygon file {path}")
        terrain.assign_crs(crs)
    if not crs_match(crs, terrain.crs):
        raise InputError(f"polygon file {path}: CRS {crs.to_string()!r} differs from the CRS "
                         f"{terrain.crs.to_string()!r} of terrain {terrain.name!r}; reproject one of them")
    if value is None:
        values = np.array([_attribute_value(path, f, attribute) for f in features])
    else:
        values = np.full(len(features), as_non_negative("rasterize_polygons", "value", value))
    index = _rasterize_index(path, [f.geometry for f in features], terrain)
    per_node = np.concatenate([[0.0], values])[index]
    return _set(terrain, field_name, index > 0, per_node, f"polygon file {path}")


def release_polygons(terrain, path: str | os.PathLike, thickness_m: float | None = None,
                     attribute: str = "thickness") -> np.ndarray:
    """Release from polygons (AvaFrame ``Inputs/REL/*.shp`` or GeoJSON) into ``snow__release_depth``.

    The thickness of each polygon is its ``attribute`` (AvaFrame: ``thickness``, m, slope-normal)
    unless ``thickness_m`` overrides it. See :func:`rasterize_polygons`.
    """
    if thickness_m is not None:
        thickness_m = as_non_negative("release_polygons", "thickness_m", thickness_m)
    return rasterize_polygons(terrain, path, RELEASE_DEPTH, attribute, thickness_m)


def _attribute_value(path: Path, feature, attribute: str) -> float:
    props = feature.properties
    key = attribute if attribute in props else next((k for k in props if k.lower() == attribute.lower()), None)
    if key is None:
        raise InputError(f"polygon file {path}: attribute {attribute!r} is missing (available: "
                         f"{sorted(props)}); add it or pass the value explicitly")
    raw = props[key]
    try:
        out = float(raw)
    except (TypeError, ValueError):
        out = float("nan")
    if not np.isfinite(out) or out < 0.0:
        raise InputError(f"polygon file {path}: record {feature.index} has {attribute}={raw!r}; expected a "
                         "finite number >= 0")
    return out


def _rasterize_index(path: Path, geometries: list[dict], terrain) -> np.ndarray:
    """Node array of 1-based polygon indices (0 = outside every polygon)."""
    shapes = [(g, k + 1) for k, g in enumerate(geometries)]
    try:
        raster = rasterize(shapes, out_shape=terrain.shape, transform=terrain.transform, fill=0,
                           all_touched=False, dtype="int32")
    except ValueError as exc:
        raise InputError(f"polygon file {path}: geometries cannot be rasterised: {exc}") from None
    return raster_to_nodes(raster)


# -- summary ------------------------------------------------------------------------------------------
class ReleaseSummary(NamedTuple):
    """Size of a release.

    Attributes
    ----------
    node_count : int
        Number of released nodes (thickness > 0).
    area_m2 : float
        Horizontal (projected) area: ``Σ cover dx²`` of the covered cell shares
        (``snow__release_cover``), ``node_count dx²`` for fields without them.
    volume_m3 : float
        ``Σ h dx² / cos θ`` (h slope-normal).
    mass_kg : float
        ``density × volume``.
    density_kg_m3 : float
        Snow density used for the mass.
    centroid_x_m, centroid_y_m : float
        Mass-weighted centroid of the released nodes.
    max_thickness_m : float
        Largest thickness.
    """

    node_count: int
    area_m2: float
    volume_m3: float
    mass_kg: float
    density_kg_m3: float
    centroid_x_m: float
    centroid_y_m: float
    max_thickness_m: float


def release_summary(terrain, field: str = RELEASE_DEPTH, density_kg_m3: float = 200.0) -> ReleaseSummary:
    r"""Area, volume, mass and centroid of the release in node field ``field``.

    cos θ comes from the terrain's surface evaluator at the nodes (the exact formula for analytic
    terrains, the bicubic sampler for DEMs); at nodes where the evaluator reports nodata it falls back to
    finite differences of the valid neighbouring nodes.

    Examples
    --------
    >>> from dem_terrains import InclinedPlane, Terrain
    >>> t = Terrain.from_analytic(InclinedPlane(length_m=100, width_m=100, slope_deg=45, spacing_m=10))
    >>> _ = release_rectangle(t, 20, 40, -10, 10, thickness_m=1.0)
    >>> s = release_summary(t)
    >>> s.node_count, s.area_m2, round(s.volume_m3, 6)
    (9, 400.0, 565.685425)

    The area is :math:`\sum c\,dx^2` with ``c`` the cell share of ``snow__release_cover`` when the
    field is ``snow__release_depth`` (a 20 m x 20 m rectangle on nodes: 400 m² from 9 nodes), else the
    number of released nodes times :math:`dx^2`.
    """
    rho = as_positive("release_summary", "density_kg_m3", density_kg_m3)
    h = terrain.node_values(field)
    released = (h > 0.0) & ~terrain.nodata_mask
    if not released.any():
        raise InputError(f"release_summary: field {field!r} of terrain {terrain.name!r} has no node with "
                         "thickness > 0")
    nodes = np.flatnonzero(released)
    x, y = terrain.node_xy()
    inv_cos = _inverse_cos_slope(terrain, nodes)
    dx2 = terrain.cell_size_m ** 2
    vol = h[nodes] * dx2 * inv_cos
    volume = float(vol.sum())
    at_node = terrain.grid.at_node
    cover = at_node[RELEASE_COVER] if field == RELEASE_DEPTH and RELEASE_COVER in at_node else None
    area = float(cover[nodes].sum() * dx2) if cover is not None else float(nodes.size * dx2)
    return ReleaseSummary(
        node_count=int(nodes.size), area_m2=area, volume_m3=volume, mass_kg=rho * volume,
        density_kg_m3=rho, centroid_x_m=float(np.dot(vol, x[nodes]) / volume),
        centroid_y_m=float(np.dot(vol, y[nodes]) / volume), max_thickness_m=float(h[nodes].max()))


def _inverse_cos_slope(terrain, nodes: np.ndarray) -> np.ndarray:
    """``sqrt(1 + zx² + zy²)`` at ``nodes``: evaluator, else finite differences of valid neighbours."""
    x, y = terrain.node_xy()
    sample = terrain.surface.evaluate(x[nodes], y[nodes])
    zx, zy = sample.zx.copy(), sample.zy.copy()
    bad = sample.status != STATUS_OK
    if bad.any():
        zx[bad], zy[bad] = _finite_difference_gradient(terrain, nodes[bad])
    return np.sqrt(1.0 + zx * zx + zy * zy)


def _finite_difference_gradient(terrain, nodes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Central (else one-sided, else zero) differences of the node elevations, skipping NaN neighbours."""
    nrows, ncols = terrain.shape
    z = terrain.elevation.reshape(nrows, ncols)
    rows, cols = np.divmod(nodes, ncols)
    dx = terrain.cell_size_m

    def diff(r_lo, c_lo, r_hi, c_hi):
        def at(r, c):
            ok = (r >= 0) & (r < nrows) & (c >= 0) & (c < ncols)
            out = np.full(r.shape, np.nan)
            out[ok] = z[r[ok], c[ok]]
            return out

        lo, mid, hi = at(r_lo, c_lo), z[rows, cols], at(r_hi, c_hi)
        central = (hi - lo) / (2.0 * dx)
        forward = (hi - mid) / dx
        backward = (mid - lo) / dx
        out = np.where(np.isfinite(central), central, np.where(np.isfinite(forward), forward, backward))
        return np.where(np.isfinite(out), out, 0.0)

    zx = diff(rows, cols - 1, rows, cols + 1)
    zy = diff(rows - 1, cols, rows + 1, cols)
    return zx, zy
