"""Compile-time dispatch of the effect slots and of the terrain kernel.

The kernels carry two small integers that numba sees as *literal* types, so that each combination
compiles its own specialisation and that specialisation is cached on disk (a function object passed
as an argument would specialise too, but its type is keyed by object identity and the on-disk cache
would never hit across processes):

* ``ecode``: a bit mask of the active effects (bit ``i`` = the i-th effect of the registry, see
  :func:`effect_mask`) plus :data:`COUNTING_BIT` for the counting build. At typing time every slot
  call (:func:`slot_friction`, ...) resolves to the function of the active effect that fills the slot,
  or to its no-op (:mod:`runout.pointmass.slots`). No branch on effects is left in the machine code.
* ``tcode``: the index of a known terrain kernel in :data:`TERRAIN_KERNELS` (analytic formulas and the
  bicubic DEM kernels of ``dem_terrains``: the reference on the node table, code 0, and the cell
  coefficient kernel of ``BicubicSampler.fast_evaluator``, code 7, which the model uses); any other
  evaluator kernel (docs/CONTRACTS.md protocol) may be passed itself and is specialised the same way
  (compiled once per process).

:func:`resolve_slot` is the same resolution in Python: the model exposes the exact functions compiled
into its step (:meth:`runout.pointmass.model.PointMassModel.slot_functions`).
"""

from __future__ import annotations

from numba import carray
from numba.core import types
from numba.core.errors import TypingError
from numba.extending import intrinsic, overload

from dem_terrains.analytic.bowl import bowl_kernel
from dem_terrains.analytic.flat import flat_kernel
from dem_terrains.analytic.hockey_stick import hockey_stick_kernel
from dem_terrains.analytic.inclined_plane import inclined_plane_kernel
from dem_terrains.analytic.parabola import parabola_kernel
from dem_terrains.analytic.parabolic_valley import parabolic_valley_kernel
from dem_terrains.sampler import INLINE_BODIES, bicubic_coeff_kernel, bicubic_kernel
from runout.pointmass.slots import NOOPS

#: Terrain kernels with a stable code (their index); keep the order, append new ones at the end.
TERRAIN_KERNELS = (bicubic_kernel, flat_kernel, inclined_plane_kernel, parabolic_valley_kernel,
                   parabola_kernel, hockey_stick_kernel, bowl_kernel, bicubic_coeff_kernel)

#: Terrain kernels that read their ``table`` (DEM samplers); the others get an empty tuple
TABLE_KERNELS = (bicubic_kernel, bicubic_coeff_kernel)

#: ``ecode`` bit selecting the counting variants of the effect functions
COUNTING_BIT = 1 << 20


def uses_table(kernel) -> bool:
    """Whether a terrain kernel reads its table (a DEM sampler), so that the model must pass it."""
    return any(known is kernel for known in TABLE_KERNELS)


def terrain_code(kernel):
    """The literal code of a terrain kernel, or the kernel itself if it is not a known one."""
    for i, known in enumerate(TERRAIN_KERNELS):
        if known is kernel:
            return i
    return kernel


def effect_mask(names, counting: bool = False) -> int:
    """``ecode`` of a set of effect names (registry order fixes the bits)."""
    from runout.pointmass.effects import EFFECTS

    known = EFFECTS.names()
    mask = 0
    for name in names:
        mask |= 1 << known.index(name)
    return mask | (COUNTING_BIT if counting else 0)


def resolve_slot(slot: str, ecode: int):
    """The njit function that fills ``slot`` for the effect mask ``ecode``."""
    from runout.pointmass.counting import COUNTING
    from runout.pointmass.effects import EFFECTS

    chosen = NOOPS[slot]
    for i, name in enumerate(EFFECTS.names()):
        if ecode & (1 << i):
            fills = EFFECTS.spec(name).factory.SLOTS
            if slot in fills:
                chosen = fills[slot]
    if ecode & COUNTING_BIT:
        chosen = COUNTING.get(chosen, chosen)
    return chosen


