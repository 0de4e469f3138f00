"""Validation of scalar keyword arguments: one-line :class:`~runout.errors.InputError` messages.

Every public constructor and function of :mod:`dem_terrains` checks its numbers through these helpers,
so that a bad value is reported with the owner (class or function), the keyword, the value and what is
allowed.
"""

from __future__ import annotations

import math
from numbers import Real

from dem_terrains.errors import InputError


def as_finite(owner: str, key: str, value) -> float:
    """Return ``value`` as a finite ``float`` or raise :class:`InputError`.

    Parameters
    ----------
    owner : str
        Name of the class or function that receives the value (used in the message).
    key : str
        Keyword name of the value.
    value : object
        The value to check; booleans are rejected.
    """
    if isinstance(value, bool) or not isinstance(value, Real):
        raise InputError(f"{owner}: {key}={value!r} is not allowed; expected a finite number")
    out = float(value)
    if not math.isfinite(out):
        raise InputError(f"{owner}: {key}={value!r} is not allowed; expected a finite number")
    return out


def as_positive(owner: str, key: str, value) -> float:
    """Return ``value`` as a finite ``float`` > 0 or raise :class:`InputError`."""
    out = as_finite(owner, key, value)
    if out <= 0.0:
        raise InputError(f"{owner}: {key}={value!r} is not allowed; expected a finite number > 0")
    return out


def as_non_negative(owner: str, key: str, value) -> float:
    """Return ``value`` as a finite ``float`` >= 0 or raise :class:`InputError`."""
    out = as_finite(owner, key, value)
    if out < 0.0:
        raise InputError(f"{owner}: {key}={value!r} is not allowed; expected a finite number >= 0")
    return out


def as_in_range(owner: str, key: str, value, low: float, high: float, *, closed_low: bool = False,
                closed_high: bool = False) -> float:
    """Return ``value`` as a ``float`` inside the interval (``low``, ``high``) or raise :class:`InputError`.

    ``closed_low`` / ``closed_high`` make the corresponding end inclusive.
    """
    out = as_finite(owner, key, value)
    above = out >= low if closed_low else out > low
    below = out <= high if closed_high else out < high
    if not (above and below):
        lo = "<=" if closed_low else "<"
        hi = "<=" if closed_high else "<"
        raise InputError(f"{owner}: {key}={value!r} is not allowed; expected {low:g} {lo} {key} {hi} {high:g}")
    return out


def whole_cells(owner: str, key: str, extent_m: float, spacing_m: float) -> int:
    """Number of cells of ``spacing_m`` in ``extent_m``; raise if it is not a whole number.

    A relative mismatch up to 1e-9 of the cell size is accepted (floating-point rounding).
    """
    cells = extent_m / spacing_m
    n = round(cells)
    if n < 1 or abs(cells - n) > 1e-9 * max(1.0, cells):
        raise InputError(
            f"{owner}: {key}={extent_m:g} m is not a whole number of cells of spacing_m={spacing_m:g} m "
            f"({cells:.6g} cells); choose a spacing that divides the extent"
        )
    return int(n)
