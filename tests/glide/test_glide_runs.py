"""Glide-box runs of the study at coarse resolution (l0 = 2 mm): stability, the film solution, creeping
scaling, stiff viscosity, the study pipeline, sensitivity and calibration."""

import numpy as np
import pytest

from mps.fluid.analytic import film_velocity
from runout.errors import InputError
from runout.glide.calibrate import calibrate
from runout.glide.study import GlideSetup, check_mu_values, run_glide, run_study, sensitivity

COARSE = {"numerics.l0_m": 0.002, "numerics.dt_max_s": 4.0}
G_PARAMS = dict(thickness=0.012, density=350.0, slope_deg=30.0)


def coarse(t_end: float, **extra) -> GlideSetup:
    return GlideSetup(overrides={**COARSE, "numerics.t_end_s": t_end, **extra})


def test_short_run_is_stable_and_creeps_at_the_film_rate():
    """After 20 s a long block (160 mm, h = 12 mm) moves in its middle third like the film of
    benchmarks.md, u(y) = G h / beta_s + (G / mu_0)(h y - y^2 / 2), G = rho g sin(theta): surface and
    basal particles within 3 % of the surface speed of the film at their heights. (In the paper's 60 mm
    block the ends reach the centre: there the middle third deviates by up to 13 %, its mean by 1 %.)"""
    beta, mu_p = 3.7e6, 250.0
    long_block = coarse(20.0, **{"case.block_length_m": 0.16, "case.box_length_m": 0.18})
    run = run_glide(long_block.scene_for(mu_p), keep_sim=True)
    sim = run.sim
    p, nf = sim.particles, sim.n_fluid
    x0, x, u = p.x0[:nf], p.x[:nf], p.u[:nf]
    assert run.finite and run.yielded_fraction == 0.0 and sim.totals["collisions"] == 0
    lo, hi = x0[:, 0].min(), x0[:, 0].max()
    middle = (x0[:, 0] > lo + (hi - lo) / 3) & (x0[:, 0] < hi - (hi - lo) / 3)
    film = film_velocity(x[middle, 1], beta_s=beta, viscosity=mu_p / 0.01, **G_PARAMS)
    surface_speed = film_velocity(np.array([0.012]), beta_s=beta, viscosity=mu_p / 0.01, **G_PARAMS)[0]
    top = x0[middle, 1] > x0[:, 1].max() - 1e-3
    bottom = x0[middle, 1] < x0[:, 1].min() + 1e-3
    for sel in (top, bottom):
        err = np.max(np.abs(u[middle, 0][sel] - film[sel])) / surface_speed
        assert err < 0.03, err
    # the film has no bed-normal velocity: in the middle third it stays below 2 % of the surface speed
    # (the free ends slump under their own weight, up to ~40 %)
    assert np.max(np.abs(u[middle, 1])) < 0.02 * surface_speed


def test_history_is_monotone_and_bounded():
    run = run_glide(coarse(120.0).scene_for(250.0))
    h = run.history
    assert np.all(np.diff(h[:, 1]) > 0) and np.all(np.diff(h[:, 2]) > 0)   # U_a, U_g grow every step
    assert 0 < run.V_a < 0.012 and run.U_g < run.U_a
    film_glide = 350 * 9.81 * 0.5 * 0.012 / 3.7e6 * 120.0                   # G h t / beta_s
    assert run.U_g == pytest.approx(film_glide, rel=0.2)


def test_scaling_mu_beta_and_time_together_leaves_displacements_unchanged():
    """Creeping flow: mu_p, beta_s and every time (run, steps, settling) times 10 give the same
    U_a, U_g, V_a: to 1e-6 of each without settling, to 2e-5 with the scene's 30 settling steps (those
    short steps sit between the inertial and the creeping regime, where the solver's Stokes-pressure
    weight depends on nu dt / L^2, which the scaling changes: measured 1.2e-5 in V_a)."""
    for settling, tol in ((0, 1e-6), (30, 2e-5)):
        setup = coarse(120.0, **{"numerics.settling_steps": settling})
        base = run_glide(setup.scene_for(250.0))
        scaled = run_glide(setup.scene_for(2500.0, beta_factor=10.0, time_factor=10.0))
        assert scaled.t_end == pytest.approx(1200.0) and scaled.beta_s == pytest.approx(3.7e7)
        a = np.array([base.U_a, base.U_g, base.V_a])
        b = np.array([scaled.U_a, scaled.U_g, scaled.V_a])
        assert b == pytest.approx(a, rel=tol)
        assert scaled.factors.N == pytest.approx(base.factors.N, rel=tol)
        assert scaled.factors.K == pytest.approx(base.factors.K, rel=tol)