def counter_row(ecode, cnt2, m):
    """The counter row of member ``m`` in the counting build, else the integer 0 (numba only)."""
    raise NotImplementedError("numba-only dispatch")


@overload(counter_row, jit_options={"cache": True})
def _ol_counter_row(ecode, cnt2, m):
    if _literal(ecode, "ecode") & COUNTING_BIT:
        def row(ecode, cnt2, m):
            return cnt2[m]
        return row

    def zero(ecode, cnt2, m):
        return 0
    return zero


@intrinsic
def _data_pointer(typingctx, arr):
    """The data pointer of an array as ``CPointer(dtype)`` (numba only)."""
    sig = types.CPointer(arr.dtype)(arr)

    def codegen(context, builder, signature, args):
        return context.make_array(arr)(context, builder, value=args[0]).data
    return sig, codegen


def table_view(tb):
    """The 2-D terrain table as the scalars ``(data pointer, rows, columns)`` (numba only).

    An array passed down the (not inlined) calls of a step costs reference-count calls on entry and
    exit of every call (no-ops for a meminfo-less ``numba.carray`` view, but still calls, which spill
    the floating-point registers around them). The pointer triple crosses calls as three plain
    scalars; :func:`terrain` rebuilds a ``carray`` view right at the kernel (inlined into the step, see
    :func:`terrain_inline`). The caller keeps the table alive for the duration of the kernel call.
    Tuples (the empty table of analytic terrains) pass through.
    """
    raise NotImplementedError("numba-only dispatch")


@overload(table_view, jit_options={"cache": True})
def _ol_table_view(tb):
    if isinstance(tb, types.Array) and tb.ndim == 2:
        def view(tb):
            return _data_pointer(tb), tb.shape[0], tb.shape[1]
        return view

    def same(tb):
        return tb
    return same


def _literal(code, what):
    if not isinstance(code, types.IntegerLiteral):
        raise TypingError(f"{what} must be a literal integer (got {code})")
    return code.literal_value


def terrain(tcode, fp, tb, x, y):
    """Evaluate the terrain ``tcode`` at (x, y) (numba only); ``tb``: a table, or a :func:`table_view`."""
    raise NotImplementedError("numba-only dispatch")


def terrain_inline(tcode, fp, tb, x, y):
    """:func:`terrain` inlined into the caller's numba IR (numba only; used once, in the step's right-hand side).

    A kernel with an inlinable body (``dem_terrains.sampler.INLINE_BODIES``) is inlined with it, so the
    DEM evaluation costs no call. Only the right-hand side uses it: inlining into every caller would
    lengthen the compile of every kernel specialisation.
    """
    raise NotImplementedError("numba-only dispatch")


def _is_view(tb):
    return isinstance(tb, types.BaseTuple) and len(tb) == 3 and isinstance(tb[0], types.CPointer)


@overload(terrain, jit_options={"cache": True})
def _ol_terrain(tcode, fp, tb, x, y):
    return _terrain_impl(tcode, fp, tb, x, y)


@overload(terrain_inline, inline="always", jit_options={"cache": True})
def _ol_terrain_inline(tcode, fp, tb, x, y):
    return _terrain_impl(tcode, fp, tb, x, y)


def _terrain_impl(tcode, fp, tb, x, y):
    if isinstance(tcode, types.Dispatcher):
        if _is_view(tb):
            def call_view(tcode, fp, tb, x, y):
                return tcode(fp, carray(tb[0], (tb[1], tb[2])), x, y)
            return call_view

        def call(tcode, fp, tb, x, y):
            return tcode(fp, tb, x, y)
        return call
    kernel = TERRAIN_KERNELS[_literal(tcode, "tcode")]
    kernel = INLINE_BODIES.get(kernel, kernel)
    if _is_view(tb):
        def impl_view(tcode, fp, tb, x, y):
            return kernel(fp, carray(tb[0], (tb[1], tb[2])), x, y)
        return impl_view

    def impl(tcode, fp, tb, x, y):
        return kernel(fp, tb, x, y)
    return impl



