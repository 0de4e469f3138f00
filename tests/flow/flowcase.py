"""Helpers of the flow tests: build a model from plain dicts on small terrains."""

from __future__ import annotations


from runout.flow.effects import EFFECTS
from runout.flow.solver import FlowModel, Numerics
from runout.scene.schema import Context


def model(terrain, effects: dict, **numerics) -> FlowModel:
    built = EFFECTS.build(EFFECTS.table_spec().check(effects, "effects", Context(source="test")))
    return FlowModel(terrain, built, Numerics(**numerics))
