"""A small, strict schema language for scene files.

Every value a scene may hold is declared here with its type, range, default and a short description
with units. Validation returns :class:`Section` objects (read-only, attribute access) with defaults
filled in, or raises :class:`~runout.errors.InputError` with one line that names the key path, the value
and what is allowed. Unknown keys are always errors (AvaFrame accepts misspelled keys silently; we do
not).
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from runout.errors import InputError

MISSING = object()
#: environment variable that turns the plausibility ranges off (``--unchecked``)
UNCHECKED_VARIABLE = "RUNOUT_UNCHECKED"


@dataclass
class Context:
    """Where a value comes from: the scene file (for messages) and the directory paths resolve from."""

    source: str = "<scene>"
    base_dir: Path = field(default_factory=Path.cwd)
    #: skip the plausibility ranges (``--unchecked`` on the command line sets ``RUNOUT_UNCHECKED=1``)
    unchecked: bool = field(default_factory=lambda: os.environ.get(UNCHECKED_VARIABLE) == "1")

    def error(self, path: str, message: str) -> InputError:
        where = f"key '{path}'" if path else "scene"
        return InputError(f"{self.source}: {where}: {message}")


def _show(value: Any) -> str:
    if isinstance(value, str):
        return repr(value)
    if isinstance(value, Mapping):
        return "a table"
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _type_name(value: Any) -> str:
    if isinstance(value, bool):
        return "boolean"
    if isinstance(value, int):
        return "integer"
    if isinstance(value, float):
        return "number"
    if isinstance(value, str):
        return "string"
    if isinstance(value, Mapping):
        return "table"
    if isinstance(value, (list, tuple)):
        return "array"
    return type(value).__name__


class Spec:
    """Base of all value specifications.

    Parameters
    ----------
    doc : str
        One-line description including the unit.
    default : optional
        Value used when the key is absent. Without a default the key is required, unless
        ``optional=True`` (then an absent key validates to ``None``).
    optional : bool
        Allow the key to be absent with no default.
    """

    kind = "value"

    def __init__(self, doc: str = "", *, default: Any = MISSING, optional: bool = False):
        self.doc = doc
        self.default = default
        self.optional = optional

    def absent(self, path: str, ctx: Context) -> Any:
        """Value of an absent key: the default, ``None`` if optional, else a 'missing' error."""
        if self.default is not MISSING:
            return self.default
        if self.optional:
            return None
        raise ctx.error(path, f"missing required key ({self.describe()}{': ' + self.doc if self.doc else ''})")

    def describe(self) -> str:
        """Short text of what is allowed, used in error messages."""
        return self.kind

    def check(self, value: Any, path: str, ctx: Context) -> Any:  # pragma: no cover - abstract
        raise NotImplementedError

    def fail(self, value: Any, path: str, ctx: Context, why: str | None = None) -> InputError:
        allowed = why or f"expected {self.describe()}, got {_type_name(value)}"
        return ctx.error(path, f"{_show(value)}: {allowed}")


class Number(Spec):
    """A real number (TOML integer or float), optionally bounded.

    ``minimum``/``maximum`` are inclusive; ``exclusive_minimum``/``exclusive_maximum`` exclusive.
    ``plausible = (low, high)`` is the range of physically plausible values (inclusive): a value
    outside it is possible but more likely a typo (a 1e9 m thick release), so it is refused unless the
    plausibility checks are off (``--unchecked``, :data:`UNCHECKED_VARIABLE`).
    """

    kind = "number"

    def __init__(self, doc: str = "", *, minimum: float | None = None, maximum: float | None = None,
                 exclusive_minimum: float | None = None, exclusive_maximum: float | None = None,
                 plausible: tuple[float, float] | None = None, **kw: Any):
        super().__init__(doc, **kw)
        self.plausible = plausible
        self.minimum = minimum
        self.maximum = maximum
        self.exclusive_minimum = exclusive_minimum
        self.exclusive_maximum = exclusive_maximum

    def describe(self) -> str:
        parts = [self.kind]
        if self.exclusive_minimum is not None:
            parts.append(f"> {self.exclusive_minimum:g}")
        if self.minimum is not None:
            parts.append(f">= {self.minimum:g}")
        if self.exclusive_maximum is not None:
            parts.append(f"< {self.exclusive_maximum:g}")
        if self.maximum is not None:
            parts.append(f"<= {self.maximum:g}")
        return " ".join(parts)

    def _convert(self, value: Any, path: str, ctx: Context) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(value, path, ctx)
        value = float(value)
        if not math.isfinite(value):
            raise self.fail(value, path, ctx, f"must be finite ({self.describe()})")
        return value

    def _bounds(self, value: float, original: Any, path: str, ctx: Context) -> None:
        bad = ((self.minimum is not None and value < self.minimum)
               or (self.maximum is not None and value > self.maximum)
               or (self.exclusive_minimum is not None and value <= self.exclusive_minimum)
               or (self.exclusive_maximum is not None and value >= self.exclusive_maximum))
        if bad:
            raise self.fail(original, path, ctx, f"out of range, allowed: {self.describe()}")
        if self.plausible is not None and not ctx.unchecked and not (
                self.plausible[0] <= value <= self.plausible[1]):
            raise self.fail(original, path, ctx, f"outside the plausible range {self.plausible[0]:g} to "
                            f"{self.plausible[1]:g} (a typo?); run with --unchecked to accept it")

    def check(self, value: Any, path: str, ctx: Context) -> float:
        number = self._convert(value, path, ctx)
        self._bounds(number, value, path, ctx)
        return number


class Integer(Number):
    """An integer, optionally bounded."""

    kind = "integer"

    def _convert(self, value: Any, path: str, ctx: Context) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.fail(value, path, ctx)
        return int(value)

    def check(self, value: Any, path: str, ctx: Context) -> int:
        number = self._convert(value, path, ctx)
        self._bounds(number, value, path, ctx)
        return number


class Boolean(Spec):
    """``true`` or ``false``."""

    kind = "boolean"

    def check(self, value: Any, path: str, ctx: Context) -> bool:
        if not isinstance(value, bool):
            raise self.fail(value, path, ctx)
        return value


class String(Spec):
    """A string, optionally restricted to ``choices``."""

    kind = "string"

    def __init__(self, doc: str = "", *, choices: tuple[str, ...] | None = None, **kw: Any):
        super().__init__(doc, **kw)
        self.choices = tuple(choices) if choices else None

    def describe(self) -> str:
        if self.choices:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        return self.kind

    def check(self, value: Any, path: str, ctx: Context) -> str:
        if not isinstance(value, str):
            raise self.fail(value, path, ctx)
        if self.choices and value not in self.choices:
            raise self.fail(value, path, ctx, f"allowed: {self.describe()}")
        return value


class FilePath(Spec):
    """A path to a file, resolved against the scene file's directory.

    Parameters
    ----------
    must_exist : bool
        Raise when the resolved path does not exist.
    suffixes : tuple of str, optional
        Allowed file name endings (lower case, with the dot).
    """

    kind = "path"

    def __init__(self, doc: str = "", *, must_exist: bool = True,
                 suffixes: tuple[str, ...] | None = None, **kw: Any):
        super().__init__(doc, **kw)
        self.must_exist = must_exist
        self.suffixes = tuple(s.lower() for s in suffixes) if suffixes else None

    def describe(self) -> str:
        if self.suffixes:
            return "a path to a " + "/".join(self.suffixes) + " file"
        return "a path"

    def check(self, value: Any, path: str, ctx: Context) -> str:
        if not isinstance(value, str) or not value:
            raise self.fail(value, path, ctx)
        resolved = Path(value).expanduser()
        if not resolved.is_absolute():
            resolved = ctx.base_dir / resolved
        if self.suffixes and not any(resolved.name.lower().endswith(s) for s in self.suffixes):
            raise self.fail(value, path, ctx, f"allowed: {self.describe()}")
        if self.must_exist and not resolved.exists():
            raise self.fail(value, path, ctx, f"file not found ({resolved})")
        return str(resolved)


class Array(Spec):
    """A TOML array whose items all follow ``item``.

    ``length`` fixes the length; ``min_length``/``max_length`` bound it.
    """

    kind = "array"

    def __init__(self, item: Spec, doc: str = "", *, length: int | None = None,
                 min_length: int = 0, max_length: int | None = None, **kw: Any):
        super().__init__(doc, **kw)
        self.item = item
        self.length = length
        self.min_length = min_length if length is None else length
        self.max_length = max_length if length is None else length

    def describe(self) -> str:
        size = ""
        if self.length is not None:
            size = f" of length {self.length}"
        elif self.min_length or self.max_length is not None:
            size = f" of length {self.min_length}..{self.max_length if self.max_length is not None else 'n'}"
        return f"an array{size} of {self.item.describe()}"

    def check(self, value: Any, path: str, ctx: Context) -> tuple:
        if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, (list, tuple)):
            raise self.fail(value, path, ctx)
        n = len(value)
        if n < self.min_length or (self.max_length is not None and n > self.max_length):
            raise self.fail(value, path, ctx, f"wrong length {n}, allowed: {self.describe()}")
        return tuple(self.item.check(v, f"{path}[{i}]", ctx) for i, v in enumerate(value))


class Section(Mapping):
    """Validated, read-only table with attribute access (``scene.terrain.slope_deg``).

    Parameters
    ----------
    values : mapping
        Validated values (nested tables are Sections themselves).
    path : str
        Key path of this table in the scene, used in messages.
    """

    __slots__ = ("_values", "_path")

    def __init__(self, values: Mapping[str, Any], path: str = ""):
        object.__setattr__(self, "_values", dict(values))
        object.__setattr__(self, "_path", path)

    def __getattr__(self, name: str) -> Any:
        try:
            return self._values[name]
        except KeyError:
            raise AttributeError(f"scene table '{self._path or '<root>'}' has no key '{name}'") from None

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError("scene sections are read-only; use Section.replace")

    def __getitem__(self, key: str) -> Any:
        return self._values[key]

    def __iter__(self):
        return iter(self._values)

    def __len__(self) -> int:
        return len(self._values)

    def __repr__(self) -> str:
        return f"Section({self._path or '<root>'}: {self.to_dict()!r})"

    @property
    def key_path(self) -> str:
        """Dotted key path of this table in the scene."""
        return self._path

    def to_dict(self) -> dict[str, Any]:
        """Plain nested dict (tuples become lists, ``None`` values dropped) for echoing and hashing."""
        return {k: _plain(v) for k, v in self._values.items() if v is not None}

    def replace(self, **changes: Any) -> "Section":
        """A copy with some values replaced (no validation: use for derived, already valid values)."""
        values = dict(self._values)
        values.update(changes)
        return Section(values, self._path)


def _plain(value: Any) -> Any:
    if isinstance(value, Section):
        return value.to_dict()
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


class Table(Spec):
    """A TOML table with a fixed set of keys; unknown keys are errors.

    Parameters
    ----------
    fields : dict of str to Spec
        Allowed keys.
    doc : str
        Description.
    checks : sequence of callables, optional
        Cross-field checks ``check(section, path, ctx)`` that raise ``ctx.error`` on inconsistency.
    """

    kind = "table"

    def __init__(self, fields: Mapping[str, Spec], doc: str = "", *,
                 checks: tuple[Callable[[Section, str, Context], None], ...] = (), **kw: Any):
        kw.setdefault("default", MISSING)
        super().__init__(doc, **kw)
        self.fields = dict(fields)
        self.checks = tuple(checks)

    def absent(self, path: str, ctx: Context) -> Any:
        """An absent table is ``None`` if optional, else validated as empty (defaults fill it)."""
        if self.optional:
            return None
        return self.check({}, path, ctx)

    def extend(self, fields: Mapping[str, Spec] | None = None, *, doc: str | None = None,
               checks: tuple = ()) -> "Table":
        """A new table with more keys (or keys replaced) and more checks."""
        merged = dict(self.fields)
        merged.update(fields or {})
        table = Table(merged, self.doc if doc is None else doc, checks=self.checks + tuple(checks))
        table.default, table.optional = self.default, self.optional
        return table

    def check(self, value: Any, path: str, ctx: Context) -> Section:
        if not isinstance(value, Mapping):
            raise self.fail(value, path, ctx)
        unknown = [k for k in value if k not in self.fields]
        if unknown:
            allowed = ", ".join(self.fields) or "no keys"
            raise ctx.error(_join(path, unknown[0]), f"unknown key (allowed in '{path or '<root>'}': {allowed})")
        out: dict[str, Any] = {}
        for key, spec in self.fields.items():
            sub = _join(path, key)
            out[key] = spec.check(value[key], sub, ctx) if key in value else spec.absent(sub, ctx)
        section = Section(out, path)
        for check in self.checks:
            check(section, path, ctx)
        return section


class OneOf(Spec):
    """A table whose ``discriminator`` key (default ``kind``) selects one of several tables.

    Parameters
    ----------
    variants : dict of str to Table
        Table per discriminator value; the discriminator itself is added automatically.
    default_kind : str, optional
        Variant used when the discriminator is absent.
    """

    kind = "table"

    def __init__(self, variants: Mapping[str, Table], doc: str = "", *, discriminator: str = "kind",
                 default_kind: str | None = None, **kw: Any):
        super().__init__(doc, **kw)
        self.variants = dict(variants)
        self.discriminator = discriminator
        self.default_kind = default_kind

    def absent(self, path: str, ctx: Context) -> Any:
        if self.optional:
            return None
        if self.default_kind is not None:
            return self.check({}, path, ctx)
        return super().absent(path, ctx)

    def describe(self) -> str:
        return f"a table with {self.discriminator} = " + " | ".join(repr(v) for v in self.variants)

    def check(self, value: Any, path: str, ctx: Context) -> Section:
        if not isinstance(value, Mapping):
            raise self.fail(value, path, ctx)
        key = _join(path, self.discriminator)
        if self.discriminator not in value and self.default_kind is None:
            raise ctx.error(key, f"missing required key (one of {', '.join(map(repr, self.variants))})")
        choice = value.get(self.discriminator, self.default_kind)
        if not isinstance(choice, str) or choice not in self.variants:
            raise ctx.error(key, f"{_show(choice)}: allowed: " + ", ".join(map(repr, self.variants)))
        body = {k: v for k, v in value.items() if k != self.discriminator}
        section = self.variants[choice].check(body, path, ctx)
        return Section({self.discriminator: choice, **section._values}, path)
