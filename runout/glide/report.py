"""The markdown report of a glide study: settings, Tables 2 and 3, the formulas, the paper check,
the inverse, the sensitivity to β_s and resolution, the calibration and the figures."""

from __future__ import annotations

import math


def _fmt(v, digits: int = 4) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            return "n/a" if math.isnan(v) else ("inf" if v > 0 else "-inf")
        if v != 0 and (abs(v) >= 1e5 or abs(v) < 1e-3):
            return f"{v:.{digits}e}"
        return f"{v:.{digits}f}"
    return str(v)


def table(header, rows, digits: int = 4) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    for r in rows:
        lines.append("| " + " | ".join(_fmt(v, digits) for v in r) + " |")
    return "\n".join(lines)


TABLE2_HEADER = ("μ_p (Pa s)", "μ_0 (Pa s)", "U_a (mm)", "U_g (mm)", "V_a (mm)", "tan β", "N", "K",
                 "gap to wall (mm)", "yielded", "steps", "wall (s)")
TABLE2_KEYS = ("mu_p_pa_s", "mu_0_pa_s", "U_a_mm", "U_g_mm", "V_a_mm", "tan_beta", "N", "K", "front_gap_mm",
               "yielded_fraction", "steps", "wall_s")


def table2(rows) -> str:
    return table(TABLE2_HEADER, [[r[k] for k in TABLE2_KEYS] for r in rows])


def table3(reg) -> str:
    parts = ["**Regression statistics**", "",
             table(("", "value"), reg.statistics_rows(), 6), "", "**ANOVA**", "",
             table(("", "df", "SS", "MS", "F", "Significance F"), reg.anova_rows(), 6), "",
             "**Coefficients**", "",
             table(("", "Coefficients", "Standard Error", "t Stat", "P-value", "Lower 95%", "Upper 95%"),
                   reg.coefficient_rows(), 6)]
    return "\n".join(parts)


