"""The α–β model on an analytic profile (exact β point, regression and runout points) and on avaKot."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hz_scenes import AVAFRAME

from runout.analysis.alphabeta import (
    PARAMETER_SETS,
    Profile,
    alpha_beta,
    beta_index,
    crossing_s,
    quadratic_fit,
)
from runout.cli.main import main
from runout.errors import InputError

#: the parabola z = A s^2 + B s + C down to its vertex at s = 2000 m (slope 45 deg at the top)
A, B, C, DS = 2.5e-4, -1.0, 1000.0, 10.0


def parabola_profile(ds=DS):
    s = np.arange(0.0, 2000.0 + 0.5 * ds, ds)
    return Profile(s=s, x=s + 100.0, y=np.zeros_like(s), z=A * s * s + B * s + C, name="parabola")


def test_beta_point_regression_and_runout_points_are_exact_on_a_parabola():
    prof = parabola_profile()
    # segment into s_i slopes 1 - A (2 s_i - ds): first at or below tan 10 deg
    s_beta = DS * math.ceil((((1 - math.tan(math.radians(10))) / A) + DS) / 2 / DS)
    z_beta = A * s_beta ** 2 + B * s_beta + C
    beta = math.degrees(math.atan2(C - z_beta, s_beta))
    for name in ("austria", "austria_small", "norway"):
        p = PARAMETER_SETS[name]
        res = alpha_beta(prof, p)
        assert res.s_beta_m == pytest.approx(s_beta, abs=1e-9)
        assert res.beta_deg == pytest.approx(beta, abs=1e-9)
        assert res.z2_per_m == pytest.approx(2 * A, rel=1e-9)
        assert res.h0_m == pytest.approx(B * B / (4 * A), rel=1e-9)     # C - z(vertex)
        alpha = p.k1 * beta + p.k2 * 2 * A + p.k3 * B * B / (4 * A) + p.k4
        assert res.alpha_deg == pytest.approx(alpha, abs=1e-9)
        for key, j in (("alpha", 0), ("alpha+1sd", 1), ("alpha-1sd", -1), ("alpha-2sd", -2)):
            a = alpha + j * p.sd_deg
            s_exact = (-B - math.tan(math.radians(a))) / A            # line C - s tan a meets the parabola
            pt = res.points[key]
            assert pt["angle_deg"] == pytest.approx(a, abs=1e-12)
            if s_exact < prof.s[-1]:
                assert pt["s_m"] == pytest.approx(s_exact, abs=0.05)   # chord error A (ds/2)^2 / slope gap
                assert pt["x_m"] == pytest.approx(s_exact + 100.0, abs=0.05)
            else:
                assert math.isnan(pt["s_m"])                           # beyond the end of the path


def test_numbers_of_the_default_set_on_the_parabola():
    res = alpha_beta(parabola_profile(), PARAMETER_SETS["austria"])
    # beta = atan((1000 - 28.9) / 1660) = 30.32763; alpha = 1.05 beta - 3130 * 5e-4 - 2.38 = 27.89902
    assert res.beta_deg == pytest.approx(30.32763, abs=1e-5)
    assert res.alpha_deg == pytest.approx(27.89902, abs=1e-5)


def test_split_point_and_minimum_flat_distance():
    s = np.arange(0.0, 1001.0, 10.0)
    slope = np.full(s.size - 1, 30.0)          # slope of the segment into point i + 1 (degrees)
    slope[30:32] = 2.0                          # a 20 m bench: segments into 310 and 320 m
    slope[69:] = 2.0                            # the foot from 700 m on
    z = 1000.0 - np.concatenate([[0.0], np.cumsum(10.0 * np.tan(np.radians(slope)))])
    # the bench is 10 m long beyond its first point: not the beta point for ds_min = 30 m
    assert s[beta_index(s, z, 0.0, 30.0)] == 700.0
    assert s[beta_index(s, z, 0.0, 10.0)] == 310.0
    assert s[beta_index(s, z, 500.0, 10.0)] == 700.0                            # searched below the split
    with pytest.raises(InputError, match="no beta point"):
        beta_index(s[:60], z[:60], 0.0, 30.0)


def test_fit_and_crossing_helpers():
    s = np.linspace(0, 100, 11)
    z2, h0 = quadratic_fit(s, 3e-3 * s * s - s + 50)
    assert z2 == pytest.approx(6e-3) and h0 == pytest.approx(50 - (3e-3 * s * s - s + 50).min())
    plane = 100 - 0.5 * s
    assert math.isnan(crossing_s(s, plane, 10.0, 0.0))                          # a line above never meets


def test_ab_command_on_avakot(tmp_path, capsys):
    out = tmp_path / "ab"
    assert main(["ab", str(AVAFRAME / "avaKot"), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "ABKot" in text and "avaKotNullTest sRunout 1577.7" in text
    data = json.loads((out / "ab_results.json").read_text())
    (prof,) = data["profiles"]
    p = PARAMETER_SETS["austria"]
    assert prof["alpha_deg"] == pytest.approx(p.k1 * prof["beta_deg"] + p.k2 * prof["z2_per_m"] + p.k4)
    assert prof["s_beta_m"] > prof["s_split_m"]
    # the runout points are ordered: the smaller the angle the longer the runout
    pts = prof["points"]
    assert pts["alpha+1sd"]["s_m"] < pts["alpha"]["s_m"] < pts["alpha-1sd"]["s_m"] < pts["alpha-2sd"]["s_m"]
    assert (out / "ab_profile_ABKot.png").stat().st_size > 10_000
    assert (out / "ab_points.csv").read_text().count("\n") == 5


@pytest.mark.parametrize("case", ["avaKot", "avaGar"])
def test_agrees_with_avaframe_com2ab(case):
    """Against AvaFrame 2.1's own com2AB on the same inputs (tests/hazard/avaframe_com2ab.json, made by
    benchmarks/avaframe_com2ab.py): beta and alpha within 0.05 deg (its profile is interpolated
    bilinearly, ours bicubically); its runout station is the last profile point before the crossing,
    ours the interpolated crossing: ours lies 0-10 m (one resampling step; 2 m more allowed for the
    different profile interpolation) beyond; the same alpha_j
    lines leave the profile."""
    from pathlib import Path

    from runout.analysis.alphabeta_case import ab_for_avaframe

    ref = json.loads((Path(__file__).parent / "avaframe_com2ab.json").read_text())["profiles"]
    _, results = ab_for_avaframe(AVAFRAME / case)
    theirs = [v for k, v in ref.items() if k.startswith(case + ":")]
    assert len(results) == len(theirs)
    for (_, ours), th in zip(results, theirs):
        assert ours.beta_deg == pytest.approx(th["beta"], abs=0.05)
        assert ours.alpha_deg == pytest.approx(th["alpha"], abs=0.05)
        assert ours.s_beta_m == pytest.approx(th["s_beta"], abs=10.0)
        for key, tkey in (("alpha", "s_alpha"), ("alpha+1sd", "s_alphaP1SD"), ("alpha-1sd", "s_alphaM1SD"),
                          ("alpha-2sd", "s_alphaM2SD")):
            s_ours, s_theirs = ours.points[key]["s_m"], th[tkey]
            if s_theirs is None:
                assert math.isnan(s_ours)
            else:
                assert 0.0 <= s_ours - s_theirs <= 10.0 + 2.0
