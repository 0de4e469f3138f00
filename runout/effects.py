"""Effect registries: a scene switches physical effects on by listing them.

Each model owns an :class:`EffectRegistry`. An effect is registered once, with the schema of its
parameters, the slot of the model it fills and a factory that turns the validated parameters into the
object the model uses to build its step. In a scene, ``[effects.NAME]`` switches the effect on; absent
means off, and an absent effect must cost nothing (the model builds its step from the listed effects
alone). Unknown effect names are errors that list the known ones.

A *slot* is one place of the model's step that at most one effect fills (a normal contact law, the body
force, a rheology...). Registering a second effect for a slot that is taken is refused at once, with an
error naming both effects: two effects on one slot would otherwise leave the result to registration
order. An effect that names no slot fills the slot of its own name.

Example
-------
>>> from runout.schema import Number, Table
>>> reg = EffectRegistry("demo")
>>> @reg.register("friction", Table({"mu": Number("Coulomb coefficient", minimum=0)}), "Coulomb friction",
...               slot="basal_resistance")
... class Friction:
...     def __init__(self, params):
...         self.mu = params.mu
>>> reg.names(), reg.slots()
(('friction',), {'basal_resistance': 'friction'})
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Callable

from runout.schema import Context, Section, Spec, Table, _show

_REGISTRIES: dict[str, "EffectRegistry"] = {}


@dataclass(frozen=True)
class EffectSpec:
    """One registered effect: its name, parameter schema, description, factory and the slots it fills."""

    model: str
    name: str
    schema: Table
    doc: str
    factory: Callable[[Section], Any]
    requires: tuple[str, ...] = ()
    slots: tuple[str, ...] = ()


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

    def register(self, name: str, schema: Table, doc: str, *, requires: tuple[str, ...] = (),
                 slot: str | tuple[str, ...] | None = None):
        """Decorator registering a class or function that builds the effect from its parameters.

        Parameters
        ----------
        name : str
            The key of the effect in a scene, ``[effects.NAME]``.
        schema : Table
            Its parameters.
        doc : str
            One line for the scene reference.
        requires : tuple of str
            Effects that must be present too (checked at validation).
        slot : str or tuple of str, optional
            The slot(s) of the model the effect fills (default: a slot of its own name).

        Raises
        ------
        ValueError
            If the name is registered already, or another effect fills one of the slots.
        """
        slots = (name,) if slot is None else (slot,) if isinstance(slot, str) else tuple(slot)

        def decorate(factory: Callable[[Section], Any]):
            if name in self._effects:
                raise ValueError(f"effect {name!r} registered twice for model {self.model!r}")
            for taken in slots:
                holder = self.slots().get(taken)
                if holder is not None:
                    raise ValueError(f"effect {name!r} of model {self.model!r} fills slot {taken!r}, which "
                                     f"effect {holder!r} fills already (one effect per slot)")
            self._effects[name] = EffectSpec(self.model, name, schema, doc, factory, tuple(requires), slots)
            return factory

        return decorate

    def slots(self) -> dict[str, str]:
        """Slot -> the effect that fills it, in registration order."""
        return {slot: spec.name for spec in self._effects.values() for slot in spec.slots}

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

    def check_scene(self, scene: Section, path: str, ctx: Context) -> None:
        """Run the scene checks of the listed effects: a factory's optional classmethod
        ``check_scene(scene, ctx)`` (checks across sections, e.g. a key of ``[fluid]`` an effect
        replaces), in registry order. A check of the root table (``path`` is the root)."""
        for name, spec in self._effects.items():
            check = getattr(spec.factory, "check_scene", None)
            if name in scene["effects"] and check is not None:
                check(scene, ctx)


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
