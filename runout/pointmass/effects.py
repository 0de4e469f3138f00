"""The effects of the point-mass model: the registry, filled from the modules of their laws.

A scene switches an effect on with ``[effects.NAME]``; absent means off, and the kernel's slot calls
the no-op (:mod:`runout.pointmass.protocol` describes what an effect declares). Importing this module
registers them all in the order of their switches (the order of ``EFFECTS.names()``): friction,
curvature, viscous_drag, turbulent_drag (:mod:`~runout.pointmass.resistance`), entrainment
(:mod:`~runout.pointmass.entrainment`), spreading (:mod:`~runout.pointmass.spreading`). Parameters and
their readings are documented in docs/pointmass.md.
"""

from __future__ import annotations

from runout.effects import EffectRegistry
from runout.pointmass import entrainment, resistance, spreading  # noqa: F401  (they declare the effects)
from runout.pointmass.protocol import DECLARED, default_row

__all__ = ["EFFECTS", "default_row"]

EFFECTS = EffectRegistry("pointmass")
for _switch, _name, _schema, _doc, _requires, _cls in sorted(DECLARED, key=lambda d: d[0]):
    EFFECTS.register(_name, _schema, _doc, requires=_requires)(_cls)
