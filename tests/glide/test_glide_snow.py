"""The snow-property table: the shipped package data and the validation of a user's CSV."""

import pytest

from runout.errors import InputError
from runout.glide.snow import ICE_DENSITY, REQUIRED, load_snow_table, parse_snow_table

HEADER = "snow_type,density_kg_per_m3,shear_strength_pa,tensile_strength_pa,hand_hardness_index,source\n"


def test_shipped_table_has_sources_and_plausible_values():
    table = load_snow_table()
    assert {"new", "lightly_compacted", "compacted", "granular"} <= set(table.types)
    densities = [table.get(n).density_kg_per_m3 for n in ("new", "lightly_compacted", "compacted")]
    assert densities == sorted(densities)               # denser with compaction
    regressions = {"PP": (2.85, 1.13), "DF": (8.75, 1.54), "RG": (7.39, 1.20), "MF": (21.0, 1.24)}
    for snow in table:
        assert 0 < snow.density_kg_per_m3 < ICE_DENSITY
        # every shear strength is the cited grain-type regression (SNOWPACK's setShearStrengthDEFAULT,
        # Jamieson & Johnston 1998, 2001) at the row's density, to the Pa it is rounded to
        a, b = regressions[snow.text["grain_shape_icssg"]]
        assert snow.shear_strength_pa == pytest.approx(a * 1e3 * (snow.density_kg_per_m3 / ICE_DENSITY) ** b, abs=0.5)
        assert snow.tensile_strength_pa is None and snow.hand_hardness_index is None   # no verified source
        assert "Jamieson & Johnston" in snow.text["source"] and "not from a source" in snow.text["basis"]
    # the default snow type is the one of the default scene (350 kg/m^3)
    assert table.get("compacted").density_kg_per_m3 == 350.0


def test_user_table(tmp_path):
    path = tmp_path / "mine.csv"
    path.write_text(HEADER + "layer3,420,5100,,4,pit 2024-02-01\n", encoding="utf-8")
    snow = load_snow_table(path).get("layer3")
    assert (snow.density_kg_per_m3, snow.shear_strength_pa, snow.hand_hardness_index) == (420.0, 5100.0, 4.0)
    assert snow.tensile_strength_pa is None and snow.text["source"] == "pit 2024-02-01"


@pytest.mark.parametrize("body, fragment", [
    ("snow_type,density_kg_per_m3\nx,300\n", "line 1: missing column(s) shear_strength_pa"),
    (HEADER + "a,abc,100,,,\n", "line 2, column 'density_kg_per_m3': 'abc' is not a number"),
    (HEADER + "a,300,-5,,,\n", "line 2, column 'shear_strength_pa': '-5' must be > 0"),
    (HEADER + "a,300,100,,,\nb,1200,100,,,\n", "line 3, column 'density_kg_per_m3': '1200' must be <= 917"),
    (HEADER + "a,300,100,,9,\n", "column 'hand_hardness_index': '9' must be <= 6"),
    (HEADER + "a,300,100,nan,,\n", "column 'tensile_strength_pa': 'nan' is not a finite number"),
    (HEADER + "a,300,100,,,\na,310,100,,,\n", "line 3, column 'snow_type': 'a' appears twice"),
    (HEADER + "a,300,100\n", "line 2: 3 fields, the header has 6"),
    (HEADER + ",300,100,,,\n", "line 2, column 'snow_type': empty name"),
    (HEADER, "no snow types below the header"),
    ("", "empty snow table"),
])
def test_bad_tables_name_file_line_and_column(tmp_path, body, fragment):
    path = tmp_path / "bad.csv"
    path.write_text(body, encoding="utf-8")
    with pytest.raises(InputError) as info:
        load_snow_table(path)
    message = str(info.value)
    assert str(path) in message and fragment in message and "\n" not in message


def test_missing_file_and_unknown_type(tmp_path):
    with pytest.raises(InputError, match="snow table not found"):
        load_snow_table(tmp_path / "nope.csv")
    with pytest.raises(InputError, match=r"snow type 'powder' not in the table \(has: new"):
        load_snow_table().get("powder")
    assert parse_snow_table("snow_type,density_kg_per_m3,shear_strength_pa\nq,100,50\n", "<t>").get("q")
    assert REQUIRED == ("snow_type", "density_kg_per_m3", "shear_strength_pa")
