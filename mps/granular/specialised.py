"""The contact stage compiled once per combination of force laws.

For every combination, ``_block_<laws>`` runs :func:`mps.granular.contact.contact_row` (inlined) over
the rows of one block with the law slots bound to module-level functions, ``_colour_<laws>`` runs the
blocks of one colour in parallel, and ``<laws>`` runs the three colours in turn
(:mod:`mps.granular.blocks`: blocks of a colour share no particle, so their rows add their forces
straight to both particles without races, in an order that does not depend on the number of
threads). Binding the laws here, rather than passing them as arguments, lets numba cache every
specialisation on disk (a kernel that takes functions as arguments is compiled again in every process,
and inlining the row straight into a parallel loop miscompiles in numba 0.6x); an absent effect is bound
to its no-op law, which the compiler removes: its cost is nothing.

The key of :data:`CONTACT_KERNELS` is ``(normal, tangential, rolling, twisting)`` law names.
"""

from __future__ import annotations

from numba import njit, prange

from mps.granular.blocks import COLOURS
from mps.granular.contact import contact_row
from mps.granular.laws import (
    normal_hertz,
    normal_linear,
    rolling_jiang,
    rolling_none,
    tangential_coulomb,
    tangential_none,
    twisting_none,
    twisting_spring,
)


@njit(cache=True, error_model="numpy")
def _block_linear_none_none_none(b, bptr, brows, particles, pairs, walls, energy, pp, dt):
    for r in range(bptr[b], bptr[b + 1]):
        contact_row(brows[r], particles, pairs, walls, energy, pp, dt,
                    normal_linear, tangential_none, rolling_none, twisting_none)


