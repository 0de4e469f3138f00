"""Multiple linear regression by least squares with the statistics of a spreadsheet's regression tool.

The paper fits μ_p = c1 N + c2 K + c0 over its six runs and prints (its Table 3) the regression
statistics, the ANOVA table and the coefficients with standard errors, t and p-values, as Excel's
"Regression" analysis tool lays them out. For n observations and k regressors (p = k + 1 coefficients):

.. math::

    \\hat c = \\arg\\min \\lVert y - X c\\rVert^2, \\quad
    SS_{res} = \\sum (y - X\\hat c)^2, \\quad SS_{tot} = \\sum (y - \\bar y)^2, \\quad
    SS_{reg} = SS_{tot} - SS_{res}

    R^2 = SS_{reg}/SS_{tot}, \\quad R = \\sqrt{R^2}, \\quad
    \\bar R^2 = 1 - (1 - R^2)\\frac{n - 1}{n - k - 1}, \\quad
    s = \\sqrt{SS_{res}/(n - k - 1)}

    F = \\frac{SS_{reg}/k}{SS_{res}/(n - k - 1)}, \\quad
    \\text{Significance F} = P(F_{k, n-k-1} > F)

    \\operatorname{se}(\\hat c) = s\\sqrt{\\operatorname{diag}(X^TX)^{-1}}, \\quad
    t = \\hat c/\\operatorname{se}, \\quad p = 2 P(T_{n-k-1} > |t|)

Solved through a QR factorisation of X (no normal equations); the distributions come from
``scipy.stats``. With six runs and three coefficients the residual has 3 degrees of freedom.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from runout.errors import InputError


@dataclass(frozen=True)
class Regression:
    """Least-squares fit ``y = intercept + Σ coef_j x_j`` with its statistics.

    Attributes
    ----------
    names : tuple of str
        Regressor names (e.g. ``("N", "K")``); the intercept is reported as ``"Intercept"``.
    coefficients : ndarray of shape (k + 1,)
        Intercept first, then one per regressor.
    std_errors, t_stats, p_values, lower_95, upper_95 : ndarray of shape (k + 1,)
        Same order as ``coefficients``.
    multiple_r, r_squared, adjusted_r_squared, standard_error : float
    observations, df_regression, df_residual : int
    ss_regression, ss_residual, ss_total, ms_regression, ms_residual, f_statistic, significance_f : float
    fitted, residuals : ndarray of shape (n,)
    x_min, x_max : ndarray of shape (k,)
        Range of each regressor over the data (the inverse warns outside it).
    """

    names: tuple
    coefficients: np.ndarray
    std_errors: np.ndarray
    t_stats: np.ndarray
    p_values: np.ndarray
    lower_95: np.ndarray
    upper_95: np.ndarray
    multiple_r: float
    r_squared: float
    adjusted_r_squared: float
    standard_error: float
    observations: int
    df_regression: int
    df_residual: int
    ss_regression: float
    ss_residual: float
    ss_total: float
    ms_regression: float
    ms_residual: float
    f_statistic: float
    significance_f: float
    fitted: np.ndarray
    residuals: np.ndarray
    x_min: np.ndarray
    x_max: np.ndarray
    response: str = "y"

    @property
    def intercept(self) -> float:
        return float(self.coefficients[0])

    @property
    def slopes(self) -> np.ndarray:
        return self.coefficients[1:]

    def formula(self) -> "LinearFormula":
        """The fitted equation as a :class:`LinearFormula`."""
        return LinearFormula(tuple(float(c) for c in self.slopes), self.intercept, self.names,
                             f"least-squares fit over {self.observations} runs", self.response)

    def predict(self, *x) -> float | np.ndarray:
        return self.formula()(*x)

    # -- spreadsheet layout ------------------------------------------------------------------------
    def statistics_rows(self) -> list[tuple[str, float]]:
        return [("Multiple R", self.multiple_r), ("R Square", self.r_squared),
                ("Adjusted R Square", self.adjusted_r_squared), ("Standard Error", self.standard_error),
                ("Observations", self.observations)]

    def anova_rows(self) -> list[tuple]:
        """``(source, df, SS, MS, F, Significance F)``; blanks are ``None``."""
        return [("Regression", self.df_regression, self.ss_regression, self.ms_regression, self.f_statistic,
                 self.significance_f),
                ("Residual", self.df_residual, self.ss_residual, self.ms_residual, None, None),
                ("Total", self.df_regression + self.df_residual, self.ss_total, None, None, None)]

    def coefficient_rows(self) -> list[tuple]:
        """``(name, coefficient, standard error, t Stat, P-value, Lower 95%, Upper 95%)``."""
        labels = ("Intercept",) + tuple(self.names)
        return [(labels[i], float(self.coefficients[i]), float(self.std_errors[i]), float(self.t_stats[i]),
                 float(self.p_values[i]), float(self.lower_95[i]), float(self.upper_95[i]))
                for i in range(len(labels))]

    def to_dict(self) -> dict:
        return {
            "response": self.response, "regressors": list(self.names),
            "regression_statistics": dict(self.statistics_rows()),
            "anova": [dict(zip(("source", "df", "SS", "MS", "F", "significance_F"), r)) for r in self.anova_rows()],
            "coefficients": [dict(zip(("name", "coefficient", "standard_error", "t_stat", "p_value",
                                       "lower_95", "upper_95"), r)) for r in self.coefficient_rows()],
            "fitted": self.fitted.tolist(), "residuals": self.residuals.tolist(),
            "regressor_min": self.x_min.tolist(), "regressor_max": self.x_max.tolist(),
        }


def ols(X, y, names=None, response: str = "y") -> Regression:
    """Ordinary least squares of ``y`` on the columns of ``X`` plus an intercept.

    Parameters
    ----------
    X : array_like of shape (n, k)
        Regressors (one column each; the intercept is added here).
    y : array_like of shape (n,)
        Response.
    names : sequence of str, optional
        Names of the k regressors (default ``x1 ... xk``).
    response : str
        Name of the response (for the formula).

    Returns
    -------
    Regression

    Raises
    ------
    InputError
        Non-finite data, fewer observations than coefficients + 1 (no residual degree of freedom), or
        regressors that are collinear (together with the intercept).
    """
    # lazy for start-up speed: scipy loads only when this runs
    from scipy import stats

    X = np.asarray(X, dtype=float)
    y = np.asarray(y, dtype=float)
    if X.ndim == 1:
        X = X[:, None]
    n, k = X.shape
    names = tuple(names) if names is not None else tuple(f"x{j + 1}" for j in range(k))
    if len(names) != k:
        raise InputError(f"regression: {len(names)} names for {k} regressors")
    if y.shape != (n,):
        raise InputError(f"regression: {len(y)} responses for {n} observations")
    if not (np.all(np.isfinite(X)) and np.all(np.isfinite(y))):
        raise InputError("regression: the data contain non-finite values (a run failed?)")
    p = k + 1
    df_res = n - p
    if df_res < 1:
        raise InputError(f"regression: {n} observations for {p} coefficients; need at least {p + 1} "
                         "(one residual degree of freedom)")
    A = np.column_stack([np.ones(n), X])
    Q, R = np.linalg.qr(A)
    diag = np.abs(np.diag(R))
    if diag.min() <= 1e-12 * max(diag.max(), 1e-300) * n:
        raise InputError(f"regression: the regressors {', '.join(names)} are collinear (with the intercept); "
                         "vary the runs so that they are independent")
    coef = np.linalg.solve(R, Q.T @ y)
    fitted = A @ coef
    resid = y - fitted
    ss_res = float(resid @ resid)
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    ss_reg = ss_tot - ss_res
    ms_res = ss_res / df_res
    ms_reg = ss_reg / k
    r2 = ss_reg / ss_tot if ss_tot > 0 else float("nan")
    adj = 1.0 - (1.0 - r2) * (n - 1) / df_res
    s = math.sqrt(ms_res)
    Rinv = np.linalg.solve(R, np.eye(p))
    cov_unit = Rinv @ Rinv.T                      # (A^T A)^-1 = R^-1 R^-T
    se = s * np.sqrt(np.diag(cov_unit))
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(se > 0, coef / np.where(se > 0, se, 1.0), np.sign(coef) * np.inf)
        F = ms_reg / ms_res if ms_res > 0 else float("inf")
    pvals = 2.0 * stats.t.sf(np.abs(t), df_res)
    sig_f = float(stats.f.sf(F, k, df_res)) if math.isfinite(F) else 0.0
    tcrit = float(stats.t.ppf(0.975, df_res))
    return Regression(
        names=names, coefficients=coef, std_errors=se, t_stats=t, p_values=pvals,
        lower_95=coef - tcrit * se, upper_95=coef + tcrit * se,
        multiple_r=math.sqrt(max(r2, 0.0)) if math.isfinite(r2) else float("nan"), r_squared=r2,
        adjusted_r_squared=adj, standard_error=s, observations=n, df_regression=k, df_residual=df_res,
        ss_regression=ss_reg, ss_residual=ss_res, ss_total=ss_tot, ms_regression=ms_reg, ms_residual=ms_res,
        f_statistic=float(F), significance_f=sig_f, fitted=fitted, residuals=resid,
        x_min=X.min(axis=0), x_max=X.max(axis=0), response=response)


@dataclass(frozen=True)
class LinearFormula:
    """``response = Σ slopes_j x_j + intercept`` (e.g. μ_p from N and K).

    Attributes
    ----------
    slopes : tuple of float
    intercept : float
    names : tuple of str
    source : str
    response : str
    """

    slopes: tuple
    intercept: float
    names: tuple = ("N", "K")
    source: str = ""
    response: str = "mu_p"

    def __call__(self, *x):
        if len(x) != len(self.slopes):
            raise InputError(f"formula of {', '.join(self.names)}: got {len(x)} values")
        out = self.intercept
        for c, v in zip(self.slopes, x):
            out = out + c * np.asarray(v, dtype=float)
        return float(out) if np.ndim(out) == 0 else out

    def text(self, digits: int = 7) -> str:
        parts = []
        for c, name in zip(self.slopes, self.names):
            sign = "-" if c < 0 else "+"
            parts.append(f"{sign} {abs(c):.{digits}g} {name}")
        body = " ".join(parts).removeprefix("+ ")
        sign = "-" if self.intercept < 0 else "+"
        return f"{self.response} = {body} {sign} {abs(self.intercept):.{digits}g}"

    def to_dict(self) -> dict:
        return {"response": self.response, "slopes": dict(zip(self.names, self.slopes)),
                "intercept": self.intercept, "source": self.source, "text": self.text()}


#: the paper's proposed formula (§5(3)c), plastic viscosity in Pa s from N and K
PAPER_FORMULA = LinearFormula((2303.828, -6636.96), 1386.31, ("N", "K"),
                              "Shiozawa 2015, §5(3)c, from its Table 3")
#: the same with the significant figures the paper recommends for measured N and K
PAPER_FORMULA_ROUNDED = LinearFormula((2300.0, -6600.0), 1380.0, ("N", "K"),
                                      "Shiozawa 2015, §5(3)c, rounded for field use")


@dataclass(frozen=True)
class Inverse:
    """Plastic viscosity from measured N and K with a formula (:func:`viscosity_from_factors`)."""

    N: float
    K: float
    mu_p: float
    formula: str
    warnings: tuple = field(default_factory=tuple)

    def to_dict(self) -> dict:
        return {"N": self.N, "K": self.K, "mu_p_pa_s": self.mu_p, "formula": self.formula,
                "warnings": list(self.warnings)}


def viscosity_from_factors(N: float, K: float, formula: LinearFormula,
                           n_range=None, k_range=None) -> Inverse:
    """μ_p = c1 N + c2 K + c0 for measured factors, with warnings outside the fitted range.

    Parameters
    ----------
    N, K : float
        Measured glide and creep factors (finite, N >= 1, K > 0).
    formula : LinearFormula
    n_range, k_range : (float, float), optional
        Range of N and K over the runs the formula was fitted to; outside it the value is an
        extrapolation and a warning says so.
    """
    for name, v in (("N", N), ("K", K)):
        if not isinstance(v, (int, float)) or not math.isfinite(v):
            raise InputError(f"{name} = {v!r}: expected a finite number")
    if N < 1.0:
        raise InputError(f"N = {N!r}: a glide factor is >= 1 (N = 1 means no glide)")
    if K <= 0.0:
        raise InputError(f"K = {K!r}: a creep factor is positive")
    mu = float(formula(N, K))
    warnings = []
    for name, v, rng in (("N", N, n_range), ("K", K, k_range)):
        if rng is not None and not (rng[0] <= v <= rng[1]):
            warnings.append(f"{name} = {v:g} is outside the fitted range {rng[0]:.4g} ... {rng[1]:.4g}: "
                            "extrapolation")
    if mu <= 0.0:
        warnings.append(f"mu_p = {mu:.4g} Pa s is not positive: the formula does not apply to these factors")
    return Inverse(float(N), float(K), mu, formula.text(), tuple(warnings))