def test_stiff_viscosity_stays_stable():
    """mu_p = 1e6 Pa s (mu_0 = 1e8): the block glides as a plug at u_b = G h / beta_s, finite, unyielded,
    with creep and settlement below 1 % of the glide."""
    run = run_glide(coarse(120.0).scene_for(1e6))
    assert run.finite and run.yielded_fraction == 0.0
    plug = 350 * 9.81 * 0.5 * 0.012 / 3.7e6 * 120.0
    assert run.U_g == pytest.approx(plug, rel=0.03)
    assert 0 <= run.U_a - run.U_g < 0.01 * run.U_g
    assert abs(run.V_a) < 0.01 * run.U_g
    assert run.factors is None or run.factors.N > 10


def test_study_pipeline_and_sensitivity():
    """Four runs -> Table 2 rows and a regression; beta_s x 2 lowers N at every mu_p (less glide);
    halving l0 changes N by less than 10 %."""
    mus = (250.0, 500.0, 1000.0, 1500.0)
    setup = coarse(60.0)
    study = run_study(setup, mus)
    rows = study.rows()
    assert [r["mu_p_pa_s"] for r in rows] == list(mus)
    N = np.array([r["N"] for r in rows])
    assert np.all(np.diff(N) > 0)                       # N grows with mu_p: glide fixed by beta_s, creep ~ 1/mu
    reg = study.regression
    assert reg.df_residual == 1 and reg.r_squared > 0.95
    assert reg.predict(N, np.array([r["K"] for r in rows])) == pytest.approx(reg.fitted)
    stiff, fine = sensitivity(setup, mus, beta_factors=(2.0,), spacings_m=(0.001,))
    assert stiff.runs[0].beta_s == pytest.approx(7.4e6) and fine.runs[0].l0 == 0.001
    assert np.all(np.array([r.factors.N for r in stiff.runs]) < N)
    N_fine = np.array([r.factors.N for r in fine.runs])
    assert np.max(np.abs(N_fine - N) / N) < 0.10


def test_mu_list_is_checked():
    with pytest.raises(InputError, match="at least 4 distinct"):
        check_mu_values((250, 250, 500, 500))
    with pytest.raises(InputError, match="positive"):
        check_mu_values((250, -1, 500, 750))


def test_calibration_recovers_known_parameters():
    """Targets made by the model with beta_s = 5e6 and rho = 450 are recovered from beta_s = 3.7e6,
    rho = 350 (beta only: beta from U_g with rho fixed at the truth; beta + density: both)."""
    truth = run_glide(GlideSetup(overrides={**COARSE, "numerics.t_end_s": 60.0}, beta_pa_s_per_m=5e6,
                                 density_kg_per_m3=450.0).scene_for(250.0))
    target = {"U_a_m": truth.U_a, "U_g_m": truth.U_g, "V_a_m": truth.V_a}
    only_beta = calibrate(GlideSetup(overrides={**COARSE, "numerics.t_end_s": 60.0}, density_kg_per_m3=450.0),
                          target)
    assert only_beta.converged and only_beta.beta_s == pytest.approx(5e6, rel=5e-3)
    both = calibrate(coarse(60.0), target, fit_density=True)
    assert both.converged
    assert both.beta_s == pytest.approx(5e6, rel=1e-2) and both.density == pytest.approx(450.0, rel=1e-2)
    assert abs(both.residuals()["V_a_m"]["relative"]) < 0.02
    with pytest.raises(InputError, match="must exceed U_g"):
        calibrate(coarse(60.0), {"U_a_m": 1e-3, "U_g_m": 2e-3, "V_a_m": 1e-4})