@njit(cache=True, parallel=True)
def _colour_linear_none_none_none(colour, bptr, brows, particles, pairs, walls, energy, pp, dt):
    for m in prange((bptr.shape[0] - 1 - colour + COLOURS - 1) // COLOURS):
        _block_linear_none_none_none(colour + COLOURS * m, bptr, brows, particles, pairs, walls, energy, pp, dt)


@njit(cache=True)
def linear_none_none_none(bptr, brows, particles, pairs, walls, energy, pp, dt):
    for colour in range(COLOURS):
        _colour_linear_none_none_none(colour, bptr, brows, particles, pairs, walls, energy, pp, dt)

@njit(cache=True, error_model="numpy")
def _block_linear_coulomb_none_none(b, bptr, brows, particles, pairs, walls, energy, pp, dt):
    for r in range(bptr[b], bptr[b + 1]):
        contact_row(brows[r], particles, pairs, walls, energy, pp, dt,
                    normal_linear, tangential_coulomb, rolling_none, twisting_none)


@njit(cache=True, parallel=True)
def _colour_linear_coulomb_none_none(colour, bptr, brows, particles, pairs, walls, energy, pp, dt):
    for m in prange((bptr.shape[0] - 1 - colour + COLOURS - 1) // COLOURS):
        _block_linear_coulomb_none_none(colour + COLOURS * m, bptr, brows, particles, pairs, walls, energy, pp, dt)


@njit(cache=True)
def linear_coulomb_none_none(bptr, brows, particles, pairs, walls, energy, pp, dt):
    for colour in range(COLOURS):
        _colour_linear_coulomb_none_none(colour, bptr, brows, particles, pairs, walls, energy, pp, dt)

@njit(cache=True, error_model="numpy")
def _block_linear_coulomb_jiang_none(b, bptr, brows, particles, pairs, walls, energy, pp, dt):
    for r in range(bptr[b], bptr[b + 1]):
        contact_row(brows[r], particles, pairs, walls, energy, pp, dt,
                    normal_linear, tangential_coulomb, rolling_jiang, twisting_none)


@njit(cache=True, parallel=True)
def _colour_linear_coulomb_jiang_none(colour, bptr, brows, particles, pairs, walls, energy, pp, dt):
    for m in prange((bptr.shape[0] - 1 - colour + COLOURS - 1) // COLOURS):
        _block_linear_coulomb_jiang_none(colour + COLOURS * m, bptr, brows, particles, pairs, walls, energy, pp, dt)


@njit(cache=True)
def linear_coulomb_jiang_none(bptr, brows, particles, pairs, walls, energy, pp, dt):
    for colour in range(COLOURS):
        _colour_linear_coulomb_jiang_none(colour, bptr, brows, particles, pairs, walls, energy, pp, dt)

@njit(cache=True, error_model="numpy")
def _block_linear_coulomb_none_spring(b, bptr, brows, particles, pairs, walls, energy, pp, dt):
    for r in range(bptr[b], bptr[b + 1]):
        contact_row(brows[r], particles, pairs, walls, energy, pp, dt,
                    normal_linear, tangential_coulomb, rolling_none, twisting_spring)


@njit(cache=True, parallel=True)
def _colour_linear_coulomb_none_spring(colour, bptr, brows, particles, pairs, walls, energy, pp, dt):
    for m in prange((bptr.shape[0] - 1 - colour + COLOURS - 1) // COLOURS):
        _block_linear_coulomb_none_spring(colour + COLOURS * m, bptr, brows, particles, pairs, walls, energy, pp, dt)


@njit(cache=True)
def linear_coulomb_none_spring(bptr, brows, particles, pairs, walls, energy, pp, dt):
    for colour in range(COLOURS):
        _colour_linear_coulomb_none_spring(colour, bptr, brows, particles, pairs, walls, energy, pp, dt)

@njit(cache=True, error_model="numpy")
def _block_linear_coulomb_jiang_spring(b, bptr, brows, particles, pairs, walls, energy, pp, dt):
    for r in range(bptr[b], bptr[b + 1]):
        contact_row(brows[r], particles, pairs, walls, energy, pp, dt,
                    normal_linear, tangential_coulomb, rolling_jiang, twisting_spring)


@njit(cache=True, parallel=True)
def _colour_linear_coulomb_jiang_spring(colour, bptr, brows, particles, pairs, walls, energy, pp, dt):
    for m in prange((bptr.shape[0] - 1 - colour + COLOURS - 1) // COLOURS):
        _block_linear_coulomb_jiang_spring(colour + COLOURS * m, bptr, brows, particles, pairs, walls, energy, pp, dt)


@njit(cache=True)
def linear_coulomb_jiang_spring(bptr, brows, particles, pairs, walls, energy, pp, dt):
    for colour in range(COLOURS):
        _colour_linear_coulomb_jiang_spring(colour, bptr, brows, particles, pairs, walls, energy, pp, dt)

@njit(cache=True, error_model="numpy")
def _block_hertz_none_none_none(b, bptr, brows, particles, pairs, walls, energy, pp, dt):
    for r in range(bptr[b], bptr[b + 1]):
        contact_row(brows[r], particles, pairs, walls, energy, pp, dt,
                    normal_hertz, tangential_none, rolling_none, twisting_none)


@njit(cache=True, parallel=True)
def _colour_hertz_none_none_none(colour, bptr, brows, particles, pairs, walls, energy, pp, dt):
    for m in prange((bptr.shape[0] - 1 - colour + COLOURS - 1) // COLOURS):
        _block_hertz_none_none_none(colour + COLOURS * m, bptr, brows, particles, pairs, walls, energy, pp, dt)


@njit(cache=True)
def hertz_none_none_none(bptr, brows, particles, pairs, walls, energy, pp, dt):
    for colour in range(COLOURS):
        _colour_hertz_none_none_none(colour, bptr, brows, particles, pairs, walls, energy, pp, dt)

@njit(cache=True, error_model="numpy")
def _block_hertz_coulomb_none_none(b, bptr, brows, particles, pairs, walls, energy, pp, dt):
    for r in range(bptr[b], bptr[b + 1]):
        contact_row(brows[r], particles, pairs, walls, energy, pp, dt,
                    normal_hertz, tangential_coulomb, rolling_none, twisting_none)


@njit(cache=True, parallel=True)
def _colour_hertz_coulomb_none_none(colour, bptr, brows, particles, pairs, walls, energy, pp, dt):
    for m in prange((bptr.shape[0] - 1 - colour + COLOURS - 1) // COLOURS):
        _block_hertz_coulomb_none_none(colour + COLOURS * m, bptr, brows, particles, pairs, walls, energy, pp, dt)


@njit(cache=True)
def hertz_coulomb_none_none(bptr, brows, particles, pairs, walls, energy, pp, dt):
    for colour in range(COLOURS):
        _colour_hertz_coulomb_none_none(colour, bptr, brows, particles, pairs, walls, energy, pp, dt)

@njit(cache=True, error_model="numpy")
def _block_hertz_coulomb_jiang_none(b, bptr, brows, particles, pairs, walls, energy, pp, dt):
    for r in range(bptr[b], bptr[b + 1]):
        contact_row(brows[r], particles, pairs, walls, energy, pp, dt,
                    normal_hertz, tangential_coulomb, rolling_jiang, twisting_none)


@njit(cache=True, parallel=True)
def _colour_hertz_coulomb_jiang_none(colour, bptr, brows, particles, pairs, walls, energy, pp, dt):
    for m in prange((bptr.shape[0] - 1 - colour + COLOURS - 1) // COLOURS):
        _block_hertz_coulomb_jiang_none(colour + COLOURS * m, bptr, brows, particles, pairs, walls, energy, pp, dt)


@njit(cache=True)
def hertz_coulomb_jiang_none(bptr, brows, particles, pairs, walls, energy, pp, dt):
    for colour in range(COLOURS):
        _colour_hertz_coulomb_jiang_none(colour, bptr, brows, particles, pairs, walls, energy, pp, dt)

@njit(cache=True, error_model="numpy")
def _block_hertz_coulomb_none_spring(b, bptr, brows, particles, pairs, walls, energy, pp, dt):
    for r in range(bptr[b], bptr[b + 1]):
        contact_row(brows[r], particles, pairs, walls, energy, pp, dt,
                    normal_hertz, tangential_coulomb, rolling_none, twisting_spring)


@njit(cache=True, parallel=True)
def _colour_hertz_coulomb_none_spring(colour, bptr, brows, particles, pairs, walls, energy, pp, dt):
    for m in prange((bptr.shape[0] - 1 - colour + COLOURS - 1) // COLOURS):
        _block_hertz_coulomb_none_spring(colour + COLOURS * m, bptr, brows, particles, pairs, walls, energy, pp, dt)


@njit(cache=True)
def hertz_coulomb_none_spring(bptr, brows, particles, pairs, walls, energy, pp, dt):
    for colour in range(COLOURS):
        _colour_hertz_coulomb_none_spring(colour, bptr, brows, particles, pairs, walls, energy, pp, dt)

@njit(cache=True, error_model="numpy")
def _block_hertz_coulomb_jiang_spring(b, bptr, brows, particles, pairs, walls, energy, pp, dt):
    for r in range(bptr[b], bptr[b + 1]):
        contact_row(brows[r], particles, pairs, walls, energy, pp, dt,
                    normal_hertz, tangential_coulomb, rolling_jiang, twisting_spring)


@njit(cache=True, parallel=True)
def _colour_hertz_coulomb_jiang_spring(colour, bptr, brows, particles, pairs, walls, energy, pp, dt):
    for m in prange((bptr.shape[0] - 1 - colour + COLOURS - 1) // COLOURS):
        _block_hertz_coulomb_jiang_spring(colour + COLOURS * m, bptr, brows, particles, pairs, walls, energy, pp, dt)


@njit(cache=True)
def hertz_coulomb_jiang_spring(bptr, brows, particles, pairs, walls, energy, pp, dt):
    for colour in range(COLOURS):
        _colour_hertz_coulomb_jiang_spring(colour, bptr, brows, particles, pairs, walls, energy, pp, dt)


CONTACT_KERNELS = {
    ('linear', 'none', 'none', 'none'): linear_none_none_none,
    ('linear', 'coulomb', 'none', 'none'): linear_coulomb_none_none,
    ('linear', 'coulomb', 'jiang', 'none'): linear_coulomb_jiang_none,
    ('linear', 'coulomb', 'none', 'spring'): linear_coulomb_none_spring,
    ('linear', 'coulomb', 'jiang', 'spring'): linear_coulomb_jiang_spring,
    ('hertz', 'none', 'none', 'none'): hertz_none_none_none,
    ('hertz', 'coulomb', 'none', 'none'): hertz_coulomb_none_none,
    ('hertz', 'coulomb', 'jiang', 'none'): hertz_coulomb_jiang_none,
    ('hertz', 'coulomb', 'none', 'spring'): hertz_coulomb_none_spring,
    ('hertz', 'coulomb', 'jiang', 'spring'): hertz_coulomb_jiang_spring,
}

#: law name -> numba function, per slot (used by the terrain stage, which takes laws as arguments)
LAWS = {
    "normal": {"linear": normal_linear, "hertz": normal_hertz},
    "tangential": {"none": tangential_none, "coulomb": tangential_coulomb},
    "rolling": {"none": rolling_none, "jiang": rolling_jiang},
    "twisting": {"none": twisting_none, "spring": twisting_spring},
}


def contact_kernel(normal: str, tangential: str, rolling: str, twisting: str):
    """The compiled contact stage for a combination of law names."""
    key = (normal, tangential, rolling, twisting)
    try:
        return CONTACT_KERNELS[key]
    except KeyError:
        raise ValueError(f"no contact kernel for laws {key}; rolling and twisting resistance need "
                         "sliding friction") from None
