"""Glide factor N, creep factor K and tan beta (paper eqs 9-11, physics.md 4.1) on the paper's example."""

import math

import pytest

from runout.errors import InputError
from runout.glide.factors import FORMS, glide_creep_factors

EXACT = (47 / 4800, 16 / 4800, 15 / 4800)


def test_paper_example_to_ten_digits():
    """U_a = 47/4800, U_g = 16/4800, V_a = 15/4800 m at 30 deg: the printed values to 1e-10."""
    f = glide_creep_factors(*EXACT, 30.0)
    assert f.tan_beta == pytest.approx(0.4838709677, abs=1e-10)
    assert f.N == pytest.approx(1.5963668428, abs=1e-10)
    assert f.K == pytest.approx(0.7723958041, abs=1e-10)
    # the paper prints N = 1.596366843, K = 0.772395804 (9 decimals)
    assert round(f.N, 9) == 1.596366843 and round(f.K, 9) == 0.772395804


def test_paper_rounded_inputs():
    """The rounded displacements the paper prints give N = 1.596268, K = 0.772436 (physics.md 4.1)."""
    f = glide_creep_factors(0.009792, 0.003333, 0.003125, 30.0)
    assert f.N == pytest.approx(1.596268, abs=1e-6)
    assert f.K == pytest.approx(0.772436, abs=1e-6)
    assert f.tan_beta == pytest.approx(0.483821, abs=1e-6)
    # the paper's printed tan(beta) = 0.48387 is that of the exact inputs, not of the rounded ones
    assert glide_creep_factors(*EXACT, 30.0).tan_beta == pytest.approx(0.48387, abs=1e-5)


def test_forms_coincide_at_30_degrees_and_differ_elsewhere():
    a, b = (glide_creep_factors(*EXACT, 30.0, form=form) for form in FORMS)
    assert a.N == pytest.approx(b.N, rel=1e-14) and a.K == pytest.approx(b.K, rel=1e-14)
    # at Matsushita et al.'s 40 deg slope, evaluated by hand from the two readings
    a, b = (glide_creep_factors(*EXACT, 40.0, form=form) for form in FORMS)
    th = math.radians(40.0)
    creep, tb = 31 / 4800, 15 / 31
    assert a.N == pytest.approx(math.sqrt(1 + 3 * 16 / 31), rel=1e-14)     # slope-independent in eq. (9)
    assert b.N == pytest.approx(math.sqrt(1 + (16 / 4800) / (math.tan(th) ** 2 * creep)), rel=1e-14)
    assert a.K == pytest.approx(math.sin(2 * th) / 3 * math.sqrt(2 / (math.tan(th) * tb)), rel=1e-14)
    assert b.K == pytest.approx(math.sqrt(math.sin(2 * th) / (3 * tb)), rel=1e-14)
    assert abs(a.N - b.N) > 0.2 and abs(a.K - b.K) > 0.05


def test_units_do_not_matter():
    mm = glide_creep_factors(*(1e3 * v for v in EXACT), 30.0)
    m = glide_creep_factors(*EXACT, 30.0)
    assert mm.N == pytest.approx(m.N, rel=1e-14) and mm.K == pytest.approx(m.K, rel=1e-14)


@pytest.mark.parametrize("args, fragment", [
    ((1.0, 1.0, 0.1, 30.0), "U_a > U_g"),
    ((1.0, 2.0, 0.1, 30.0), "U_a > U_g"),
    ((1.0, -0.1, 0.1, 30.0), "glide must not be negative"),
    ((1.0, 0.5, 0.0, 30.0), "settlement must be positive"),
    ((1.0, 0.5, 0.1, 0.0), "between 0 and 90"),
    ((1.0, 0.5, 0.1, 90.0), "between 0 and 90"),
    ((float("nan"), 0.5, 0.1, 30.0), "finite"),
    (("x", 0.5, 0.1, 30.0), "expected a number"),
])
def test_bad_inputs_are_one_line_errors(args, fragment):
    with pytest.raises(InputError, match=fragment) as info:
        glide_creep_factors(*args)
    assert "\n" not in str(info.value)


def test_unknown_form():
    with pytest.raises(InputError, match="allowed: paper, cot"):
        glide_creep_factors(*EXACT, 30.0, form="haefeli")
