"""The paper's published numbers and where they disagree with each other.

The paper (§5(3)) prints, for μ_p = 250 Pa s, U_a = 9.792, U_g = 3.333, V_a = 3.125 mm and
N = 1.596366843, K = 0.772395804, and proposes μ_p = 2303.828 N − 6636.96 K + 1386.31 from its
regression over six runs. Evaluated at its own μ_p = 250 row the formula gives −62.3 Pa s, not 250: the
coefficients and the row cannot both be right (a least-squares fit with an intercept passes close to
its data; a residual of −312 Pa s on a fit with R² near 1 is not possible). :func:`paper_row_check`
gives the numbers.
"""

from __future__ import annotations

from runout.glide.factors import glide_creep_factors
from runout.glide.regression import PAPER_FORMULA, PAPER_FORMULA_ROUNDED
from runout.glide.study import PAPER_ROW

#: the paper's example inputs before rounding (physics.md 4.1): metres
PAPER_EXACT_INPUTS = {"U_a_m": 47 / 4800, "U_g_m": 16 / 4800, "V_a_m": 15 / 4800, "slope_deg": 30.0}


def paper_row_check() -> dict:
    """The published formula at the paper's μ_p = 250 row, and what N or K it would need.

    Returns a dict with N and K of the row (exact inputs), μ_p from the published and the rounded
    formula, the residual against 250 Pa s, and the N (at the row's K) or the K (at the row's N) for
    which the published formula would give 250.
    """
    f = glide_creep_factors(PAPER_EXACT_INPUTS["U_a_m"], PAPER_EXACT_INPUTS["U_g_m"],
                            PAPER_EXACT_INPUTS["V_a_m"], PAPER_EXACT_INPUTS["slope_deg"])
    (cN, cK), c0 = PAPER_FORMULA.slopes, PAPER_FORMULA.intercept
    mu = PAPER_FORMULA(f.N, f.K)
    target = PAPER_ROW["mu_p_pa_s"]
    return {
        "N": f.N, "K": f.K, "tan_beta": f.tan_beta,
        "mu_p_row_pa_s": target,
        "mu_p_published_formula_pa_s": mu,
        "mu_p_rounded_formula_pa_s": PAPER_FORMULA_ROUNDED(f.N, f.K),
        "residual_pa_s": mu - target,
        "N_needed_at_row_K": (target - c0 - cK * f.K) / cN,
        "K_needed_at_row_N": (target - c0 - cN * f.N) / cK,
        "formula": PAPER_FORMULA.text(),
    }
