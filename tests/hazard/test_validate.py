"""``runout hazard validate`` on a small synthetic set: three AvaFrame-style cases on the parabola DEM
whose references are the point mass itself with one mu. Leave one out, the mu fitted on the two other
cases is that mu, so every prediction reproduces its reference."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest
from hz_scenes import ZERO_VISCOUS, write_avaframe_case, write_parabola_dem

from runout.cli.main import main

MU_TRUE = 0.35


def _reference(case_dir, mu):
    """The nominal point-mass field of the case with ``mu`` written as reference/<case>NullTest."""
    from runout.hazard.avaframe import avaframe_scene
    from runout.hazard.evaluate import HazardSetup
    from runout.hazard.study import hazard_fields
    from runout.scene.load import validate

    data = avaframe_scene(case_dir, calibrate=False)
    scene = validate(data, base_dir=case_dir).with_values({"effects.viscous_drag.b_per_unit_mass_per_s": 0.0})
    setup = HazardSetup(scene)
    ev = setup.evaluate([{"effects.friction.mu": mu}])
    field = hazard_fields(setup, ev.results, (50.0,), 50.0)["max_pressure_p50"]
    ref = case_dir / "reference" / f"{case_dir.name}NullTest"
    (ref / "aimec").mkdir(parents=True)
    setup.terrain.write_geotiff(np.nan_to_num(field, nan=0.0), ref / "rel_0_C_M_null_dfa_ppr.tif")
    run = setup.frame.runout(np.flatnonzero(np.nan_to_num(field) > 1.0))
    (ref / "aimec" / "aimec_summary.json").write_text(json.dumps(
        {"runoutAngle": run.runout_angle_deg, "sRunout": run.s_runout_m, "deltaSXY": run.delta_s_xy_m}))


@pytest.fixture(scope="module")
def cases(tmp_path_factory):
    root = tmp_path_factory.mktemp("cases")
    dem = write_parabola_dem(root / "parabola.tif")
    dirs = []
    for k, xs in enumerate([(40.0, 90.0), (100.0, 150.0), (160.0, 210.0)]):
        d = write_avaframe_case(root / f"case{k}", dem, release_x=xs)
        _reference(d, MU_TRUE)
        dirs.append(d)
    return dirs


def test_leave_one_out_recovers_a_shared_mu(cases, tmp_path, capsys):
    out = tmp_path / "val"
    argv = ["hazard", "validate", *map(str, cases), "--members", "4", "--out", str(out), "--set", ZERO_VISCOUS]
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert "| case0 | case0NullTest | pointmass |" in printed and "mean abs" in printed
    with (out / "validate.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert {r["model"] for r in rows} == {"pointmass", "pointmass-ab", "alphabeta"} and len(rows) == 9
    for r in rows:
        if r["model"] != "pointmass":
            assert np.isfinite(float(r["angle_error_deg"]))
            continue
        assert r["mu_from"] == "median of 2 same-class case(s)"   # the left-out case's own fit is not used
        assert float(r["mu"]) == pytest.approx(MU_TRUE, abs=0.01)
        assert abs(float(r["angle_error_deg"])) < 0.3           # 4 members spread mu by +-0.02, xi, thickness
        assert abs(float(r["distance_error_m"])) < 40.0
        assert float(r["iou"]) > 0.8
        assert abs(float(r["start_error_m"])) <= 5.0           # both start at the release top
    assert (out / "validate.md").read_text().startswith("| case | reference | model |")


def test_non_null_case_is_left_out_unless_named(cases, tmp_path, capsys):
    """A case whose reference is not a null test is left out (said so), and with too few cases a fitted
    model cannot be cross-validated: one line, exit 2."""
    ref = cases[0] / "reference" / "case0NullTest"
    other = cases[0].parent / "res_case"
    import shutil

    shutil.copytree(cases[0], other)
    shutil.move(other / "reference" / "case0NullTest", other / "reference" / "case0ResTest")
    p = next((other / "reference" / "case0ResTest").glob("*_ppr.tif"))
    p.rename(p.with_name("rel_0_C_M_res_dfa_ppr.tif"))
    assert ref.is_dir()
    code = main(["hazard", "validate", str(other), str(cases[1]), "--models", "pointmass", "--members", "2",
                 "--out", str(tmp_path / "v"), "--set", ZERO_VISCOUS])
    assert code == 2
    captured = capsys.readouterr()
    assert "res_case: left out: no null-test reference" in captured.out
    assert "give at least two" in captured.err and "\n" not in captured.err.strip()


def test_named_non_null_case_is_predicted_not_learnt_from(cases, tmp_path, capsys):
    """Named (DIR=REFERENCE), a res case takes part with the warning on its rows, and is not in the
    training set of the others."""
    import shutil

    other = cases[0].parent / "res_named"
    if not other.exists():
        shutil.copytree(cases[0], other)
        shutil.move(other / "reference" / "case0NullTest", other / "reference" / "case0ResTest")
        p = next((other / "reference" / "case0ResTest").glob("*_ppr.tif"))
        p.rename(p.with_name("rel_0_C_M_res_dfa_ppr.tif"))
    out = tmp_path / "v"
    code = main(["hazard", "validate", f"{other}=case0ResTest", str(cases[1]), str(cases[2]), "--models",
                 "pointmass", "--members", "2", "--out", str(out), "--set", ZERO_VISCOUS])
    assert code == 0
    assert capsys.readouterr().out.startswith("WARNING: reference case0ResTest is a res simulation")
    with (out / "validate.csv").open() as fh:
        rows = {r["case"]: r for r in csv.DictReader(fh)}
    assert rows["res_named"]["warning"].startswith("WARNING") and rows["res_named"]["sim_type"] == "res"
    assert rows["res_named"]["mu_from"] == "median of 2 same-class case(s)"
    assert rows["case1"]["mu_from"] == "median of 1 same-class case(s)"      # case2 only, not res_named