def render_report(summary: dict, study, variants, calibration) -> str:
    s = summary["settings"]
    reg = study.regression
    paper = summary["paper_row_check"]
    out = [
        "# Glide study: glide factor N, creep factor K and the plastic viscosity",
        "",
        "The paper's §5 rerun with this tool (physics.md §4.1–4.3; docs/glide.md): the glide box run for "
        "each plastic viscosity μ_p, the sawdust column through the block centre measured, N and K by "
        "eqs (9)–(11), and μ_p = c1 N + c2 K + c0 fitted by least squares.",
        "",
        "## Settings",
        "",
        table(("setting", "value"), [
            ("scene", s["scene"] + (f" with {s['overrides']}" if s["overrides"] else "")),
            ("dimension", s["dimension"]), ("slope (deg)", f"{s['slope_deg']:g}"),
            ("box L × W × D (mm)", " × ".join(f"{1e3 * v:g}" for v in s["box_m"])),
            ("block L × W × H (mm)", " × ".join(f"{1e3 * v:g}" for v in s["block_m"])),
            ("snow type", f"{s['snow_type']} ({s['snow_table']})"),
            ("yield value τ_y = shear strength (Pa)", f"{s['yield_stress_pa']:g}"),
            ("density (kg/m³)", f"{s['density_kg_per_m3']:.6g}"),
            ("basal Navier slip β_s (Pa s/m)", f"{s['beta_pa_s_per_m']:.6g}"),
            ("yield point parameter r = μ_p/μ_0", f"{s['yield_point_r']:g}"), ("law", s["law"]),
            ("particle spacing l0 (mm)", f"{1e3 * s['l0_m']:g}"), ("time (s)", f"{s['t_end_s']:g}"),
            ("largest time step (s)", f"{s['dt_max_s']:g}"),
            ("particles (fluid)", f"{s['particles']} ({s['fluid_particles']})"),
            ("tracer particles", s["tracer_particles"]),
            ("column read at", "surface and bed (quadratic fit through the column)" if s["measure"] == "surface"
             else "outermost particles (l0/2 inside the surface and the bed)"),
        ]),
        "",
        "## Table 2: displacements and factors per run",
        "",
        table2(summary["table2"]),
        "",
        "`gap to wall`: distance from the block front to the downslope wall at the end (0: contact). "
        "`yielded`: share of particles off the unyielded branch (0: pure creep at μ_0, as in the paper).",
        "",
        "## Table 3: regression μ_p = c1 N + c2 K + c0",
        "",
        table3(reg),
        "",
        f"Residual degrees of freedom: {reg.df_residual} ({reg.observations} runs, 3 coefficients).",
        "",
        "## The formulas",
        "",
        table(("", "formula"), [("this study", summary["formula"]["text"]),
                                ("paper (published)", summary["paper_formula"]["text"]),
                                ("paper (rounded)", summary["paper_formula_rounded"]["text"])]),
        "",
        f"Fitted range: N = {summary['fitted_range']['N'][0]:.4f} … {summary['fitted_range']['N'][1]:.4f}, "
        f"K = {summary['fitted_range']['K'][0]:.4f} … {summary['fitted_range']['K'][1]:.4f}; outside it the "
        "formula extrapolates.",
        "",
        "## The paper's formula and its own μ_p = 250 row",
        "",
        f"The paper's row (exact inputs U_a = 47/4800, U_g = 16/4800, V_a = 15/4800 m, θ = 30°) gives "
        f"N = {paper['N']:.10f}, K = {paper['K']:.10f}. Its published formula gives there "
        f"**μ_p = {paper['mu_p_published_formula_pa_s']:.1f} Pa s** (rounded formula: "
        f"{paper['mu_p_rounded_formula_pa_s']:.1f}), not {paper['mu_p_row_pa_s']:g}: a residual of "
        f"{paper['residual_pa_s']:.1f} Pa s, which a least-squares fit with R² near 1 over six runs cannot "
        f"have. For the formula to give 250 the row would need N = {paper['N_needed_at_row_K']:.4f} (at its K) "
        f"or K = {paper['K_needed_at_row_N']:.4f} (at its N). The published coefficients and the printed row "
        f"are inconsistent; one of them (or the lost Table 2) carries a misprint. Our formula gives "
        f"{paper['mu_p_our_formula_pa_s']:.1f} Pa s at that row.",
        "",
        "The paper's formula on this study's N and K:",
        "",
        table(("μ_p simulated (Pa s)", "paper's formula (Pa s)", "this study's formula (Pa s)"),
              [(r["mu_p_pa_s"], r["paper_formula_pa_s"], f) for r, f in
               zip(summary["paper_formula_on_this_study"], reg.fitted)]),
    ]
    if summary.get("inverse"):
        inv = summary["inverse"]
        out += ["", "## Inverse: μ_p from measured N and K", "",
                table(("formula", "N", "K", "μ_p (Pa s)", "warnings"),
                      [("this study", inv["N"], inv["K"], inv["ours"]["mu_p_pa_s"], "; ".join(inv["ours"]["warnings"])),
                       ("paper", inv["N"], inv["K"], inv["paper"]["mu_p_pa_s"], "; ".join(inv["paper"]["warnings"]))])]
    if variants:
        out += ["", "## What the regression depends on: basal slip and resolution", "",
                "N and K per μ_p for each variant (same μ_p list; everything else as above):", ""]
        mus = [r["mu_p_pa_s"] for r in summary["table2"]]
        header = ["variant", "β_s (Pa s/m)", "l0 (mm)"] + [f"N / K at {m:g}" for m in mus]
        rows = []
        for v in [study] + list(variants):
            cells = [f"{r.factors.N:.3f} / {r.factors.K:.3f}" if r.factors else "n/a" for r in v.runs]
            rows.append([v.label, v.runs[0].beta_s, 1e3 * v.runs[0].l0] + cells)
        out.append(table(header, rows))
        out += ["", table(("variant", "fitted formula", "R²", "wall (s)"),
                          [(v.label, v.regression.formula().text(5) if v.regression else v.regression_error,
                            v.regression.r_squared if v.regression else None, v.wall_s)
                           for v in [study] + list(variants)])]
    if calibration is not None:
        c = calibration.to_dict()
        res = c["residuals"]
        out += ["", "## Calibration to a measured row", "",
                f"Fitted: {c['fit']} at μ_p = {c['mu_p_pa_s']:g} Pa s → β_s = {c['beta_pa_s_per_m']:.4g} Pa s/m, "
                f"density = {c['density_kg_per_m3']:.4g} kg/m³ ({'converged' if c['converged'] else 'NOT converged'} "
                f"in {len(c['iterations'])} runs; gap to the downslope wall at the end {c['front_gap_mm']:.2f} mm).",
                "",
                table(("", "target (mm)", "simulated (mm)", "residual (mm)", "relative"),
                      [(k.removesuffix("_m"), v["target_mm"], v["simulated_mm"], v["residual_mm"], v["relative"])
                       for k, v in res.items()]),
                "",
                "V_a is not fitted: an incompressible fluid settles only by spreading, real snow compacts, and "
                "the measured settlement is mostly compaction. Density and viscosity enter creeping flow only as "
                "ρ/μ_0 and ρ/β_s, so a fitted density beyond that of snow says the creep was faster than "
                "μ_0 = μ_p/r allows."]
    t = summary["timing"]
    out += ["", "## Cost", "",
            f"{t['runs']} runs: {t['wall_s_main_runs']:.1f} s ({t['wall_s_per_run']:.2f} s per run, "
            f"{t['ms_per_step']:.1f} ms per step); sensitivity runs {t['wall_s_sensitivity']:.1f} s."]
    if summary.get("figures"):
        out += ["", "## Figures", ""]
        captions = {"block.png": "The block at t = 0 and at the end, coloured by displacement (the paper's Fig. 15).",
                    "tracer.png": "The sawdust column before and after.",
                    "factors.png": "N and K against μ_p (with the sensitivity variants and the paper's row).",
                    "regression.png": "μ_p from the formulas against the simulated μ_p."}
        for f in summary["figures"]:
            out += [f"![{f}]({f})", "", captions.get(f, ""), ""]
    return "\n".join(out).rstrip() + "\n"
