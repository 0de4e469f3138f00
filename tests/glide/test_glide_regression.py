"""Least squares with the ANOVA table (the paper's Table 3 layout), the published formula, the inverse."""

import math

import numpy as np
import pytest

from runout.errors import InputError
from runout.glide.paper import paper_row_check
from runout.glide.regression import PAPER_FORMULA, PAPER_FORMULA_ROUNDED, LinearFormula, ols, viscosity_from_factors

# a hand-checked data set: orthogonal, centred regressors, 6 observations, 3 coefficients (3 residual df)
X_HAND = np.array([[-1, -1], [1, -1], [-1, 1], [1, 1], [0, 0], [0, 0]], dtype=float)
Y_HAND = np.array([1, 5, 3, 9, 4, 6], dtype=float)


def t3_two_sided(t):
    """P(|T| > t) for Student's t with 3 degrees of freedom, in closed form."""
    u = t / math.sqrt(3.0)
    return 1.0 - (2.0 / math.pi) * (math.atan(u) + u / (1.0 + u * u))


def test_hand_checked_data_set():
    """By hand: c = (14/3, 5/2, 3/2); SSR = 34, SSE = 10/3, SST = 112/3; F = 15.3 on (2, 3) df;
    P(F > f) = (1 + 2f/3)^(-3/2) for 2 and 3 df; se = s/sqrt(4) for the slopes, s/sqrt(6) for the intercept."""
    r = ols(X_HAND, Y_HAND, ("a", "b"))
    assert r.coefficients == pytest.approx([14 / 3, 2.5, 1.5], rel=1e-13)
    assert (r.ss_regression, r.ss_residual, r.ss_total) == pytest.approx((34.0, 10 / 3, 112 / 3), rel=1e-13)
    assert (r.df_regression, r.df_residual, r.observations) == (2, 3, 6)
    assert (r.ms_regression, r.ms_residual) == pytest.approx((17.0, 10 / 9), rel=1e-13)
    assert r.f_statistic == pytest.approx(15.3, rel=1e-13)
    assert r.significance_f == pytest.approx((1 + 2 * 15.3 / 3) ** -1.5, rel=1e-10)
    assert r.r_squared == pytest.approx(51 / 56, rel=1e-13)
    assert r.multiple_r == pytest.approx(math.sqrt(51 / 56), rel=1e-13)
    assert r.adjusted_r_squared == pytest.approx(143 / 168, rel=1e-13)
    assert r.standard_error == pytest.approx(math.sqrt(10) / 3, rel=1e-13)
    se = [math.sqrt(5 / 27), math.sqrt(5 / 18), math.sqrt(5 / 18)]
    assert r.std_errors == pytest.approx(se, rel=1e-12)
    t = [14 / 3 / se[0], 2.5 / se[1], 1.5 / se[2]]
    assert r.t_stats == pytest.approx(t, rel=1e-12)
    assert r.p_values == pytest.approx([t3_two_sided(v) for v in t], rel=1e-9)
    t_crit = 3.182446305284263  # t(0.975, 3)
    assert r.lower_95 == pytest.approx(np.array([14 / 3, 2.5, 1.5]) - t_crit * np.array(se), rel=1e-9)
    assert r.upper_95 == pytest.approx(np.array([14 / 3, 2.5, 1.5]) + t_crit * np.array(se), rel=1e-9)
    assert r.residuals == pytest.approx(np.array([1, -2, -2, 1, -2, 4]) / 3, abs=1e-13)
    # the spreadsheet rows carry the same numbers
    assert dict(r.statistics_rows())["Observations"] == 6
    anova = r.anova_rows()
    assert anova[0][4] == pytest.approx(15.3) and anova[2][1] == 5 and anova[1][4] is None
    assert [row[0] for row in r.coefficient_rows()] == ["Intercept", "a", "b"]


