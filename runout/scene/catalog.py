"""Embedded default scenes shipped as package data.

A model's embedded scenes are the ``*.toml`` files of the package ``scenes`` next to the module that
registers it (``runout.terrain_model`` -> ``runout.scenes``, ``runout.adapters.mps.model`` ->
``runout.adapters.mps.scenes``; the model catalog is :func:`runout.models.model_modules`). The name of
a scene is its file stem, unique across packages.
"""

from __future__ import annotations

import importlib
import importlib.resources as resources
import importlib.util
import tomllib
from dataclasses import dataclass

from runout.errors import InputError
from runout.models import model_modules


def scene_packages() -> tuple[str, ...]:
    """The packages that hold embedded scenes, in model-catalog order."""
    found: list[str] = []
    for module in model_modules().values():
        package = module.rpartition(".")[0] + ".scenes"
        if package not in found and importlib.util.find_spec(package) is not None:
            found.append(package)
    return tuple(found)


@dataclass(frozen=True)
class EmbeddedScene:
    name: str
    package: str
    text: str

    @property
    def model(self) -> str:
        return str(tomllib.loads(self.text).get("model", "?"))

    @property
    def description(self) -> str:
        return str(tomllib.loads(self.text).get("description", ""))


def embedded_scenes() -> dict[str, EmbeddedScene]:
    """All embedded scenes by name."""
    found: dict[str, EmbeddedScene] = {}
    for package in scene_packages():
        importlib.import_module(package)
        for entry in sorted(resources.files(package).iterdir(), key=lambda e: e.name):
            if entry.name.endswith(".toml"):
                name = entry.name[:-5]
                if name in found:
                    raise RuntimeError(f"embedded scene {name!r} exists in {found[name].package} and {package}")
                found[name] = EmbeddedScene(name, package, entry.read_text(encoding="utf-8"))
    return found


def embedded_scene(name: str) -> EmbeddedScene:
    """The embedded scene ``name`` or a one-line error listing those that exist."""
    scenes = embedded_scenes()
    if name not in scenes:
        raise InputError(f"no embedded scene {name!r} (embedded: {', '.join(scenes) or 'none'})")
    return scenes[name]
