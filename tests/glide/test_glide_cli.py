"""``runout glide``: products of a small study, the inverse, and one-line errors (exit 2) for bad input."""

import csv
import json

import pytest

from runout.cli.main import main

SMALL = ["--set", "numerics.l0_m=0.002", "--set", "numerics.dt_max_s=4.0", "--set", "numerics.t_end_s=60.0",
         "--mu-p", "250,500,1000,1500", "--no-progress"]


@pytest.fixture(scope="module")
def study_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("glide")
    assert main(["glide", *SMALL, "--no-sensitivity", "--inverse", "3.0", "0.75", "--out", str(out)]) == 0
    return out


def test_products(study_dir):
    for name in ("table2.csv", "table3.csv", "sensitivity.csv", "report.md", "summary.json", "scene.toml",
                 "block.png", "tracer.png", "factors.png", "regression.png"):
        assert (study_dir / name).is_file(), name
    with open(study_dir / "table2.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert [float(r["mu_p_pa_s"]) for r in rows] == [250.0, 500.0, 1000.0, 1500.0]
    summary = json.loads((study_dir / "summary.json").read_text())
    assert summary["settings"]["snow_type"] == "compacted" and summary["settings"]["yield_stress_pa"] == 2326.0
    assert summary["regression"]["anova"][1]["df"] == 1
    slopes = summary["formula"]["slopes"]
    fitted = summary["regression"]["fitted"]
    assert fitted[0] == pytest.approx(slopes["N"] * float(rows[0]["N"]) + slopes["K"] * float(rows[0]["K"])
                                      + summary["formula"]["intercept"], rel=1e-9)
    assert summary["paper_row_check"]["mu_p_published_formula_pa_s"] == pytest.approx(-62.295, abs=1e-3)
    assert summary["inverse"]["paper"]["mu_p_pa_s"] == pytest.approx(2303.828 * 3 - 6636.96 * 0.75 + 1386.31)
    table3 = (study_dir / "table3.csv").read_text()
    for label in ("Multiple R", "Adjusted R Square", "Significance F", "Intercept", "P-value"):
        assert label in table3
    report = (study_dir / "report.md").read_text()
    assert "Table 2" in report and "Table 3" in report and "-62.3 Pa s" in report and "![block.png]" in report


def test_inverse_from_a_previous_study(study_dir, capsys):
    assert main(["glide", "--inverse", "3.0", "0.75", "--from", str(study_dir)]) == 0
    out = capsys.readouterr().out
    summary = json.loads((study_dir / "summary.json").read_text())
    assert f"{summary['inverse']['ours']['mu_p_pa_s']:.1f} Pa s" in out
    assert "paper's formula: mu_p = 3320.1 Pa s" in out


@pytest.mark.parametrize("argv, fragment", [
    (["--mu-p", "250,abc,500,750"], "'abc' is not a number"),
    (["--mu-p", "250,500"], "at least 4 distinct"),
    (["--mu-p", "250,-500,750,1000"], "must be a positive number"),
    (["--snow-type", "powder"], "snow type 'powder' not in the table"),
    (["--scene", "dam_break"], "case kind 'glide_box'"),
    (["--beta", "-1"], "--beta -1.0: must be a positive number"),
    (["--calibrate-row", "250,9.8,3.3"], "expected at least 4 values"),
    (["--inverse", "0.8", "0.7"], "N = 0.8: a glide factor is >= 1"),
    (["--from", "somewhere"], "--from DIR is only used with --inverse"),
    (["--set", "numerics.l0_m=0.0013"], "l0_m"),
    (["--calibrate", "everything"], "invalid choice"),
    (["--inverse", "1.5", "x"], "invalid float value"),
])
def test_bad_input_is_one_line_and_exit_2(argv, fragment, capsys, tmp_path):
    assert exit_code(["glide", *argv, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert fragment in err and len(err.splitlines()) == 1, err


def test_bad_snow_table_and_missing_study(tmp_path, capsys):
    bad = tmp_path / "snow.csv"
    bad.write_text("snow_type,density_kg_per_m3,shear_strength_pa\nwet,350,lots\n", encoding="utf-8")
    assert main(["glide", "--snow-table", str(bad), "--snow-type", "wet", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert str(bad) in err and "line 2, column 'shear_strength_pa': 'lots' is not a number" in err
    assert len(err.splitlines()) == 1
    assert main(["glide", "--inverse", "1.6", "0.77", "--from", str(tmp_path / "none")]) == 2
    assert "summary.json: not found" in capsys.readouterr().err


def exit_code(argv) -> int:
    """The CLI's exit code, whether it returns it or argparse exits with it."""
    try:
        return main(argv)
    except SystemExit as exc:
        return int(exc.code)


def test_resume_reuses_the_saved_runs(study_dir):
    before = (study_dir / "table2.csv").read_text()
    assert len(list((study_dir / "runs").glob("*.npz"))) == 4
    assert main(["glide", *SMALL, "--no-sensitivity", "--no-figures", "--resume", "--out", str(study_dir)]) == 0
    assert (study_dir / "table2.csv").read_text() == before   # same runs, same wall times: loaded, not rerun
