"""Load and validate scenes from TOML files, embedded scenes or Python dicts."""

from __future__ import annotations

import copy
import hashlib
import json
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from runout.errors import InputError
from runout.models import ModelSpec, get_model
from runout.scene.catalog import embedded_scenes
from runout.scene.toml_write import dumps
from runout.schema import Context, Section


@dataclass(frozen=True)
class Scene:
    """A validated scene.

    Attributes
    ----------
    values : Section
        The whole validated scene with defaults filled in; ``scene.terrain``, ``scene.effects`` etc.
        are shortcuts into it.
    raw : dict
        What the user wrote (before defaults), kept for overrides.
    source : str
        File path, ``embedded:NAME`` or ``<python>``.
    base_dir : Path
        Directory relative paths in the scene resolve against.
    """

    values: Section
    raw: dict
    source: str
    base_dir: Path

    def __getattr__(self, name: str) -> Any:
        values = object.__getattribute__(self, "values")
        if name in values:
            return values[name]
        raise AttributeError(f"scene has no section {name!r}")

    @property
    def model(self) -> str:
        return self.values["model"]

    @property
    def name(self) -> str:
        stem = self.source.rsplit("/", 1)[-1]
        return stem.removeprefix("embedded:").removesuffix(".toml")

    @property
    def spec(self) -> ModelSpec:
        return get_model(self.model, self.source)

    @property
    def active_effects(self) -> tuple[str, ...]:
        return tuple(self.values["effects"])

    def to_dict(self) -> dict:
        """The validated scene as plain data (what is echoed into ``summary.json``)."""
        return self.values.to_dict()

    def to_toml(self) -> str:
        return dumps(self.to_dict())

    def digest(self) -> str:
        """Short hash of the validated scene (names runs, guards checkpoints)."""
        text = json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()[:12]

    def with_values(self, overrides: Mapping[str, Any]) -> "Scene":
        """A new validated scene with dotted-key overrides, e.g. ``{"effects.friction.mu": 0.3}``."""
        raw = copy.deepcopy(self.raw)
        for dotted, value in overrides.items():
            set_dotted(raw, dotted, value)
        return validate(raw, source=self.source, base_dir=self.base_dir)


def set_dotted(data: dict, dotted: str, value: Any) -> None:
    """Set ``data['a']['b']['c'] = value`` for ``dotted = 'a.b.c'``, creating tables."""
    keys = dotted.split(".")
    node = data
    for key in keys[:-1]:
        node = node.setdefault(key, {})
        if not isinstance(node, dict):
            raise InputError(f"override '{dotted}': '{key}' is not a table")
    node[keys[-1]] = value


def validate(data: Mapping[str, Any], *, source: str = "<python>", base_dir: Path | None = None) -> Scene:
    """Validate scene data against the schema of the model it names."""
    ctx = Context(source=source, base_dir=Path(base_dir) if base_dir is not None else Path.cwd())
    if not isinstance(data, Mapping):
        raise ctx.error("", "a scene is a table")
    if "model" not in data:
        raise ctx.error("model", "missing required key (which model runs the scene)")
    if not isinstance(data["model"], str):
        raise ctx.error("model", f"{data['model']!r}: expected a string")
    spec = get_model(data["model"], source)
    values = spec.schema.check(data, "", ctx)
    return Scene(values=values, raw=copy.deepcopy(dict(data)), source=source, base_dir=ctx.base_dir)


def parse_toml(text: str, source: str) -> dict:
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{source}: invalid TOML: {exc}") from None


def load_scene(name_or_path: str | Path | None = None, *, default: str = "valley") -> Scene:
    """Load a scene from a TOML file or, if no such file exists, an embedded scene of that name.

    Relative paths inside a file resolve against the file's directory; inside an embedded scene,
    against the working directory.
    """
    target = default if name_or_path is None else str(name_or_path)
    path = Path(target).expanduser()
    if path.is_file():
        try:
            text = path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise InputError(f"{path}: cannot read scene file: {exc}") from None
        return validate(parse_toml(text, str(path)), source=str(path), base_dir=path.resolve().parent)
    if path.suffix == ".toml" or "/" in target:
        raise InputError(f"{target}: scene file not found")
    scenes = embedded_scenes()
    if target not in scenes:
        raise InputError(f"{target}: no such scene file or embedded scene (embedded: {', '.join(scenes)})")
    source = f"embedded:{target}"
    return validate(parse_toml(scenes[target].text, source), source=source, base_dir=Path.cwd())