def slot_friction(ecode, cnt, prm, n_per_mass):
    raise NotImplementedError("numba-only dispatch")


def slot_static_hold(ecode, cnt, prm, gradient):
    raise NotImplementedError("numba-only dispatch")


def slot_normal_force(ecode, cnt, prm, q_curv, w_norm):
    raise NotImplementedError("numba-only dispatch")


def slot_viscous_drag(ecode, cnt, prm, mass):
    raise NotImplementedError("numba-only dispatch")


def slot_turbulent_drag(ecode, cnt, prm, mass):
    raise NotImplementedError("numba-only dispatch")


def slot_entrainment(ecode, cnt, prm, speed, mass):
    raise NotImplementedError("numba-only dispatch")


def slot_branch_due(ecode, cnt, prm, depth, ds_since):
    raise NotImplementedError("numba-only dispatch")


def slot_lateral_speed(ecode, cnt, prm, speed, mass, w_norm):
    raise NotImplementedError("numba-only dispatch")


@overload(slot_friction, jit_options={"cache": True})
def _ol_friction(ecode, cnt, prm, n_per_mass):
    fn = resolve_slot("friction", _literal(ecode, "ecode"))

    def impl(ecode, cnt, prm, n_per_mass):
        return fn(cnt, prm, n_per_mass)
    return impl


@overload(slot_static_hold, jit_options={"cache": True})
def _ol_static_hold(ecode, cnt, prm, gradient):
    fn = resolve_slot("static_hold", _literal(ecode, "ecode"))

    def impl(ecode, cnt, prm, gradient):
        return fn(cnt, prm, gradient)
    return impl


@overload(slot_normal_force, jit_options={"cache": True})
def _ol_normal_force(ecode, cnt, prm, q_curv, w_norm):
    fn = resolve_slot("normal_force", _literal(ecode, "ecode"))

    def impl(ecode, cnt, prm, q_curv, w_norm):
        return fn(cnt, prm, q_curv, w_norm)
    return impl


@overload(slot_viscous_drag, jit_options={"cache": True})
def _ol_viscous_drag(ecode, cnt, prm, mass):
    fn = resolve_slot("viscous_drag", _literal(ecode, "ecode"))

    def impl(ecode, cnt, prm, mass):
        return fn(cnt, prm, mass)
    return impl


@overload(slot_turbulent_drag, jit_options={"cache": True})
def _ol_turbulent_drag(ecode, cnt, prm, mass):
    fn = resolve_slot("turbulent_drag", _literal(ecode, "ecode"))

    def impl(ecode, cnt, prm, mass):
        return fn(cnt, prm, mass)
    return impl


@overload(slot_entrainment, jit_options={"cache": True})
def _ol_entrainment(ecode, cnt, prm, speed, mass):
    fn = resolve_slot("entrainment", _literal(ecode, "ecode"))

    def impl(ecode, cnt, prm, speed, mass):
        return fn(cnt, prm, speed, mass)
    return impl


@overload(slot_branch_due, jit_options={"cache": True})
def _ol_branch_due(ecode, cnt, prm, depth, ds_since):
    fn = resolve_slot("branch_due", _literal(ecode, "ecode"))

    def impl(ecode, cnt, prm, depth, ds_since):
        return fn(cnt, prm, depth, ds_since)
    return impl


@overload(slot_lateral_speed, jit_options={"cache": True})
def _ol_lateral_speed(ecode, cnt, prm, speed, mass, w_norm):
    fn = resolve_slot("lateral_speed", _literal(ecode, "ecode"))

    def impl(ecode, cnt, prm, speed, mass, w_norm):
        return fn(cnt, prm, speed, mass, w_norm)
    return impl
