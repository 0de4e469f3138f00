"""The scene schema: types, ranges, defaults, unknown keys, one-line messages naming the key path."""

import pytest

from runout.errors import InputError
from runout.schema import Array, Boolean, Context, FilePath, Integer, Number, OneOf, Section, String, Table

CTX = Context(source="s.toml")

SPEC = Table({
    "slope_deg": Number("slope (deg)", minimum=0, exclusive_maximum=90, default=30.0),
    "count": Integer("how many", minimum=1),
    "flag": Boolean("a switch", default=False),
    "mode": String("mode", choices=("a", "b"), default="a"),
    "xy_m": Array(Number("coordinate (m)"), length=2, optional=True),
    "inner": Table({"k_per_m": Number("k", default=1.0)}),
    "shape": OneOf({"disc": Table({"radius_m": Number("r", exclusive_minimum=0)}),
                    "box": Table({"side_m": Number("s", default=2.0)})}, default_kind="box"),
})


def check(data):
    return SPEC.check(data, "", CTX)


def test_defaults_fill_in_and_sections_are_read_only():
    s = check({"count": 3})
    assert s.slope_deg == 30.0 and s.count == 3 and s.flag is False and s.mode == "a"
    assert s.xy_m is None and s.inner.k_per_m == 1.0
    assert s.shape.kind == "box" and s.shape.side_m == 2.0
    with pytest.raises(AttributeError):
        s.count = 4
    assert s.to_dict() == {"slope_deg": 30.0, "count": 3, "flag": False, "mode": "a",
                           "inner": {"k_per_m": 1.0}, "shape": {"kind": "box", "side_m": 2.0}}


def test_integers_are_accepted_as_numbers_and_converted():
    s = check({"count": 1, "slope_deg": 45})
    assert isinstance(s.slope_deg, float) and s.slope_deg == 45.0


@pytest.mark.parametrize("data, fragments", [
    ({"count": 1, "slop_deg": 3}, ["s.toml", "'slop_deg'", "unknown key", "slope_deg"]),
    ({}, ["'count'", "missing required key", "integer >= 1"]),
    ({"count": 0}, ["'count'", "0", "out of range", ">= 1"]),
    ({"count": 1.5}, ["'count'", "expected integer", "number"]),
    ({"count": True}, ["'count'", "expected integer", "boolean"]),
    ({"count": 1, "slope_deg": 90}, ["'slope_deg'", "90", "< 90"]),
    ({"count": 1, "slope_deg": "30"}, ["'slope_deg'", "'30'", "expected number", "string"]),
    ({"count": 1, "mode": "c"}, ["'mode'", "'c'", "'a', 'b'"]),
    ({"count": 1, "xy_m": [1.0]}, ["'xy_m'", "length 1", "length 2"]),
    ({"count": 1, "xy_m": [1.0, "x"]}, ["'xy_m[1]'", "expected number"]),
    ({"count": 1, "inner": {"q": 1}}, ["'inner.q'", "unknown key", "k_per_m"]),
    ({"count": 1, "inner": 5}, ["'inner'", "expected table"]),
    ({"count": 1, "shape": {"kind": "star"}}, ["'shape.kind'", "'star'", "'disc', 'box'"]),
    ({"count": 1, "shape": {"kind": "disc"}}, ["'shape.radius_m'", "missing required key"]),
    ({"count": 1, "shape": {"kind": "disc", "radius_m": -1}}, ["'shape.radius_m'", "> 0"]),
    ({"count": 1, "flag": 1}, ["'flag'", "expected boolean"]),
])
def test_bad_values_give_one_line_naming_key_value_and_allowed(data, fragments):
    with pytest.raises(InputError) as info:
        check(data)
    message = str(info.value)
    assert "\n" not in message
    for fragment in fragments:
        assert fragment in message, (fragment, message)


def test_non_finite_numbers_are_rejected():
    with pytest.raises(InputError, match="must be finite"):
        check({"count": 1, "slope_deg": float("nan")})


def test_file_paths_resolve_against_the_scene_directory(tmp_path):
    (tmp_path / "dem.asc").write_text("x")
    spec = Table({"path": FilePath("dem", suffixes=(".asc", ".tif"))})
    ctx = Context(source="s.toml", base_dir=tmp_path)
    assert spec.check({"path": "dem.asc"}, "", ctx).path == str(tmp_path / "dem.asc")
    with pytest.raises(InputError, match="file not found"):
        spec.check({"path": "missing.asc"}, "", ctx)
    with pytest.raises(InputError, match=r"\.asc/\.tif"):
        spec.check({"path": "dem.png"}, "", ctx)


def test_cross_field_checks_run_after_validation():
    def ordered(section, path, ctx):
        if section.lo >= section.hi:
            raise ctx.error(f"{path}.hi", "must be > lo")

    spec = Table({"lo": Number(), "hi": Number()}, checks=(ordered,))
    assert spec.check({"lo": 1, "hi": 2}, "box", CTX).hi == 2.0
    with pytest.raises(InputError, match="'box.hi': must be > lo"):
        spec.check({"lo": 3, "hi": 2}, "box", CTX)


def test_section_replace_and_mapping_protocol():
    s = Section({"a": 1, "b": (1, 2)}, "t")
    assert dict(s) == {"a": 1, "b": (1, 2)} and s.to_dict() == {"a": 1, "b": [1, 2]}
    assert s.replace(a=5).a == 5 and s.a == 1
    with pytest.raises(AttributeError, match="'t' has no key 'zz'"):
        s.zz
