"""How a validated ``mps`` scene becomes a :class:`mps.fluid.solver.Simulation`."""

from __future__ import annotations

from mps.fluid import cases
from mps.fluid.config import SolverConfig
from mps.fluid.solver import Simulation
from mps.fluid.terrain_case import grid_case
from runout.adapters.mps.effects import EFFECTS, BuildContext, build_stages, filled_slots, solver_state
from runout.errors import InputError
from runout.scene.terrain import build_release, build_terrain
from runout.schema import Section


def _case_params(case: Section) -> dict:
    return {k: v for k, v in case.items() if k not in ("kind", "dimension") and v is not None}


def build_case(scene, re_max: float, search_radius: float):
    """The :class:`mps.fluid.cases.CaseSetup` of a scene (geometry errors become one-line InputErrors)."""
    case = scene.case
    dim = case.dimension
    l0 = scene.numerics.l0_m
    params = _case_params(case)
    try:
        if case.kind == "grid":
            terrain = build_terrain(scene.terrain)
            build_release(terrain, scene.release)
            return grid_case(dim, l0, re_max, terrain=terrain, **params)
        builders = {
            "hydrostatic": lambda: cases.hydrostatic(dim, l0, re_max, **params),
            "dam_break": lambda: cases.dam_break(dim, l0, re_max, **params),
            "couette": lambda: cases.couette(dim, l0, re_max, search_radius, **params),
            "poiseuille": lambda: cases.poiseuille(dim, l0, re_max, search_radius, **params),
            "film": lambda: cases.film(dim, l0, re_max, search_radius, **params),
            "glide_box": lambda: cases.glide_box(dim, l0, re_max, **params),
        }
        return builders[case.kind]()
    except ValueError as exc:
        if isinstance(exc, InputError):
            raise
        raise InputError(f"{scene.source}: [case] kind = {case.kind!r} with numerics.l0_m = {l0:g}: {exc}") from None


def solver_config(scene, setup) -> "SolverConfig":
    num = scene.numerics
    dim = scene.case.dimension
    return SolverConfig(
        dim=dim, l0=num.l0_m, density=scene.fluid.density_kg_per_m3, periodic=tuple(setup.periodic),
        box_lo=tuple(setup.box_lo), box_length=tuple(setup.box_length), re_n_ratio=num.re_number_density,
        re_lap_ratio=num.re_laplacian, skin_ratio=num.skin_ratio, courant=num.courant, dt_max=num.dt_max_s,
        dt_initial=num.dt_initial_s, viscosity_mode=num.viscosity, diffusion_number=num.diffusion_number,
        pressure_tol=num.pressure_tolerance,
        viscosity_tol=num.viscosity_tolerance, max_iterations=num.max_iterations, solver=num.solver,
        amg_threshold=num.amg_threshold, threads=num.threads)


MAX_PARTICLES = 5_000_000


def build_simulation(scene):
    """``(Simulation, CaseSetup)`` of a validated scene, before any settling.

    This is the entry point for Python callers (the glide study): ``sim.run(t_end)``, then read
    ``sim.particles`` (``x``, ``x0``, ``u``, ``p``, ``marker``).
    """
    num = scene.numerics
    re_max = max(num.re_number_density, num.re_laplacian)
    search = (re_max + num.skin_ratio) * num.l0_m
    setup = build_case(scene, re_max, search)
    if len(setup.particles) > MAX_PARTICLES:
        raise InputError(f"{scene.source}: numerics.l0_m = {num.l0_m:g} gives {len(setup.particles)} "
                         f"particles (more than {MAX_PARTICLES}); use a larger spacing")
    if setup.particles.n_fluid == 0:
        raise InputError(f"{scene.source}: the case has no fluid particles at numerics.l0_m = {num.l0_m:g}")
    config = solver_config(scene, setup)
    effects = EFFECTS.build(scene.effects)
    ctx = BuildContext(config, setup.gravity_direction, filled_slots(effects))
    stages = build_stages(effects, ctx)
    state = solver_state(effects, ctx)
    # an effect may set the viscosity (a rheology: its rest value); else the Newtonian one of [fluid]
    viscosity = state.get("viscosity", scene.fluid.viscosity_pa_s or 0.0)
    sim = Simulation(setup.particles, config, stages, viscosity=viscosity, slip=state.get("slip"),
                     rebuild_every=num.checkpoint_interval_steps, gravity=state.get("gravity"))
    if hasattr(setup, "attach"):
        setup.attach(sim)
    return sim, setup
