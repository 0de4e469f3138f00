"""``runout bench glide``: the cost of the glide study.

The six 2-D runs of the paper's study (glide box slice, l0 = 1 mm, μ_p = 250 … 1500 Pa s, 600 s of
creep) with the time per run and per step, their total against the target (10 minutes on 2 cores),
and the cost of one full 3-D run (``glide_box_3d``, l0 = 2 mm, 600 s). ``--quick``: l0 = 2 mm and
60 s in 2-D, 3 steps in 3-D.
"""

from __future__ import annotations

import time

from runout.adapters.mps.bench import bench_header
from runout.glide.study import PAPER_MU_P, GlideSetup, fit_viscosity, run_glide

TARGET_SIX_RUNS_S = 600.0


def _line(label: str, value: str, target: str = "", ok: bool | None = None) -> None:
    mark = "" if ok is None else ("  OK" if ok else "  MISSED")
    print(f"  {label:<44} {value:>22}   {target}{mark}")


def two_d_runs(quick: bool) -> dict:
    overrides = {"numerics.l0_m": 0.002, "numerics.t_end_s": 60.0, "numerics.dt_max_s": 4.0} if quick else {}
    setup = GlideSetup(overrides=overrides)
    runs = []
    start = time.perf_counter()
    for mu in PAPER_MU_P:
        runs.append(run_glide(setup.scene_for(mu)))
    total = time.perf_counter() - start
    reg = fit_viscosity(runs)
    return {"l0_m": runs[0].l0, "t_end_s": runs[0].t_end, "particles": runs[0].particles, "total_s": total,
            "runs": [{"mu_p_pa_s": r.mu_p, "wall_s": r.wall_s, "steps": r.steps, "ms_per_step": 1e3 * r.step_s,
                      "N": r.factors.N if r.factors else None, "K": r.factors.K if r.factors else None}
                     for r in runs],
            "formula": reg.formula().text(6), "r_squared": reg.r_squared}


def three_d_run(quick: bool) -> dict:
    overrides = {"numerics.t_end_s": 12.0} if quick else {}
    setup = GlideSetup(scene="glide_box_3d", overrides=overrides)
    run = run_glide(setup.scene_for(250.0))
    return {"l0_m": run.l0, "t_end_s": run.t_end, "particles": run.particles, "fluid_particles": run.fluid_particles,
            "steps": run.steps, "wall_s": run.wall_s, "ms_per_step": 1e3 * run.step_s,
            "U_a_mm": 1e3 * run.U_a, "U_g_mm": 1e3 * run.U_g, "V_a_mm": 1e3 * run.V_a,
            "N": run.factors.N if run.factors else None, "K": run.factors.K if run.factors else None}


def run_benchmark(args) -> dict:
    quick, figures = bench_header("glide", args)
    two = two_d_runs(quick)
    figures["two_d"] = two
    print(f"2-D slice, l0 = {1e3 * two['l0_m']:g} mm, {two['t_end_s']:g} s of creep, {two['particles']} particles")
    for r in two["runs"]:
        _line(f"mu_p = {r['mu_p_pa_s']:g} Pa s: {r['steps']} steps",
              f"{r['wall_s']:.2f} s, {r['ms_per_step']:.1f} ms/step", f"N = {r['N']:.4f}, K = {r['K']:.4f}")
    _line("six runs", f"{two['total_s']:.1f} s", f"< {TARGET_SIX_RUNS_S:g} s (l0 = 1 mm, 600 s, 2 cores)",
          two["total_s"] < TARGET_SIX_RUNS_S if not quick else None)
    _line("fit", two["formula"], f"R^2 = {two['r_squared']:.5f}")
    three = three_d_run(quick)
    figures["three_d"] = three
    print(f"3-D box, l0 = {1e3 * three['l0_m']:g} mm, {three['t_end_s']:g} s, {three['particles']} particles "
          f"({three['fluid_particles']} fluid)")
    _line(f"mu_p = 250 Pa s: {three['steps']} steps", f"{three['wall_s']:.1f} s, {three['ms_per_step']:.0f} ms/step")
    _line("  U_a / U_g / V_a (mm)", f"{three['U_a_mm']:.3f} / {three['U_g_mm']:.3f} / {three['V_a_mm']:.3f}",
          f"N = {three['N']:.4f}, K = {three['K']:.4f}" if three["N"] is not None else "")
    return figures
