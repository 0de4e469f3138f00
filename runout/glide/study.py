"""Runs of the paper's glide box and the study built on them (physics.md §4.3, the paper's §5).

One run (:func:`run_glide`): the glide-box scene with the plastic viscosity μ_p, the yield value and
density of a snow type (:mod:`runout.glide.snow`) and a basal Navier slip coefficient β_s, settled, then
600 s of creep; the sawdust column through the block centre gives U_a, U_g, V_a and
:func:`runout.glide.factors.glide_creep_factors` gives tan β, N and K.

The slip law and why N and K depend on μ_p: the paper keeps the snow unyielded, so the block creeps as
a Newtonian fluid of viscosity μ_0 = μ_p / r. Creeping flow scales exactly with viscosity: if the slip
law scaled with μ too (a fixed slip length b = μ/β_s), every displacement would scale as 1/μ_p and N
and K would not depend on μ_p at all. The paper's regression needs them to, so its slip law did not
scale with μ. Here the bed obeys Navier slip with a fixed coefficient, τ_b = β_s u_b (McClung &
Clarke 1987): the glide U_g ≈ ρ g h sin θ t / β_s is set by β_s while the creep U_a − U_g ∝ 1/μ_0,
so N grows with μ_p. Alternatives (not implemented in the solver): Coulomb friction regularised as
τ_b = min(μ_c σ_n, β u_b) — a block under its yield load would not glide at all; a power law
τ_b = C u_b^{1/m} (Weertman type), which also leaves U_g independent of μ_p.

The sawdust column is the line of particles through the block centre (``marker == 1``). The method
measures at the snow surface and at the ground; the outermost particles sit half a spacing inside
(at l0/2 and h − l0/2), where the creep profile has moved by (G/μ_0)(h l0/2) less or more — 7 % of U_g
at l0 = 1 mm, 15 % at 2 mm. :func:`column_displacements` therefore fits the column's displacement
profile with a quadratic (the film profile is one) and evaluates it at the bed and the surface
(``measure="surface"``, the default); ``measure="particles"`` takes the outermost particles as they are
(as ``mps.fluid.measure.tracer_displacements`` and ``runout simulate glide_box`` report them).

Every number of a run comes from the scene; :class:`GlideSetup` says how the scene is made.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from runout.adapters.mps.build import build_simulation
from runout.errors import InputError
from runout.glide import cache
from runout.glide.factors import glide_creep_factors
from runout.glide.record import GlideRun
from runout.glide.regression import Regression, ols
from runout.glide.snow import DEFAULT_SNOW_TYPE, SnowType, load_snow_table
from runout.scene.load import load_scene

#: how the column is read: extrapolated to the surface and the bed, or its outermost particles
MEASURES = ("surface", "particles")
#: the paper's plastic viscosities (Pa s)
PAPER_MU_P = (250.0, 500.0, 750.0, 1000.0, 1250.0, 1500.0)
#: the paper's mu_p = 250 row: displacements (m) and factors as printed
PAPER_ROW = {"mu_p_pa_s": 250.0, "U_a_m": 0.009792, "U_g_m": 0.003333, "V_a_m": 0.003125,
             "N": 1.596366843, "K": 0.772395804}


@dataclass(frozen=True)
class GlideSetup:
    """How the glide-box scene of a run is made.

    Attributes
    ----------
    scene : str or Path
        Base scene: an embedded name (``glide_box`` 2-D slice, ``glide_box_3d``) or a TOML file of
        case kind ``glide_box`` with the effects ``bingham`` and ``wall_slip``.
    overrides : dict
        Dotted-key scene overrides (as ``--set``), applied first.
    snow_type : str
        Row of the snow table: its shear strength is the yield value τ_y, its density the density
        (unless ``density_kg_per_m3`` is given).
    snow_table : path or None
        A user's CSV (None: the shipped table).
    density_kg_per_m3, beta_pa_s_per_m : float or None
        Override the density and the Navier slip coefficient β_s (None: snow table / scene).
    measure : {"surface", "particles"}
        How U_a, U_g, V_a are read from the column (:func:`column_displacements`).
    """

    scene: str | Path = "glide_box"
    overrides: dict = field(default_factory=dict)
    snow_type: str = DEFAULT_SNOW_TYPE
    snow_table: str | Path | None = None
    density_kg_per_m3: float | None = None
    beta_pa_s_per_m: float | None = None
    measure: str = "surface"

    def __post_init__(self):
        if self.measure not in MEASURES:
            raise InputError(f"measure = {self.measure!r}: allowed: {', '.join(MEASURES)}")

    def snow(self) -> SnowType:
        return load_snow_table(self.snow_table).get(self.snow_type)

    def base_scene(self):
        scene = load_scene(self.scene)
        if self.overrides:
            scene = scene.with_values(self.overrides)
        _check_glide_scene(scene)
        return scene

    def scene_for(self, mu_p: float, *, beta_factor: float = 1.0, l0_m: float | None = None,
                  time_factor: float = 1.0):
        """The validated scene of one run (products off; the study writes its own)."""
        base = self.base_scene()
        snow = self.snow()
        beta = self.beta_pa_s_per_m if self.beta_pa_s_per_m is not None else base.effects.wall_slip.beta_pa_s_per_m
        rho = self.density_kg_per_m3 if self.density_kg_per_m3 is not None else snow.density_kg_per_m3
        num = base.numerics
        values = {
            "effects.bingham.plastic_viscosity_pa_s": float(mu_p),
            "effects.bingham.yield_stress_pa": float(snow.shear_strength_pa),
            "effects.wall_slip.beta_pa_s_per_m": float(beta) * beta_factor,
            "fluid.density_kg_per_m3": float(rho),
            "numerics.checkpoint_interval_steps": 0,
            "output.figures": False, "output.frames": False, "output.snapshots": 0,
        }
        if l0_m is not None:
            values["numerics.l0_m"] = float(l0_m)
        if time_factor != 1.0:
            values["numerics.t_end_s"] = num.t_end_s * time_factor
            values["numerics.dt_max_s"] = num.dt_max_s * time_factor
            settle_dt = num.settling_dt_s if num.settling_dt_s is not None else num.dt_max_s / 1000
            values["numerics.settling_dt_s"] = settle_dt * time_factor
            if num.dt_initial_s is not None:
                values["numerics.dt_initial_s"] = num.dt_initial_s * time_factor
        return base.with_values(values)


def _check_glide_scene(scene) -> None:
    if scene.model != "mps" or scene.case.kind != "glide_box":
        raise InputError(f"{scene.source}: the glide study needs an mps scene of case kind 'glide_box' "
                         f"(this one is {scene.model!r}"
                         + (f", case {scene.case.kind!r})" if scene.model == "mps" else ")"))
    for effect in ("gravity", "viscosity", "bingham", "wall_slip"):
        if effect not in scene.effects:
            raise InputError(f"{scene.source}: the glide study needs [effects.{effect}]")


def column_displacements(x0: np.ndarray, x: np.ndarray, marker: np.ndarray, l0: float,
                         measure: str = "surface") -> tuple[float, float, float]:
    """U_a, U_g, V_a (m) of the sawdust column (``marker == 1``), slope frame (x along, last axis normal).

    ``measure="particles"``: the top particle's along-slope displacement and settlement, the bottom
    particle's along-slope displacement. ``measure="surface"``: least-squares quadratics
    :math:`U(y) = a + b y + c y^2` and :math:`V(y)` through the column (y = bed-normal position at
    release) evaluated at the bed y = 0 (U_g) and at the surface :math:`y_{top} + l_0/2` (U_a, V_a).

    Parameters
    ----------
    x0, x : ndarray of shape (n, d)
        Positions at release and now (fluid particles).
    marker : ndarray of shape (n,)
    l0 : float
        Particle spacing (m).
    measure : {"surface", "particles"}
    """
    m = marker == 1
    if not np.any(m):
        raise InputError("glide study: the scene has no sawdust column (no particles with marker 1)")
    y = x0[m, -1]
    du = x[m, 0] - x0[m, 0]
    dv = x0[m, -1] - x[m, -1]
    if measure == "particles" or len(y) < 3:
        top, bottom = int(np.argmax(y)), int(np.argmin(y))
        return float(du[top]), float(du[bottom]), float(dv[top])
    surface = float(y.max()) + 0.5 * l0
    cu = np.polyfit(y, du, 2)
    cv = np.polyfit(y, dv, 2)
    return float(np.polyval(cu, surface)), float(np.polyval(cu, 0.0)), float(np.polyval(cv, surface))


TABLE2_COLUMNS = ("mu_p_pa_s", "mu_0_pa_s", "U_a_mm", "U_g_mm", "V_a_mm", "tan_beta", "N", "K", "front_gap_mm",
                  "yielded_fraction", "steps", "wall_s")


def run_glide(scene, *, keep_sim: bool = False, callback=None, measure: str = "surface") -> GlideRun:
    """Settle and run one glide-box scene to its ``t_end``; measure the sawdust column.

    Parameters
    ----------
    scene : Scene
        A validated glide-box scene (e.g. from :meth:`GlideSetup.scene_for`).
    keep_sim : bool
        Keep the :class:`mps.fluid.solver.Simulation` on the result (tests read its velocities).
    callback : callable(sim, dt), optional
        Called after every step (progress).
    measure : {"surface", "particles"}
        How the column is read (:func:`column_displacements`).
    """
    if measure not in MEASURES:
        raise InputError(f"measure = {measure!r}: allowed: {', '.join(MEASURES)}")

    _check_glide_scene(scene)
    num, eff = scene.numerics, scene.effects
    start = time.perf_counter()
    sim, setup = build_simulation(scene)
    settle_dt = num.settling_dt_s if num.settling_dt_s is not None else num.dt_max_s / 1000
    if num.settling_steps:
        sim.settle(num.settling_steps, settle_dt)
    history = [(0.0, 0.0, 0.0, 0.0)]
    l0 = num.l0_m

    def read(s):
        p, nf = s.particles, s.n_fluid
        return column_displacements(p.x0[:nf], p.x[:nf], p.marker[:nf], l0, measure)

    def after(s, dt):
        history.append((s.t,) + read(s))
        if callback is not None:
            callback(s, dt)

    step_start = sim.step_seconds
    sim.run(num.t_end_s, after)
    wall = time.perf_counter() - start
    U_a, U_g, V_a = read(sim)
    p, nf = sim.particles, sim.n_fluid
    x, x0 = p.x[:nf].copy(), p.x0[:nf].copy()
    b = eff.bingham
    mu_0 = b.plastic_viscosity_pa_s / b.yield_point_r
    finite = bool(np.all(np.isfinite(x)) and np.all(np.isfinite(p.u[:nf])))
    try:
        factors, error = glide_creep_factors(U_a, U_g, V_a, scene.case.slope_deg), None
    except InputError as exc:
        factors, error = None, str(exc)
    steps = max(sim.step_count, 1)
    return GlideRun(
        mu_p=b.plastic_viscosity_pa_s, mu_0=mu_0, beta_s=eff.wall_slip.beta_pa_s_per_m,
        density=scene.fluid.density_kg_per_m3, l0=num.l0_m, dimension=scene.case.dimension,
        slope_deg=scene.case.slope_deg, t_end=sim.t, U_a=U_a, U_g=U_g, V_a=V_a, measure=measure,
        factors=factors, factor_error=error, steps=sim.step_count, particles=len(p), fluid_particles=nf,
        wall_s=wall, step_s=(sim.step_seconds - step_start) / steps,
        front_gap=float(scene.case.box_length_m - (x[:, 0].max() + 0.5 * num.l0_m)) if finite else float("nan"),
        yielded_fraction=float(np.mean(sim.mu < mu_0 * (1 - 1e-9))) if nf else 0.0,
        max_speed=sim.max_speed(), finite=finite, history=np.array(history), x0=x0, x=x,
        marker=p.marker[:nf].copy(), walls=p.x[nf:][p.kind[nf:] == 1].copy(),
        sim=sim if keep_sim else None)


@dataclass
class Study:
    """Runs over a list of μ_p and the regression μ_p = c1 N + c2 K + c0 (the paper's Tables 2 and 3)."""

    label: str
    runs: list
    regression: Regression | None
    regression_error: str | None = None
    beta_factor: float = 1.0
    l0_m: float | None = None

    def rows(self) -> list[dict]:
        return [r.row() for r in self.runs]

    @property
    def wall_s(self) -> float:
        return float(sum(r.wall_s for r in self.runs))


def fit_viscosity(runs) -> Regression:
    """μ_p = c1 N + c2 K + c0 by least squares over ``runs`` (those with factors)."""
    good = [r for r in runs if r.factors is not None]
    if len(good) < len(runs):
        bad = ", ".join(f"{r.mu_p:g}" for r in runs if r.factors is None)
        raise InputError(f"glide study: no N and K for mu_p = {bad} Pa s (no creep or settlement); "
                         "the regression needs every run")
    X = np.array([[r.factors.N, r.factors.K] for r in good])
    y = np.array([r.mu_p for r in good])
    return ols(X, y, ("N", "K"), response="mu_p")


def run_study(setup: GlideSetup, mu_values=PAPER_MU_P, *, label: str = "study", beta_factor: float = 1.0,
              l0_m: float | None = None, progress=None, runs_dir: Path | None = None, resume: bool = False) -> Study:
    """One run per μ_p, then the regression.

    Parameters
    ----------
    setup : GlideSetup
    mu_values : sequence of float
        Plastic viscosities (Pa s), at least 4 distinct values for a regression with a residual.
    beta_factor, l0_m : float
        Sensitivity variants: β_s times this factor, another particle spacing.
    progress : callable(done_runs_fraction), optional
    runs_dir : Path, optional
        Save each finished run there (:mod:`runout.glide.cache`); with ``resume`` load those already there.
    """
    mu_values = check_mu_values(mu_values)
    runs = []
    for i, mu in enumerate(mu_values):
        scene = setup.scene_for(mu, beta_factor=beta_factor, l0_m=l0_m)
        path = cache.run_path(runs_dir, scene, setup.measure) if runs_dir is not None else None
        run = cache.load_run(path) if (path is not None and resume) else None
        if run is None:
            t_end = scene.numerics.t_end_s
            cb = None if progress is None else (lambda s, dt, i=i: progress((i + s.t / t_end) / len(mu_values)))
            run = run_glide(scene, callback=cb, measure=setup.measure)
            if path is not None:
                cache.save_run(path, run)
        runs.append(run)
    try:
        reg, err = fit_viscosity(runs), None
    except InputError as exc:
        reg, err = None, str(exc)
    return Study(label, runs, reg, err, beta_factor, l0_m)


def check_mu_values(mu_values) -> tuple:
    values = tuple(float(v) for v in mu_values)
    if any(not math.isfinite(v) or v <= 0 for v in values):
        raise InputError(f"mu_p values {list(values)}: each must be a positive number (Pa s)")
    if len(set(values)) < 4:
        raise InputError(f"mu_p values {list(values)}: need at least 4 distinct values (the fit has 3 "
                         "coefficients and needs one residual degree of freedom)")
    return values


def sensitivity(setup: GlideSetup, mu_values, *, beta_factors=(0.5, 2.0), spacings_m=(), progress=None,
                runs_dir: Path | None = None, resume: bool = False) -> list:
    """Studies with β_s scaled by each factor and at each other spacing (same μ_p list)."""
    studies = []
    variants = [("beta", f, None) for f in beta_factors] + [("l0", 1.0, s) for s in spacings_m]
    for k, (kind, factor, l0) in enumerate(variants):
        label = f"beta_s x {factor:g}" if kind == "beta" else f"l0 = {1e3 * l0:g} mm"
        cb = None if progress is None else (lambda f, k=k: progress((k + f) / len(variants)))
        studies.append(run_study(setup, mu_values, label=label, beta_factor=factor, l0_m=l0, progress=cb,
                                 runs_dir=runs_dir, resume=resume))
    return studies
