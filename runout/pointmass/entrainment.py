r"""Changing mass: entrainment minus deposition (physics.md §2.3, paper eqs 2-4, after Nohguchi 1989).

.. math::

    \frac{dM}{ds} = k, \qquad k = \alpha(V) = \alpha_e - \frac{\alpha_d}{V}

so that ``dM/dt = k V = alpha_e V - alpha_d`` (reading ``per_length``, k in kg/m), or
``dM/ds = k M`` with the same ``alpha(V)`` in 1/m (reading ``per_length_relative``,
``dM/dt = (alpha_e V - alpha_d) M``). Entrained snow is at rest before it joins, so the momentum
balance ``M dv/dt = ... - v dM/dt`` adds the deceleration ``(dM/dt / M) v``; deposited snow leaves with
the avalanche's velocity and, by default, exerts no thrust (``momentum = "gain_only"``); the
alternative ``"both_signs"`` keeps ``-v dM/dt`` for losses too.

With ``dM/dt = k V`` and B = 0 the entrainment acts as extra drag, C -> C + k (physics.md §2.3), which
the growing-mass closed form of §2.4 checks.

This module holds the ``entrainment`` effect (schema, packing, law) and the dispatcher of its slot.
"""

from __future__ import annotations

from numba import njit

from runout.pointmass import layout as L
from runout.pointmass.layout import P_AD, P_AE, P_ENT_BOTH, P_ENT_REL, P_ON_ENTRAINMENT
from runout.pointmass.protocol import PointMassEffect, register
from runout.scene.schema import Number, String, Table


@njit(cache=True, inline="always", error_model="numpy")
def entrainment_rate(prm, speed, mass):
    """``(dM/dt, k_m)``: mass rate (kg/s) and momentum deceleration coefficient (1/s, applied as -k_m v).

    ``speed`` is the signed speed (it may be continued through zero inside a stopping step).
    """
    rate = prm[P_AE] * speed - prm[P_AD]
    if prm[P_ENT_REL] != 0.0:
        rate *= mass
    km = 0.0
    if mass > 0.0 and (rate > 0.0 or prm[P_ENT_BOTH] != 0.0):
        km = rate / mass
    return rate, km


@njit(cache=True, inline="always", error_model="numpy")
def no_entrainment(prm, speed, mass):
    """Constant mass."""
    return 0.0, 0.0


@njit(cache=True, inline="always", error_model="numpy")
def entrainment_slot(prm, speed, mass):
    """Slot ``entrainment`` ``(prm, V_s, M) -> (dM/dt, k_m)``."""
    if prm[P_ON_ENTRAINMENT] != 0.0:
        return entrainment_rate(prm, speed, mass)
    return no_entrainment(prm, speed, mass)


_READINGS = {"per_length": ("alpha_e_kg_per_m", "alpha_d_kg_per_s"),
             "per_length_relative": ("alpha_e_per_m", "alpha_d_per_s")}


def _entrainment_keys(section, path, ctx):
    wanted = _READINGS[section.reading]
    for reading, keys in _READINGS.items():
        if reading == section.reading:
            continue
        for key in keys:
            if section[key] is not None:
                raise ctx.error(f"{path}.{key}", f"does not belong to reading {section.reading!r} "
                                                 f"(its keys: {', '.join(wanted)})")


@register("entrainment", Table({
    "reading": String("dM/ds = alpha(V) (per_length, kg/m) or dM/ds = alpha(V) M (per_length_relative, 1/m)",
                      choices=tuple(_READINGS), default="per_length"),
    "alpha_e_kg_per_m": Number("entrainment rate alpha_e of alpha(V) = alpha_e - alpha_d / V (kg/m)",
                               minimum=0.0, optional=True),
    "alpha_d_kg_per_s": Number("deposition rate alpha_d (kg/s): dM/dt = alpha_e V - alpha_d", minimum=0.0,
                               optional=True),
    "alpha_e_per_m": Number("relative entrainment rate alpha_e (1/m)", minimum=0.0, optional=True),
    "alpha_d_per_s": Number("relative deposition rate alpha_d (1/s)", minimum=0.0, optional=True),
    "momentum": String("-v dM/dt for mass gain only (deposit leaves with the avalanche's velocity) or for "
                       "both signs", choices=("gain_only", "both_signs"), default="gain_only"),
}, checks=(_entrainment_keys,)), "changing mass: entrainment minus deposition, dM/ds = alpha(V) (eqs 2-4)")
class Entrainment(PointMassEffect):
    """Mass change ``dM/dt = (alpha_e V - alpha_d)`` (times M in the relative reading)."""

    SWITCH = P_ON_ENTRAINMENT
    SLOTS = {"entrainment": entrainment_rate}
    NOOPS = {"entrainment": no_entrainment}
    STATE = ("mass of every point", "velocity (momentum of the entrained mass)")

    def pack_params(self, row) -> None:
        p = self.params
        e_key, d_key = _READINGS[p.reading]
        row[L.P_AE] = p[e_key] or 0.0
        row[L.P_AD] = p[d_key] or 0.0
        row[L.P_ENT_REL] = 1.0 if p.reading == "per_length_relative" else 0.0
        row[L.P_ENT_BOTH] = 1.0 if p.momentum == "both_signs" else 0.0
