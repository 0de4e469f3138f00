"""Common machinery of the exact analytic surfaces: bounds, parameter layout, grids.

Every analytic surface stores its parameters in one float64 array ``fparams`` laid out as::

    fparams[0:4]  xmin, xmax, ymin, ymax   (m, the rectangular domain, inclusive)
    fparams[4]    tol                      (m, bounds tolerance, 1e-9 of the coordinate scale)
    fparams[5:]   the formula parameters of the family (documented in each module)

and a scalar numba kernel that evaluates the closed-form elevation and its exact first and second
derivatives (see :mod:`dem_terrains.surface` for the protocol). The tolerance keeps grid nodes computed
as ``xmin + i dx`` inside the domain despite rounding.
"""

from __future__ import annotations

import math

from typing import TYPE_CHECKING

import numba
import numpy as np

from dem_terrains._validate import as_finite, as_positive, whole_cells
from dem_terrains.surface import SurfaceEvaluator

if TYPE_CHECKING:  # pragma: no cover
    from landlab import RasterModelGrid

#: Index of the first formula parameter in ``fparams``.
P0 = 5
#: Relative tolerance of the bounds check.
BOUNDS_RTOL = 1e-9

NAN = math.nan


@numba.njit(cache=True, inline="always")
def outside(fparams, x, y):
    """True if ``(x, y)`` lies outside the inclusive bounds of ``fparams`` (NaN is outside)."""
    tol = fparams[4]
    inside = (fparams[0] - tol <= x <= fparams[1] + tol) and (fparams[2] - tol <= y <= fparams[3] + tol)
    return not inside


@numba.njit(cache=True, inline="always")
def outside_result():
    """The kernel result for a point outside the domain: NaN values, status 1."""
    return NAN, NAN, NAN, NAN, NAN, NAN, 1


class AnalyticSurface(SurfaceEvaluator):
    """Base class of the exact analytic surfaces (not instantiated directly).

    Subclasses call :meth:`_setup` from their keyword constructor.

    Attributes
    ----------
    kernel : numba dispatcher
        Scalar kernel ``kernel(fparams, table, x, y)``.
    fparams : ndarray of shape (P,)
        Bounds, tolerance and formula parameters (see the module docstring).
    table : ndarray of shape (1, 1)
        Dummy table (zeros) for the protocol.
    bounds : tuple of float
        ``(xmin, xmax, ymin, ymax)`` in m.
    spacing_m : float
        Default node spacing of :meth:`to_grid`.
    name : str
        Short name of the surface.
    """

    def _setup(self, *, name: str, kernel, xmin_m: float, ymin_m: float, length_m: float, width_m: float,
               spacing_m: float, formula: list[float], settings: dict) -> None:
        owner = type(self).__name__
        xmin = as_finite(owner, "xmin_m", xmin_m)
        ymin = as_finite(owner, "ymin_m", ymin_m)
        length = as_positive(owner, "length_m", length_m)
        width = as_positive(owner, "width_m", width_m)
        dx = as_positive(owner, "spacing_m", spacing_m)
        whole_cells(owner, "length_m", length, dx)
        whole_cells(owner, "width_m", width, dx)
        xmax, ymax = xmin + length, ymin + width
        scale = max(abs(xmin), abs(xmax), abs(ymin), abs(ymax), length, width)
        self._bounds = (xmin, xmax, ymin, ymax)
        self._spacing_m = dx
        self._name = name
        self._kernel = kernel
        self._fparams = np.array([xmin, xmax, ymin, ymax, BOUNDS_RTOL * scale, *formula], dtype=np.float64)
        self._fparams.setflags(write=False)
        self._table = np.zeros((1, 1), dtype=np.float64)
        self._table.setflags(write=False)
        self._settings = dict(settings)

    # -- the evaluator protocol -------------------------------------------------------------------
    @property
    def kernel(self):
        """Scalar numba kernel of the family."""
        return self._kernel

    @property
    def fparams(self) -> np.ndarray:
        """Read-only parameter array (bounds, tolerance, formula parameters)."""
        return self._fparams

    @property
    def table(self) -> np.ndarray:
        """Read-only dummy table of shape (1, 1)."""
        return self._table

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """``(xmin, xmax, ymin, ymax)`` of the domain in m."""
        return self._bounds

    @property
    def spacing_m(self) -> float:
        """Default node spacing (m) of :meth:`to_grid`."""
        return self._spacing_m

    @property
    def name(self) -> str:
        """Short name of the surface."""
        return self._name

    @property
    def settings(self) -> dict:
        """The constructor keywords (a copy), for provenance records."""
        return dict(self._settings)

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self._settings.items())
        return f"{type(self).__name__}({args})"

    # -- grids ------------------------------------------------------------------------------------
    def grid_shape(self, spacing_m: float | None = None) -> tuple[int, int]:
        """``(nrows, ncols)`` of the node grid at ``spacing_m`` (default :attr:`spacing_m`)."""
        owner = f"{type(self).__name__}.to_grid"
        dx = self._spacing_m if spacing_m is None else as_positive(owner, "spacing_m", spacing_m)
        xmin, xmax, ymin, ymax = self._bounds
        ncells_x = whole_cells(owner, "length (x extent)", xmax - xmin, dx)
        ncells_y = whole_cells(owner, "width (y extent)", ymax - ymin, dx)
        return ncells_y + 1, ncells_x + 1

    def to_grid(self, spacing_m: float | None = None) -> RasterModelGrid:
        """Landlab grid of the surface with ``topographic__elevation`` at nodes.

        Nodes lie at ``x = xmin + i dx``, ``y = ymin + j dx`` with ``xy_of_lower_left = (xmin, ymin)``;
        the extent must be a whole number of cells.

        Parameters
        ----------
        spacing_m : float, optional
            Node spacing dx (m); default :attr:`spacing_m`.

        Returns
        -------
        RasterModelGrid
            Grid of shape ``(nrows, ncols)`` with the elevation field.

        Examples
        --------
        >>> from dem_terrains import ParabolicValley
        >>> ParabolicValley().to_grid().shape
        (31, 51)
        """
        nrows, ncols = self.grid_shape(spacing_m)
        dx = self._spacing_m if spacing_m is None else float(spacing_m)
        xmin, xmax, ymin, ymax = self._bounds
        # landlab is imported here, not at the top: it takes 2-8 s, and validating a scene (which reads
        # the analytic surfaces' parameters) must not wait for it (issue 14: errors before heavy imports)
        from landlab import RasterModelGrid

        grid = RasterModelGrid((nrows, ncols), xy_spacing=dx, xy_of_lower_left=(xmin, ymin))
        x = np.minimum(grid.x_of_node, xmax)
        y = np.minimum(grid.y_of_node, ymax)
        grid.add_field("topographic__elevation", self.elevation(x, y), at="node", units="m")
        return grid
