r"""Resistance of the point-mass model (physics.md §2.2, paper eq. 5) and the normal force (§2.1).

.. math::

    R = \mu N + B V + C V^2

The laws below return *per unit mass* quantities, so that the equation of motion reads
``dv/dt = g_t - (mu N/M) e_v - (b + c V) v`` with ``b = B/M``, ``c = C/M`` (force reading, Nishimura &
Maeno 1989, after Salm) or ``b``, ``c`` given directly (per-unit-mass reading). Every law takes the
member parameter row ``prm`` (:mod:`runout.pointmass.layout`) first.

This module holds the four resistance effects (friction, curvature, viscous_drag, turbulent_drag:
schema, packing, laws) and the dispatchers of their slots (``*_slot``): the law when the member's switch
is on, the no-op otherwise (:mod:`runout.pointmass.protocol`). A new resistance law goes here: its
effect class, its njit law and its branch in the slot dispatcher.
"""

from __future__ import annotations

from numba import njit

from runout.pointmass import layout as L
from runout.pointmass.layout import (
    GRAVITY,
    P_B,
    P_B_MASS,
    P_C,
    P_C_MASS,
    P_MU,
    P_MU_S,
    P_ON_CURVATURE,
    P_ON_FRICTION,
    P_ON_TURBULENT,
    P_ON_VISCOUS,
)
from runout.pointmass.protocol import PointMassEffect, exactly_one, register
from runout.scene.schema import Number, Table


# -- laws --------------------------------------------------------------------------------------------
@njit(cache=True, inline="always", error_model="numpy")
def coulomb_friction(prm, n_per_mass):
    """Kinetic Coulomb friction per unit mass, ``mu max(N/M, 0)`` (m/s^2)."""
    if n_per_mass > 0.0:
        return prm[P_MU] * n_per_mass
    return 0.0


@njit(cache=True, inline="always", error_model="numpy")
def coulomb_hold(prm, gradient):
    """Static friction holds a mass at rest: ``|grad z| = tan(theta) <= mu_s``.

    At rest the driving force per unit mass along the slope is ``g sin(theta)`` and the static capacity
    ``mu_s g cos(theta)`` (no centripetal term at V = 0).
    """
    return gradient <= prm[P_MU_S]


@njit(cache=True, inline="always", error_model="numpy")
def centripetal_normal(prm, q_curv, w_norm):
    """Normal force per unit mass with the centripetal term, ``(g + Q)/W = g cos(theta) + V^2 kappa_n``."""
    return (GRAVITY + q_curv) / w_norm


@njit(cache=True, inline="always", error_model="numpy")
def viscous_coefficient(prm, mass):
    """``b`` (1/s): ``B/M`` in the force reading, ``b`` in the per-unit-mass reading."""
    if prm[P_B_MASS] != 0.0:
        return prm[P_B]
    return prm[P_B] / max(mass, 1e-300)


@njit(cache=True, inline="always", error_model="numpy")
def turbulent_coefficient(prm, mass):
    """``c`` (1/m): ``C/M`` in the force reading, ``c`` in the per-unit-mass reading."""
    if prm[P_C_MASS] != 0.0:
        return prm[P_C]
    return prm[P_C] / max(mass, 1e-300)


# -- no-ops (the slots without their effect) -----------------------------------------------------------
@njit(cache=True, inline="always", error_model="numpy")
def no_friction(prm, n_per_mass):
    """No Coulomb friction."""
    return 0.0


@njit(cache=True, inline="always", error_model="numpy")
def no_hold(prm, gradient):
    """Without friction a mass at rest stays only on level ground."""
    return gradient <= 0.0


@njit(cache=True, inline="always", error_model="numpy")
def plain_normal(prm, q_curv, w_norm):
    """Normal force per unit mass without the centripetal term, ``g cos(theta) = g / W``."""
    return GRAVITY / w_norm


@njit(cache=True, inline="always", error_model="numpy")
def no_viscous(prm, mass):
    """No viscous drag."""
    return 0.0


@njit(cache=True, inline="always", error_model="numpy")
def no_turbulent(prm, mass):
    """No turbulent drag."""
    return 0.0


# -- slot dispatchers ------------------------------------------------------------------------------------
@njit(cache=True, inline="always", error_model="numpy")
def friction_slot(prm, n_per_mass):
    """Slot ``friction`` ``(prm, N/M) -> mu N / M`` (m/s^2)."""
    if prm[P_ON_FRICTION] != 0.0:
        return coulomb_friction(prm, n_per_mass)
    return no_friction(prm, n_per_mass)


@njit(cache=True, inline="always", error_model="numpy")
def static_hold_slot(prm, gradient):
    """Slot ``static_hold`` ``(prm, |grad z|) -> bool``: does a mass at rest stay?"""
    if prm[P_ON_FRICTION] != 0.0:
        return coulomb_hold(prm, gradient)
    return no_hold(prm, gradient)


@njit(cache=True, inline="always", error_model="numpy")
def normal_force_slot(prm, q_curv, w_norm):
    """Slot ``normal_force`` ``(prm, Q, W) -> N / M`` used by Coulomb friction (m/s^2)."""
    if prm[P_ON_CURVATURE] != 0.0:
        return centripetal_normal(prm, q_curv, w_norm)
    return plain_normal(prm, q_curv, w_norm)


@njit(cache=True, inline="always", error_model="numpy")
def viscous_drag_slot(prm, mass):
    """Slot ``viscous_drag`` ``(prm, M) -> b`` (1/s)."""
    if prm[P_ON_VISCOUS] != 0.0:
        return viscous_coefficient(prm, mass)
    return no_viscous(prm, mass)


