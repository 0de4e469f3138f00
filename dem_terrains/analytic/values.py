"""Landlab ``values``-style helpers: add an analytic surface to a grid field.

Each helper has the signature ``(grid, name="topographic__elevation", at="node", where=None, **params)``
(as Landlab's ``landlab.values`` synthetic-field helpers): it evaluates the surface at the grid elements,
*adds* it to the field ``name`` (created with zeros if missing) where ``where`` is True, and returns the
field, so helpers compose (e.g. a valley plus a flat offset). Extent keywords (``length_m``, ``width_m``,
``xmin_m``, ``ymin_m``, ``spacing_m``) default to the grid's node extent and spacing.
"""

from __future__ import annotations

import numpy as np

from dem_terrains.analytic.bowl import Bowl
from dem_terrains.analytic.flat import Flat
from dem_terrains.analytic.hockey_stick import HockeyStick
from dem_terrains.analytic.inclined_plane import InclinedPlane
from dem_terrains.analytic.parabola import Parabola
from dem_terrains.analytic.parabolic_valley import ParabolicValley
from dem_terrains.errors import InputError
from dem_terrains.surface import STATUS_OK

_LOCATIONS = ("node", "cell")


def _coordinates(grid, at: str) -> tuple[np.ndarray, np.ndarray]:
    if at not in _LOCATIONS:
        raise InputError(f"add_surface: at={at!r} is not allowed; expected one of {_LOCATIONS}")
    return np.asarray(getattr(grid, f"x_of_{at}"), float), np.asarray(getattr(grid, f"y_of_{at}"), float)


def add_surface(grid, surface, name: str = "topographic__elevation", at: str = "node", where=None):
    """Add ``surface`` evaluated at the ``at`` elements of ``grid`` to the field ``name``.

    Parameters
    ----------
    grid : landlab.ModelGrid
        Any Landlab grid.
    surface : SurfaceEvaluator
        Analytic surface (or sampler).
    name : str
        Field name; created with zeros if missing.
    at : {"node", "cell"}
        Grid element.
    where : array_like of bool, optional
        Elements to change (default: all).

    Returns
    -------
    ndarray
        The field (the same array as ``grid.at_<at>[name]``).
    """
    x, y = _coordinates(grid, at)
    field = grid.add_zeros(name, at=at, clobber=False) if name not in grid[at] else grid[at][name]
    mask = np.ones(x.shape, bool) if where is None else np.broadcast_to(np.asarray(where, bool), x.shape)
    sample = surface.evaluate(x[mask], y[mask])
    if np.any(sample.status != STATUS_OK):
        raise InputError(f"add_surface: {surface!r} does not cover every {at} of the grid "
                         f"(grid x {x.min():g}..{x.max():g}, y {y.min():g}..{y.max():g}; surface bounds "
                         f"{surface.bounds}); enlarge the surface or pass where=")
    field[mask] += sample.z
    return field


def _grid_extent(grid) -> dict:
    x = np.asarray(grid.x_of_node, float)
    y = np.asarray(grid.y_of_node, float)
    return dict(xmin_m=float(x.min()), ymin_m=float(y.min()), length_m=float(x.max() - x.min()),
                width_m=float(y.max() - y.min()), spacing_m=float(grid.dx))


def _with_extent(grid, params: dict, runout_key: str | None = None) -> dict:
    out = _grid_extent(grid)
    if runout_key is not None and runout_key in params:
        out["length_m"] -= float(params[runout_key])
    out.update(params)
    return out


def add_flat(grid, name="topographic__elevation", at="node", where=None, **params):
    """Add a :class:`Flat` surface (``z_m``) to ``grid``; see :func:`add_surface`."""
    return add_surface(grid, Flat(**_with_extent(grid, params)), name, at, where)


def add_inclined_plane(grid, name="topographic__elevation", at="node", where=None, **params):
    """Add an :class:`InclinedPlane` to ``grid``; see :func:`add_surface`."""
    surface = InclinedPlane(**_with_extent(grid, params, "runout_length_m"))
    return add_surface(grid, surface, name, at, where)


def add_parabolic_valley(grid, name="topographic__elevation", at="node", where=None, **params):
    """Add a :class:`ParabolicValley` (paper eq. 6) to ``grid``; see :func:`add_surface`.

    Examples
    --------
    >>> from landlab import RasterModelGrid
    >>> grid = RasterModelGrid((31, 51), xy_spacing=10.0)
    >>> z = add_parabolic_valley(grid, slope_deg=30.0, curvature_per_m=0.04)
    >>> round(float(z[0]), 3), round(float(z[15 * 51]), 3)  # lower-left corner, valley line at x = 0
    (738.675, 288.675)
    """
    surface = ParabolicValley(**_with_extent(grid, params, "runout_length_m"))
    return add_surface(grid, surface, name, at, where)


def add_parabola(grid, name="topographic__elevation", at="node", where=None, **params):
    """Add an AvaFrame :class:`Parabola` to ``grid``; see :func:`add_surface`."""
    return add_surface(grid, Parabola(**_with_extent(grid, params)), name, at, where)


def add_hockey_stick(grid, name="topographic__elevation", at="node", where=None, **params):
    """Add an AvaFrame :class:`HockeyStick` to ``grid``; see :func:`add_surface`."""
    return add_surface(grid, HockeyStick(**_with_extent(grid, params)), name, at, where)


def add_bowl(grid, name="topographic__elevation", at="node", where=None, **params):
    """Add an AvaFrame :class:`Bowl` to ``grid``; see :func:`add_surface`.

    The bowl's centre defaults to the grid centre.
    """
    extent = _with_extent(grid, params)
    extent.setdefault("centre_x_m", extent["xmin_m"] + 0.5 * extent["length_m"])
    extent.setdefault("centre_y_m", extent["ymin_m"] + 0.5 * extent["width_m"])
    return add_surface(grid, Bowl(**extent), name, at, where)