def test_against_an_independent_least_squares_solution():
    """Random data: coefficients against numpy.linalg.lstsq, standard errors against the normal equations."""
    rng = np.random.default_rng(5)
    X = rng.normal(size=(9, 2)) * [0.5, 0.1] + [2.0, 0.8]
    y = 2300 * X[:, 0] - 6600 * X[:, 1] + 1380 + rng.normal(scale=30.0, size=9)
    r = ols(X, y, ("N", "K"))
    A = np.column_stack([np.ones(9), X])
    coef, ss_res, rank, _ = np.linalg.lstsq(A, y, rcond=None)
    assert rank == 3
    assert r.coefficients == pytest.approx(coef, rel=1e-10)
    assert r.ss_residual == pytest.approx(float(ss_res[0]), rel=1e-10)
    s2 = float(ss_res[0]) / (9 - 3)
    assert r.std_errors == pytest.approx(np.sqrt(s2 * np.diag(np.linalg.inv(A.T @ A))), rel=1e-8)
    assert r.r_squared == pytest.approx(np.corrcoef(A @ coef, y)[0, 1] ** 2, rel=1e-10)
    assert r.predict(X[:, 0], X[:, 1]) == pytest.approx(A @ coef, rel=1e-12)


def test_degenerate_data_are_one_line_errors():
    with pytest.raises(InputError, match="need at least 4"):
        ols(X_HAND[:3], Y_HAND[:3])
    collinear = np.column_stack([X_HAND[:, 0], 2 * X_HAND[:, 0]])
    with pytest.raises(InputError, match="collinear"):
        ols(collinear, Y_HAND, ("N", "K"))
    with pytest.raises(InputError, match="non-finite"):
        ols(X_HAND, np.r_[Y_HAND[:-1], np.nan])


def test_published_formula_contradicts_its_own_row():
    """The paper's formula at its mu_p = 250 row (N = 1.5964, K = 0.7724) gives -62.3 Pa s."""
    check = paper_row_check()
    assert check["N"] == pytest.approx(1.5963668428, abs=1e-10)
    assert check["mu_p_published_formula_pa_s"] == pytest.approx(-62.295, abs=1e-3)
    assert PAPER_FORMULA(1.5964, 0.7724) == pytest.approx(-62.3, abs=0.1)
    assert PAPER_FORMULA_ROUNDED(check["N"], check["K"]) == pytest.approx(-46.17, abs=0.01)
    assert check["residual_pa_s"] < -300.0
    # what the row would need for the formula to return 250
    assert PAPER_FORMULA(check["N_needed_at_row_K"], check["K"]) == pytest.approx(250.0, rel=1e-12)
    assert PAPER_FORMULA(check["N"], check["K_needed_at_row_N"]) == pytest.approx(250.0, rel=1e-12)


def test_inverse_with_range_warnings():
    formula = LinearFormula((500.0, 800.0), -2000.0)
    inside = viscosity_from_factors(4.0, 0.7, formula, (2.0, 5.0), (0.6, 1.1))
    assert inside.mu_p == pytest.approx(500 * 4 + 800 * 0.7 - 2000) and inside.warnings == ()
    outside = viscosity_from_factors(1.6, 0.77, formula, (2.0, 5.0), (0.6, 1.1))
    assert len(outside.warnings) == 2
    assert "N = 1.6 is outside the fitted range" in outside.warnings[0]
    assert "not positive" in outside.warnings[1]
    for N, K, fragment in ((0.9, 0.7, "N = 0.9"), (2.0, 0.0, "K = 0.0"), (float("inf"), 0.7, "finite")):
        with pytest.raises(InputError, match=fragment):
            viscosity_from_factors(N, K, formula)


def test_formula_text():
    assert PAPER_FORMULA.text() == "mu_p = 2303.828 N - 6636.96 K + 1386.31"
    assert PAPER_FORMULA_ROUNDED.text() == "mu_p = 2300 N - 6600 K + 1380"
