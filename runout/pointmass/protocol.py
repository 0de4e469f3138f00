"""The effect protocol of the point-mass model: what an effect declares, and the registry that checks it.

An effect is a class declared with :func:`register` in the module of its laws
(:mod:`~runout.pointmass.resistance`, :mod:`~runout.pointmass.entrainment`,
:mod:`~runout.pointmass.spreading`). It declares

* its **schema** (the ``[effects.NAME]`` table, given to :func:`register`);
* its **switch**, ``SWITCH``: the index of its on/off entry in the member parameter row
  (``layout.P_ON_*``);
* the **slots** it fills, ``SLOTS`` (slot name -> njit law) and the no-op each slot holds without it,
  ``NOOPS`` (slot name -> njit function);
* its **parameter packing**, :meth:`PointMassEffect.pack_params`, which writes its validated parameters
  (SI) into the member parameter row;
* the **solver state** it sets, ``STATE`` (words for the docs and the summary: e.g. the mass of a
  point, or the sub-points of a member).

The kernel is compiled once for every effect combination: each slot has a small njit dispatcher next to
its laws (e.g. :func:`runout.pointmass.resistance.friction_slot`) that calls the law when the member's
switch is on and the no-op otherwise, so an absent effect's law is never called (a branch on a value
that is the same for every call of a run). :func:`runout.accuracy.effect_probes.pointmass_counts`
proves it by running the kernel's Python code and counting the law calls.

:func:`register` refuses an effect that names an unknown slot, a slot another effect fills already or
a switch another effect uses; :mod:`runout.pointmass.effects` imports the law modules and enters the
declared effects into the registry ``EFFECTS`` in the order of their switches (whatever the import
order).
"""

from __future__ import annotations

import math

import numpy as np

from runout.pointmass import layout as L

#: the declared effects: (switch, name, schema, doc, requires, class), in declaration order
DECLARED: list[tuple] = []

#: the slots of the point-mass step (signatures and no-ops in docs/pointmass.md, "Effects and slots")
SLOT_NAMES = ("friction", "static_hold", "normal_force", "viscous_drag", "turbulent_drag", "entrainment",
              "branch_due", "lateral_speed")


class PointMassEffect:
    """Base of the point-mass effects (see the module docstring for the attributes a subclass sets)."""

    SWITCH: int = -1
    SLOTS: dict = {}
    NOOPS: dict = {}
    STATE: tuple[str, ...] = ()

    def __init__(self, params):
        self.params = params

    def pack(self, row) -> None:
        """Switch the effect on in the member parameter ``row`` and write its parameters."""
        row[self.SWITCH] = 1.0
        self.pack_params(row)

    def pack_params(self, row) -> None:
        """Write the effect's parameters into ``row`` (none by default)."""
        return None


def register(name: str, schema, doc: str, *, requires: tuple[str, ...] = ()):
    """Declare a point-mass effect class (decorator), after checking its slots and switch."""
    def decorate(cls):
        if set(cls.SLOTS) != set(cls.NOOPS) or not cls.SLOTS:
            raise TypeError(f"point-mass effect {name!r}: SLOTS and NOOPS must name the same slots")
        unknown = set(cls.SLOTS) - set(SLOT_NAMES)
        if unknown:
            raise TypeError(f"point-mass effect {name!r}: unknown slot(s) {sorted(unknown)}; "
                            f"slots: {', '.join(SLOT_NAMES)}")
        for _, other, _, _, _, factory in DECLARED:
            if other == name:
                raise TypeError(f"point-mass effect {name!r} declared twice")
            taken = set(factory.SLOTS) & set(cls.SLOTS)
            if taken:
                raise TypeError(f"point-mass effect {name!r}: slot(s) {sorted(taken)} already filled by "
                                f"{other!r}; one effect per slot")
            if factory.SWITCH == cls.SWITCH:
                raise TypeError(f"point-mass effect {name!r}: switch {cls.SWITCH} already used by {other!r}")
        if not L.P_ON_FRICTION <= cls.SWITCH < L.N_PARAMS:
            raise TypeError(f"point-mass effect {name!r}: SWITCH must be one of layout.P_ON_*")
        DECLARED.append((cls.SWITCH, name, schema, doc, tuple(requires), cls))
        return cls
    return decorate


def exactly_one(keys: tuple[str, ...]):
    """A schema check: exactly one of ``keys`` is given."""
    def check(section, path, ctx):
        given = [k for k in keys if section[k] is not None]
        if len(given) != 1:
            raise ctx.error(path, f"give exactly one of {', '.join(keys)} (got "
                                  f"{', '.join(given) if given else 'none'})")
    return check


def default_row() -> np.ndarray:
    """A parameter row with every effect off (switches 0; the values the no-op slots imply)."""
    row = np.zeros(L.N_PARAMS)
    row[L.P_SP_INTERVAL] = math.inf
    row[L.P_SP_MAXPTS] = 1.0
    return row
