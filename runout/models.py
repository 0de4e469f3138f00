"""The model registry: which model runs a scene, and how.

A model module creates a :class:`ModelSpec` and passes it to :func:`register_model` when imported.
:data:`MODEL_MODULES` says where each model lives so that scenes can name a model without the caller
importing it first.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable

from runout.effects import EffectRegistry
from runout.errors import InputError
from runout.scene.schema import Table

if TYPE_CHECKING:  # pragma: no cover
    from runout.scene.load import Scene

#: model name -> module that registers it
MODEL_MODULES: dict[str, str] = {
    "terrain": "runout.terrain_model",
    "pointmass": "runout.pointmass.scene",
    "flow": "runout.flow.scene",
    "mps": "mps.scene",
    "granular": "mps.granular.scene",
    "hazard": "runout.hazard.scene",
    "compare": "runout.compare.scene",
}


@dataclass
class RunOptions:
    """How a run is carried out (not what is simulated: that is the scene).

    Attributes
    ----------
    out_dir : Path
        Directory the products go to.
    resume : bool
        Continue from the newest checkpoint in ``out_dir``.
    progress : bool
        Show a progress bar (only honoured on a terminal).
    """

    out_dir: Path
    resume: bool = False
    progress: bool = True
    extra: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class ModelSpec:
    """A model: its scene schema, its effects and the function that runs a scene.

    ``run(scene, options) -> dict`` writes the products into ``options.out_dir`` and returns the summary
    (the dict that goes to ``summary.json``).
    """

    name: str
    doc: str
    schema: Table
    effects: EffectRegistry
    run: Callable[["Scene", RunOptions], dict]


_MODELS: dict[str, ModelSpec] = {}


def register_model(spec: ModelSpec) -> ModelSpec:
    """Make ``spec`` available to scenes (called by the model's module at import)."""
    _MODELS[spec.name] = spec
    return spec


def get_model(name: str, source: str = "<scene>") -> ModelSpec:
    """The model called ``name``, importing its module on first use."""
    if name not in _MODELS:
        module = MODEL_MODULES.get(name)
        if module is None:
            raise InputError(f"{source}: key 'model': {name!r}: allowed: "
                             + ", ".join(repr(m) for m in MODEL_MODULES))
        importlib.import_module(module)
    return _MODELS[name]


def available_models() -> tuple[str, ...]:
    return tuple(MODEL_MODULES)


def model_output_dir(options_out: str | Path | None, scene_out: str) -> Path:
    """The output directory: the command line wins over the scene."""
    return Path(options_out if options_out is not None else scene_out)
