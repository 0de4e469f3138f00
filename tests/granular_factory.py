"""The scene factory of the granular tests (``from granular_factory import granular_scene``; tests/ is on
the path of every test module)."""

from __future__ import annotations

import copy

from runout.scene.load import validate

MATERIAL = {"diameter_m": 1e-3, "density_kg_per_m3": 1000.0}


def granular_scene(case: dict, effects: dict, *, dimension: int = 3, materials: dict | None = None,
                   numerics: dict | None = None, output: dict | None = None, seed: int = 12345):
    """A validated granular scene with material ``g`` (1 mm, 1000 kg/m^3) unless given."""
    data = {"model": "granular", "seed": seed, "case": copy.deepcopy(case),
            "materials": copy.deepcopy(materials) if materials else {"g": dict(MATERIAL)},
            "effects": copy.deepcopy(effects),
            "numerics": {"dimension": dimension, **(numerics or {})}}
    if output is not None:
        data["output"] = output
    return validate(data)


def friction_effects(mu=0.5, tc=1e-3, e=0.5, rolling=None, gravity=True):
    """Contact + sliding friction (+ rolling resistance, + gravity) effect tables."""
    effects = {"contact": {"contact_time_s": tc, "restitution": e}, "sliding_friction": {"mu": mu}}
    if rolling is not None:
        effects["rolling_resistance"] = dict(rolling)
    if gravity:
        effects["gravity"] = {}
    return effects
