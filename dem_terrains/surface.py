"""The surface evaluator protocol: a numba scalar kernel and its vectorised, parallel driver.

Every terrain surface, analytic or sampled from a DEM, is described by three attributes
(``docs/CONTRACTS.md``)::

    kernel(fparams, table, x, y) -> (z, zx, zy, zxx, zxy, zyy, status)
    fparams   # 1-D float64 array of scalar parameters
    table     # 2-D float64 array (DEM elevations, or a (1, 1) dummy for analytic surfaces)

``status`` is 0 inside and valid, 1 outside the domain, 2 in or next to nodata. Whenever
``status != 0`` every returned value is NaN, so a caller that forgets to check cannot silently use it.

The vectorised :meth:`SurfaceEvaluator.evaluate` runs the *same* scalar kernel in a ``numba.prange``
loop (:func:`evaluate_points`), so the scalar and vectorised paths agree bit for bit.
"""

from __future__ import annotations

import types
from typing import NamedTuple

import numba
import numpy as np

from dem_terrains.errors import InputError

STATUS_OK = 0
STATUS_OUTSIDE = 1
STATUS_NODATA = 2


class SurfaceSample(NamedTuple):
    """Elevation and its first and second derivatives at a set of points.

    All arrays have the broadcast shape of the query coordinates.

    Attributes
    ----------
    z : ndarray
        Elevation (m).
    zx, zy : ndarray
        Gradient components dz/dx, dz/dy (-).
    zxx, zxy, zyy : ndarray
        Hessian components (1/m).
    status : ndarray of int64
        0 inside and valid, 1 outside the domain, 2 in or next to nodata (values are NaN then).
    """

    z: np.ndarray
    zx: np.ndarray
    zy: np.ndarray
    zxx: np.ndarray
    zxy: np.ndarray
    zyy: np.ndarray
    status: np.ndarray


def _evaluate_points(fparams, table, x, y, out, status):
    """Parallel loop: ``out[:, k], status[k] = kernel(fparams, table, x[k], y[k])``.

    A template: ``kernel`` is a global of each copy :func:`points_loop` makes.
    """
    for k in numba.prange(x.size):
        z, zx, zy, zxx, zxy, zyy, s = kernel(fparams, table, x[k], y[k])  # noqa: F821 (the copy's global)
        out[0, k] = z
        out[1, k] = zx
        out[2, k] = zy
        out[3, k] = zxx
        out[4, k] = zxy
        out[5, k] = zyy
        status[k] = s


_LOOPS: dict = {}


def points_loop(kernel):
    """The compiled parallel loop of :func:`_evaluate_points` for one kernel (made once per process).

    Each kernel gets its own copy of the loop, a function whose global ``kernel`` is that kernel, with a
    name of its own (``_evaluate_points__<module>_<kernel>``), so numba caches each on disk like any
    other function. (A loop that takes the kernel as an argument is specialised on the kernel's
    dispatcher type, which numba cannot cache: it compiled again in every process, ~0.7 s of CPU.)
    """
    loop = _LOOPS.get(kernel)
    if loop is None:
        func = types.FunctionType(_evaluate_points.__code__, {**_evaluate_points.__globals__, "kernel": kernel},
                                  _evaluate_points.__name__)
        py = getattr(kernel, "py_func", kernel)
        tag = f"{py.__module__}.{py.__qualname__}".replace(".", "_").replace("<", "").replace(">", "")
        func.__qualname__ = f"_evaluate_points__{tag}"
        func.__doc__ = _evaluate_points.__doc__
        loop = numba.njit(cache=True, parallel=True)(func)
        _LOOPS[kernel] = loop
    return loop


def evaluate_points(kernel, fparams: np.ndarray, table: np.ndarray, x, y) -> SurfaceSample:
    """Evaluate a surface kernel at many points with a parallel numba loop.

    Parameters
    ----------
    kernel : numba dispatcher
        Scalar kernel ``kernel(fparams, table, x, y) -> (z, zx, zy, zxx, zxy, zyy, status)``.
    fparams : ndarray of shape (P,), float64
        Kernel parameters.
    table : ndarray of shape (R, C), float64
        Kernel table.
    x, y : array_like
        Query coordinates (m); broadcast against each other.

    Returns
    -------
    SurfaceSample
        Arrays of the broadcast shape of ``x`` and ``y``.
    """
    try:
        xb, yb = np.broadcast_arrays(np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64))
    except ValueError as exc:
        raise InputError(f"evaluate: x and y do not broadcast ({exc})") from None
    shape = xb.shape
    xf = np.ascontiguousarray(xb).reshape(-1)
    yf = np.ascontiguousarray(yb).reshape(-1)
    out = np.empty((6, xf.size), dtype=np.float64)
    status = np.empty(xf.size, dtype=np.int64)
    if xf.size:
        points_loop(kernel)(fparams, table, xf, yf, out, status)
    return SurfaceSample(*(row.reshape(shape) for row in out), status.reshape(shape))


class SurfaceEvaluator:
    """Mixin giving the vectorised conveniences on top of ``kernel``, ``fparams`` and ``table``.

    Subclasses set ``kernel``, ``fparams``, ``table``, ``bounds``, ``spacing_m`` and ``name``.
    """

    kernel = None
    fparams: np.ndarray
    table: np.ndarray

    def evaluate(self, x, y) -> SurfaceSample:
        """Elevation, gradient, Hessian and status at points ``(x, y)`` (m), broadcast."""
        return evaluate_points(self.kernel, self.fparams, self.table, x, y)

    def elevation(self, x, y) -> np.ndarray:
        """Elevation z (m) at ``(x, y)``; NaN where the status is not 0."""
        return self.evaluate(x, y).z

    def gradient(self, x, y) -> tuple[np.ndarray, np.ndarray]:
        """Gradient ``(dz/dx, dz/dy)`` at ``(x, y)``; NaN where the status is not 0."""
        s = self.evaluate(x, y)
        return s.zx, s.zy

    def hessian(self, x, y) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Hessian ``(z_xx, z_xy, z_yy)`` (1/m) at ``(x, y)``; NaN where the status is not 0."""
        s = self.evaluate(x, y)
        return s.zxx, s.zxy, s.zyy