@njit(cache=True, inline="always", error_model="numpy")
def turbulent_drag_slot(prm, mass):
    """Slot ``turbulent_drag`` ``(prm, M) -> c`` (1/m)."""
    if prm[P_ON_TURBULENT] != 0.0:
        return turbulent_coefficient(prm, mass)
    return no_turbulent(prm, mass)


# -- effects ---------------------------------------------------------------------------------------------
def _static_not_below_kinetic(section, path, ctx):
    if section.mu_static is not None and section.mu_static < section.mu:
        raise ctx.error(f"{path}.mu_static", f"{section.mu_static!r}: must be >= mu = {section.mu!r} "
                                             "(static friction is not weaker than kinetic)")


@register("friction", Table({
    "mu": Number("kinetic Coulomb coefficient mu = tan(friction angle) (-)", minimum=0.0),
    "mu_static": Number("static coefficient mu_s >= mu that holds a mass at rest (-); default mu",
                        minimum=0.0, optional=True),
}, checks=(_static_not_below_kinetic,)), "Coulomb friction mu N with exact static start and stop (eq. 5)")
class Friction(PointMassEffect):
    """Coulomb friction ``mu N`` (kinetic) and the static check ``tan(theta) <= mu_s`` at rest."""

    SWITCH = P_ON_FRICTION
    SLOTS = {"friction": coulomb_friction, "static_hold": coulomb_hold}
    NOOPS = {"friction": no_friction, "static_hold": no_hold}
    STATE = ("velocity (deceleration; exact stop and start from rest)",)

    def pack_params(self, row) -> None:
        row[L.P_MU] = self.params.mu
        row[L.P_MU_S] = self.params.mu if self.params.mu_static is None else self.params.mu_static


@register("curvature", Table({}), "centripetal term in the normal force of friction, N = M (g + Q)/W (§2.1)",
          requires=("friction",))
class Curvature(PointMassEffect):
    """Centripetal normal force ``N/M = g cos(theta) + V^2 kappa_n`` used by Coulomb friction."""

    SWITCH = P_ON_CURVATURE
    SLOTS = {"normal_force": centripetal_normal}
    NOOPS = {"normal_force": plain_normal}
    STATE = ("velocity (through the friction's normal force)",)


@register("viscous_drag", Table({
    "B_N_s_per_m": Number("viscous coefficient B of the force B V (N s/m), divided by the current mass",
                          minimum=0.0, optional=True),
    "b_per_unit_mass_per_s": Number("per-unit-mass reading b = B/M (1/s), kept constant", minimum=0.0,
                                    optional=True),
}, checks=(exactly_one(("B_N_s_per_m", "b_per_unit_mass_per_s")),)),
    "viscous resistance B V of the basal shear layer (eq. 5)")
class ViscousDrag(PointMassEffect):
    """``B V``: force reading (B in N s/m, ``b = B/M``) or per-unit-mass reading (b in 1/s)."""

    SWITCH = P_ON_VISCOUS
    SLOTS = {"viscous_drag": viscous_coefficient}
    NOOPS = {"viscous_drag": no_viscous}
    STATE = ("velocity (deceleration)",)

    def pack_params(self, row) -> None:
        if self.params.B_N_s_per_m is not None:
            row[L.P_B], row[L.P_B_MASS] = self.params.B_N_s_per_m, 0.0
        else:
            row[L.P_B], row[L.P_B_MASS] = self.params.b_per_unit_mass_per_s, 1.0


def _turbulent_inputs(section, path, ctx):
    exactly_one(("C_kg_per_m", "c_per_unit_mass_per_m", "xi_m_per_s2"))(section, path, ctx)
    if (section.xi_m_per_s2 is None) != (section.flow_height_m is None):
        raise ctx.error(path, "xi_m_per_s2 and flow_height_m go together (Voellmy: c = g / (xi h))")


@register("turbulent_drag", Table({
    "C_kg_per_m": Number("turbulent coefficient C of the force C V^2 (kg/m), divided by the current mass",
                         minimum=0.0, optional=True),
    "c_per_unit_mass_per_m": Number("per-unit-mass reading c = C/M (1/m), kept constant", minimum=0.0,
                                    optional=True),
    "xi_m_per_s2": Number("Voellmy turbulence coefficient xi (m/s^2): c = g / (xi h)", exclusive_minimum=0.0,
                          optional=True),
    "flow_height_m": Number("flow height h of the Voellmy reading (m)", exclusive_minimum=0.0, optional=True),
}, checks=(_turbulent_inputs,)), "turbulent resistance C V^2: air, turbulence, ploughing, compaction (eq. 5)")
class TurbulentDrag(PointMassEffect):
    """``C V^2``: force reading (C in kg/m), per-unit-mass reading (c in 1/m) or Voellmy (xi, h)."""

    SWITCH = P_ON_TURBULENT
    SLOTS = {"turbulent_drag": turbulent_coefficient}
    NOOPS = {"turbulent_drag": no_turbulent}
    STATE = ("velocity (deceleration)",)

    def pack_params(self, row) -> None:
        p = self.params
        if p.C_kg_per_m is not None:
            row[L.P_C], row[L.P_C_MASS] = p.C_kg_per_m, 0.0
        elif p.c_per_unit_mass_per_m is not None:
            row[L.P_C], row[L.P_C_MASS] = p.c_per_unit_mass_per_m, 1.0
        else:
            row[L.P_C], row[L.P_C_MASS] = L.GRAVITY / (p.xi_m_per_s2 * p.flow_height_m), 1.0