def test_three_d_smoke(tmp_path):
    """The full 3-D box (l0 = 2 mm, ~1.4e4 particles): one settling step and one 4 s step, finite,
    gliding down the slope; its figures show the centre slice."""
    from runout.glide.figures import block_figure, tracer_figure

    setup = GlideSetup(scene="glide_box_3d", overrides={"numerics.t_end_s": 4.0, "numerics.settling_steps": 1})
    run = run_glide(setup.scene_for(250.0))
    assert run.dimension == 3 and run.finite and run.steps == 1
    assert 0 < run.U_g < run.U_a < 1e-3
    assert (run.marker == 1).sum() == 6                      # one column of 12 mm / 2 mm particles
    for figure, name in ((block_figure, "block.png"), (tracer_figure, "tracer.png")):
        assert figure(tmp_path / name, run).stat().st_size > 10_000


def test_scene_must_be_a_glide_box():
    with pytest.raises(InputError, match="case kind 'glide_box'"):
        GlideSetup(scene="film").base_scene()


def test_column_reading_at_surface_and_bed():
    """A column with the film's quadratic displacement profile is read exactly at the bed and the surface;
    'particles' reads the outermost particles, l0/2 inside."""
    from runout.glide.study import column_displacements

    l0, h = 0.001, 0.012
    y = (np.arange(12) + 0.5) * l0
    x0 = np.column_stack([np.full(12, 0.04), y])
    U = lambda s: 3e-3 + 0.05 * (h * s - s * s / 2)          # noqa: E731  u_b + (G/mu_0)(h y - y^2/2) t
    V = lambda s: 0.05 * s                                    # noqa: E731  settlement growing with height
    x = np.column_stack([x0[:, 0] + U(y), y - V(y)])
    marker = np.ones(12, dtype=np.int32)
    Ua, Ug, Va = column_displacements(x0, x, marker, l0, "surface")
    assert (Ua, Ug, Va) == pytest.approx((U(h), U(0.0), V(h)), rel=1e-9)
    Pa, Pg, Pv = column_displacements(x0, x, marker, l0, "particles")
    assert (Pa, Pg, Pv) == pytest.approx((U(h - l0 / 2), U(l0 / 2), V(h - l0 / 2)), rel=1e-12)
    with pytest.raises(InputError, match="no sawdust column"):
        column_displacements(x0, x, np.zeros(12, dtype=np.int32), l0)
    with pytest.raises(InputError, match="allowed: surface, particles"):
        GlideSetup(measure="top")


def test_surface_reading_converges_faster_with_resolution():
    """At 120 s, N from l0 = 2 mm and 1 mm: read at the surface and bed they agree within 3 %, read at
    the outermost particles they differ by more (the particles sit l0/2 inside)."""
    N = {}
    for measure in ("surface", "particles"):
        for l0, dt in ((0.002, 4.0), (0.001, 2.0)):
            setup = GlideSetup(overrides={"numerics.l0_m": l0, "numerics.dt_max_s": dt, "numerics.t_end_s": 120.0},
                               measure=measure)
            N[measure, l0] = run_glide(setup.scene_for(250.0), measure=measure).factors.N
    surface = abs(N["surface", 0.002] / N["surface", 0.001] - 1)
    particles = abs(N["particles", 0.002] / N["particles", 0.001] - 1)
    assert surface < 0.03 and particles > 2 * surface, (surface, particles)


def test_resumed_study_equals_the_uninterrupted_one(tmp_path, monkeypatch):
    """Each finished run is saved; a resumed study loads those and runs only the missing one, and its
    Table 2 and regression equal the uninterrupted study's exactly."""
    import runout.glide.study as study_module

    mus = (250.0, 500.0, 1000.0, 1500.0)
    setup = coarse(60.0)
    full = run_study(setup, mus, runs_dir=tmp_path)
    files = sorted(tmp_path.glob("*.npz"))
    assert len(files) == 4
    files[2].unlink()                                   # "interrupted" before the third run finished
    calls = []
    real = study_module.run_glide
    monkeypatch.setattr(study_module, "run_glide", lambda *a, **k: calls.append(1) or real(*a, **k))
    resumed = run_study(setup, mus, runs_dir=tmp_path, resume=True)
    assert len(calls) == 1
    keys = [k for k in full.rows()[0] if k != "wall_s"]
    for a, b in zip(full.rows(), resumed.rows()):
        assert [a[k] for k in keys] == [b[k] for k in keys]
    assert np.array_equal(full.regression.coefficients, resumed.regression.coefficients)
    loaded = resumed.runs[0]
    assert np.array_equal(loaded.x, full.runs[0].x) and np.array_equal(loaded.history, full.runs[0].history)
