"""Scene sections shared by every model: ``[output]`` and the root keys.

The terrain and release sections live in :mod:`runout.scene.terrain`.
"""

from __future__ import annotations

from collections.abc import Mapping

from runout.effects import EffectRegistry
from runout.schema import Boolean, Integer, Spec, String, Table

OUTPUT = Table({
    "directory": String("output directory, relative to the working directory", default="runout-output"),
    "figures": Boolean("write PNG figures", default=True),
}, "where and what to write")


def scene_schema(model: str, effects: EffectRegistry, sections: Mapping[str, Spec]) -> Table:
    """The root table of a scene of ``model``.

    Parameters
    ----------
    model : str
        Value the ``model`` key must have.
    effects : EffectRegistry
        The model's effects; ``[effects.NAME]`` tables are validated against it, and the scene checks
        of the listed effects run on the whole scene (:meth:`EffectRegistry.check_scene`).
    sections : mapping
        The model's other top-level entries (``terrain``, ``release``, ``numerics``, ``output``...).
    """
    fields: dict[str, Spec] = {
        "model": String("which model runs the scene", choices=(model,)),
        "description": String("one line saying what the scene is", default=""),
        "seed": _seed(),
    }
    fields.update(sections)
    fields["effects"] = effects.table_spec()
    fields.setdefault("output", OUTPUT)
    return Table(fields, f"scene of the {model} model", checks=(effects.check_scene,))


def _seed() -> Spec:
    return Integer("seed of every random choice in the run", minimum=0, default=12345)
