r"""The snow-property table: density and shear strength by snow type (hardness and tensile strength optional).

The paper's Table 1 (means of measurements at Yuzawa, Niigata, 1989-90 and Shiozawa, 1996) is lost
from its text. The table shipped here (``snow_properties.csv``, package data) gives, for the Japanese
snow classes (新雪 new snow, こしまり雪 lightly compacted, しまり雪 compacted, ざらめ雪 granular) mapped to
the grain shapes PP, DF, RG and MF, the shear strength of the grain-type regressions
:math:`\tau = A\,(\rho/917)^B` (kPa) that SNOWPACK (WSL-SLF, ``StabilityAlgorithms::
setShearStrengthDEFAULT``) implements and cites to Jamieson & Johnston (1998, Ann. Glaciol. 26, 296-302;
2001, Ann. Glaciol. 32, 59-69): PP A = 2.85, B = 1.13; DF 8.75, 1.54; RG 7.39, 1.20; MF 21.0, 1.24. The
density of each row is a representative value chosen for its class, with no source: give a measured
density (``--density``) or your own table (``--snow-table``). An earlier version listed tensile strengths
and hand hardness indices written from memory; they had no verified source and were removed (the columns
stay, empty, for a user's own table).

Only the shear strength enters the study (as the Bingham yield value τ_y, as in the paper) and, unless
overridden, the density. In the glide box the shear stress stays near ρ g h sin θ ≈ 20 Pa, far below
every τ_y here: the snow stays unyielded and the yield value does not change the result.

Columns: ``snow_type`` (key), ``density_kg_per_m3`` (0 < ρ <= 917), ``shear_strength_pa`` (> 0) are
required; ``tensile_strength_pa`` (> 0) and ``hand_hardness_index`` (1 ... 6) are checked when present
and may be empty; any other column (``name_ja``, ``basis``, ``source``...) is kept as text.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from runout.errors import InputError

REQUIRED = ("snow_type", "density_kg_per_m3", "shear_strength_pa")
OPTIONAL_NUMBERS = ("tensile_strength_pa", "hand_hardness_index")
ICE_DENSITY = 917.0
DEFAULT_SNOW_TYPE = "compacted"


@dataclass(frozen=True)
class SnowType:
    """One row of the snow-property table (SI units)."""

    name: str
    density_kg_per_m3: float
    shear_strength_pa: float
    tensile_strength_pa: float | None = None
    hand_hardness_index: float | None = None
    text: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {"snow_type": self.name, "density_kg_per_m3": self.density_kg_per_m3,
                "shear_strength_pa": self.shear_strength_pa, "tensile_strength_pa": self.tensile_strength_pa,
                "hand_hardness_index": self.hand_hardness_index, **self.text}


@dataclass(frozen=True)
class SnowTable:
    """Snow types by name, and the file they came from."""

    types: dict
    source: str

    def get(self, name: str) -> SnowType:
        if name not in self.types:
            raise InputError(f"{self.source}: snow type {name!r} not in the table (has: {', '.join(self.types)})")
        return self.types[name]

    def __iter__(self):
        return iter(self.types.values())

    def __len__(self) -> int:
        return len(self.types)


def default_table_path():
    return resources.files("runout.glide").joinpath("snow_properties.csv")


def _number(source: str, line: int, column: str, text: str, *, minimum: float | None = None,
            maximum: float | None = None, exclusive: bool = True) -> float:
    where = f"{source}: line {line}, column {column!r}"
    try:
        value = float(text)
    except ValueError:
        raise InputError(f"{where}: {text!r} is not a number") from None
    if not math.isfinite(value):
        raise InputError(f"{where}: {text!r} is not a finite number")
    if minimum is not None and (value <= minimum if exclusive else value < minimum):
        raise InputError(f"{where}: {text!r} must be {'>' if exclusive else '>='} {minimum:g}")
    if maximum is not None and value > maximum:
        raise InputError(f"{where}: {text!r} must be <= {maximum:g}")
    return value


def parse_snow_table(text: str, source: str) -> SnowTable:
    """Validate the CSV ``text``; errors name ``source``, the line and the column."""
    rows = list(csv.reader(text.splitlines()))
    rows = [(i + 1, r) for i, r in enumerate(rows) if any(c.strip() for c in r)]
    if not rows:
        raise InputError(f"{source}: empty snow table (expected a header with {', '.join(REQUIRED)})")
    header_line, header = rows[0]
    header = [h.strip() for h in header]
    missing = [c for c in REQUIRED if c not in header]
    if missing:
        raise InputError(f"{source}: line {header_line}: missing column(s) {', '.join(missing)} "
                         f"(required: {', '.join(REQUIRED)})")
    dup = sorted({h for h in header if header.count(h) > 1})
    if dup:
        raise InputError(f"{source}: line {header_line}: duplicate column(s) {', '.join(dup)}")
    if len(rows) == 1:
        raise InputError(f"{source}: no snow types below the header")
    types: dict = {}
    for line, row in rows[1:]:
        if len(row) != len(header):
            raise InputError(f"{source}: line {line}: {len(row)} fields, the header has {len(header)}")
        cells = {h: c.strip() for h, c in zip(header, row)}
        name = cells["snow_type"]
        if not name:
            raise InputError(f"{source}: line {line}, column 'snow_type': empty name")
        if name in types:
            raise InputError(f"{source}: line {line}, column 'snow_type': {name!r} appears twice")
        rho = _number(source, line, "density_kg_per_m3", cells["density_kg_per_m3"], minimum=0.0,
                      maximum=ICE_DENSITY)
        tau = _number(source, line, "shear_strength_pa", cells["shear_strength_pa"], minimum=0.0)
        optional = {}
        for col in OPTIONAL_NUMBERS:
            if col in cells and cells[col]:
                if col == "hand_hardness_index":
                    optional[col] = _number(source, line, col, cells[col], minimum=1.0, maximum=6.0,
                                            exclusive=False)
                else:
                    optional[col] = _number(source, line, col, cells[col], minimum=0.0)
        text_cols = {h: c for h, c in cells.items() if h not in REQUIRED and h not in OPTIONAL_NUMBERS}
        types[name] = SnowType(name, rho, tau, optional.get("tensile_strength_pa"),
                               optional.get("hand_hardness_index"), text_cols)
    return SnowTable(types, source)


def load_snow_table(path: str | Path | None = None) -> SnowTable:
    """The snow-property table: the shipped one (``path=None``) or a user's CSV."""
    if path is None:
        ref = default_table_path()
        return parse_snow_table(ref.read_text(encoding="utf-8"), "snow_properties.csv (package data)")
    p = Path(path).expanduser()
    if not p.is_file():
        raise InputError(f"{p}: snow table not found")
    try:
        text = p.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{p}: cannot read the snow table: {exc}") from None
    return parse_snow_table(text, str(p))
