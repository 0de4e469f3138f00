"""The terrain surfaces the point-mass kernel knows, chosen per run by a code (no specialisation).

The kernel gets the terrain as one tuple ``ter = (tcode, fp, tb)``: the code of its surface kernel (the
index in :data:`TERRAIN_KERNELS`), the member's surface parameters ``fp`` (1-D float64) and the surface's
table ``tb``: the DEM sampler's coefficients (2-D float64), or None for an analytic surface.
:func:`surface_inline` evaluates it: numba compiles it for one of the two families, from the type of
``tb`` (the DEM sampler's body, inlined, ``dem_terrains.sampler.INLINE_BODIES``; or a branch on the
code over the analytic kernels), so one compiled kernel serves every analytic surface and another the
DEMs, and neither carries the other's code (measured: the DEM body and the analytic kernels in every
kernel cost ~1.5 s of CPU each on a cold cache). Every surface kernel returns
``(z, z_x, z_y, z_xx, z_xy, z_yy, status)`` (protocol of :mod:`dem_terrains.surface`).

A new analytic surface: append its kernel to :data:`TERRAIN_KERNELS` and a branch to
:func:`analytic_surface` (codes are positions: keep the order).
"""

from __future__ import annotations

import numba
from numba import njit, types
from numba.extending import overload

from dem_terrains.analytic.bowl import bowl_kernel
from dem_terrains.analytic.flat import flat_kernel
from dem_terrains.analytic.hockey_stick import hockey_stick_kernel
from dem_terrains.analytic.inclined_plane import inclined_plane_kernel
from dem_terrains.analytic.parabola import parabola_kernel
from dem_terrains.analytic.parabolic_valley import parabolic_valley_kernel
from dem_terrains.sampler import INLINE_BODIES, bicubic_coeff_kernel, bicubic_kernel

#: Terrain kernels with a stable code (their index); keep the order, append new ones at the end. Code 0
#: (:data:`RETIRED_KERNELS`: the sampler's node-table ``bicubic_kernel``) is retired: a DEM runs on the
#: sampler's cell coefficient table (code 7, ``BicubicSampler.fast_evaluator``), and a branch for code 0
#: compiled the reference sampler into every kernel (~2-3 s of CPU) that no run used.
TERRAIN_KERNELS = (None, flat_kernel, inclined_plane_kernel, parabolic_valley_kernel,
                   parabola_kernel, hockey_stick_kernel, bowl_kernel, bicubic_coeff_kernel)

#: kernels that once had a code: refused by :func:`terrain_code` (the model asks for ``fast_evaluator``)
RETIRED_KERNELS = (bicubic_kernel,)

#: Terrain kernels that read their ``table`` (DEM samplers); the others get :data:`NO_TABLE`
TABLE_KERNELS = (bicubic_coeff_kernel,)

T_RETIRED, T_FLAT, T_PLANE, T_VALLEY, T_PARABOLA, T_HOCKEY, T_BOWL, T_COEFF = range(8)

_coeff_body = INLINE_BODIES[bicubic_coeff_kernel]


def no_table() -> None:
    """The table of an analytic surface: None (its kernels do not read it; it selects the family)."""
    return None


def uses_table(kernel) -> bool:
    """Whether a terrain kernel reads its table (a DEM sampler), so that the model must pass it."""
    return any(known is kernel for known in TABLE_KERNELS)


def terrain_code(kernel) -> int | None:
    """The code of a terrain kernel, or None if the point-mass model does not know it."""
    for i, known in enumerate(TERRAIN_KERNELS):
        if known is not None and known is kernel:
            return i
    return None


@njit(types.CPointer(types.float64)(types.CPointer(types.float64)), cache=True)
def data_pointer(data):
    """The data pointer of an array (``array.ctypes`` converts to it when this is called from a kernel)."""
    return data


def table_view(table):
    """The surface table as the kernel passes it down the step: a view without a reference count.

    An array that crosses a call numba does not inline has its reference count raised and lowered by
    the callee (two atomic updates of one shared counter per call, and cache-line traffic between the
    threads of an ensemble; measured: ~15 % of a step). The compiled form (:func:`_table_view_impl`) is
    ``numba.carray`` over the table's data: the same type (C-contiguous float64, 2-D) and the same
    values, with no memory owner to count. It borrows ``table``: the caller keeps ``table`` alive while
    the view is used (the drivers hold it in their ``inputs`` for the whole call). As plain Python (the
    traced runs of :mod:`runout.accuracy.effect_probes`) it is the table itself.
    """
    return table


@overload(table_view)
def _table_view_impl(table):
    if isinstance(table, types.NoneType):
        return lambda table: None
    def impl(table):
        return numba.carray(data_pointer(table.ctypes), table.shape)
    return impl


@njit(cache=True, inline="always", error_model="numpy")
def analytic_surface(tcode, fp, tb, x, y):
    """The analytic surface of code ``tcode`` at (x, y) (``tb`` is None: the kernels do not read it)."""
    if tcode == T_VALLEY:
        return parabolic_valley_kernel(fp, tb, x, y)
    if tcode == T_PLANE:
        return inclined_plane_kernel(fp, tb, x, y)
    if tcode == T_FLAT:
        return flat_kernel(fp, tb, x, y)
    if tcode == T_PARABOLA:
        return parabola_kernel(fp, tb, x, y)
    if tcode == T_HOCKEY:
        return hockey_stick_kernel(fp, tb, x, y)
    return bowl_kernel(fp, tb, x, y)


def surface_inline(ter, x, y):
    """The surface ``ter = (tcode, fp, tb)`` at (x, y), inlined into the caller (the step's right-hand side).

    Compiled (:func:`_surface_inline_impl`): the code of the family ``tb`` selects (None: analytic,
    else the DEM's coefficient table), chosen when numba types the call. As plain Python (the traced
    runs) the same choice at run time.
    """
    tcode, fp, tb = ter
    if tb is None:
        return analytic_surface(tcode, fp, tb, x, y)
    return _coeff_body(fp, tb, x, y)


@overload(surface_inline, inline="always")
def _surface_inline_impl(ter, x, y):
    if isinstance(ter[2], types.NoneType):
        def analytic(ter, x, y):
            tcode, fp, tb = ter
            return analytic_surface(tcode, fp, tb, x, y)
        return analytic

    def dem(ter, x, y):
        tcode, fp, tb = ter
        return _coeff_body(fp, tb, x, y)
    return dem


@njit(cache=True, error_model="numpy")
def surface_at(ter, x, y):
    """The surface ``ter`` at (x, y) (a call; used outside the right-hand side)."""
    return surface_inline(ter, x, y)
