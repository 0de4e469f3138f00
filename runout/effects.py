"""Effect registries: a scene switches physical effects on by listing them.

Each model owns an :class:`EffectRegistry`. An effect is registered once, with the schema of its
parameters and a factory that turns the validated parameters into the object the model uses to build
its step. In a scene, ``[effects.NAME]`` switches the effect on; absent means off, and an absent effect
must cost nothing (the model builds its step from the listed effects alone). Unknown effect names are
errors that list the known ones.

Example
-------
>>> from runout.schema import Number, Table
>>> reg = EffectRegistry("demo")
>>> @reg.register("friction", Table({"mu": Number("Coulomb coefficient", minimum=0)}), "Coulomb friction")
... class Friction:
...     def __init__(self, params):
...         self.mu = params.mu
>>> reg.names()
('friction',)
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Callable

from runout.schema import Context, Section, Spec, Table, _show

_REGISTRIES: dict[str, "EffectRegistry"] = {}


@dataclass(frozen=True)
class EffectSpec:
    """One registered effect: its name, parameter schema, description and factory."""

    model: str
    name: str
    schema: Table
    doc: str
    factory: Callable[[Section], Any]
    requires: tuple[str, ...] = ()


class EffectRegistry:
    """The effects a model knows.

    Parameters
    ----------
    model : str
        Name of the model (``pointmass``, ``mps``, ``granular``...).
    """

    def __init__(self, model: str):
        if model in _REGISTRIES:
            raise ValueError(f"an effect registry for model {model!r} exists already")
        self.model = model
        self._effects: dict[str, EffectSpec] = {}
        _REGISTRIES[model] = self

    def register(self, name: str, schema: Table, doc: str, *, requires: tuple[str, ...] = ()):
        """Decorator registering a class or function that builds the effect from its parameters.

        ``requires`` names effects that must be present too (checked at validation).
        """

        def decorate(factory: Callable[[Section], Any]):
            if name in self._effects:
                raise ValueError(f"effect {name!r} registered twice for model {self.model!r}")
            self._effects[name] = EffectSpec(self.model, name, schema, doc, factory, tuple(requires))
            return factory

        return decorate

    def names(self) -> tuple[str, ...]:
        return tuple(self._effects)

    def spec(self, name: str) -> EffectSpec:
        return self._effects[name]

    def __contains__(self, name: str) -> bool:
        return name in self._effects

    def table_spec(self, doc: str = "effects switched on, [effects.NAME] each") -> "EffectsTable":
        """The scene schema entry for the ``[effects]`` table of this model."""
        return EffectsTable(self, doc)

    def build(self, effects: Mapping[str, Section]) -> dict[str, Any]:
        """Instantiate the listed effects (in the order the registry defines them)."""
        return {name: spec.factory(effects[name]) for name, spec in self._effects.items() if name in effects}


class EffectsTable(Spec):
    """Schema entry validating ``[effects.*]`` against a registry."""

    kind = "table"

    def __init__(self, registry: EffectRegistry, doc: str = ""):
        super().__init__(doc)
        self.registry = registry

    def absent(self, path: str, ctx: Context) -> Section:
        return Section({}, path)

    def describe(self) -> str:
        return "a table of effects: " + ", ".join(self.registry.names())

    def check(self, value: Any, path: str, ctx: Context) -> Section:
        if not isinstance(value, Mapping):
            raise self.fail(value, path, ctx)
        known = self.registry.names()
        out = {}
        for name, params in value.items():
            sub = f"{path}.{name}" if path else name
            if name not in self.registry:
                raise ctx.error(sub, f"unknown effect for model '{self.registry.model}' "
                                     f"(known: {', '.join(known)})")
            if not isinstance(params, Mapping):
                raise ctx.error(sub, f"{_show(params)}: an effect is a table [{sub}] of its parameters")
            out[name] = self.registry.spec(name).schema.check(params, sub, ctx)
        for name in out:
            for needed in self.registry.spec(name).requires:
                if needed not in out:
                    raise ctx.error(f"{path}.{name}", f"needs effect '{needed}' too (add [{path}.{needed}])")
        ordered = {name: out[name] for name in known if name in out}
        return Section(ordered, path)


def registry_for(model: str) -> EffectRegistry:
    """The registry of ``model`` (the model's module must have been imported)."""
    return _REGISTRIES[model]
