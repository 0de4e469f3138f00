"""The analytic references of the MPS cases: the figures a finished run is measured by, and its PNGs.

One function per case in :data:`CASE_FIGURES` (numbers for the summary) and :data:`CASE_PNGS` (figures);
a case without an entry has none. The references are in :mod:`mps.fluid.analytic`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mps.fluid import analytic
from mps.fluid.figures import front_figure, profile_figure
from mps.fluid.measure import tracer_displacements


def gravity_of(scene) -> float:
    """The magnitude of gravity of the scene (0 without ``[effects.gravity]``)."""
    return scene.effects.gravity.acceleration_m_per_s2 if "gravity" in scene.effects else 0.0


def _fluid(sim):
    p, nf = sim.particles, sim.n_fluid
    return p, nf, p.x[:nf], p.u[:nf]


def _hydrostatic(scene, sim, g: float) -> dict:
    """Bottom pressure over :math:`\\rho g (H - y)` (mean over the bottom layer)."""
    if g <= 0:
        return {}
    p, nf, x, _ = _fluid(sim)
    bottom = x[:, -1] < scene.numerics.l0_m
    rho, H = scene.fluid.density_kg_per_m3, scene.case.water_depth_m
    return {"bottom_pressure_ratio": float(p.p[:nf][bottom].mean() / analytic.hydrostatic_pressure(
        x[bottom, -1], H, rho, g).mean())}


def _dam_break(scene, sim, g: float) -> dict:
    """Final front Z = z/a at T = t sqrt(2g/a) (Martin & Moyce 1952)."""
    if g <= 0:
        return {}
    a = scene.case.column_width_m
    return {"final_front_Z": sim.front_position() / a, "final_T": sim.t * np.sqrt(2 * g / a)}


def _film(scene, sim, g: float) -> dict:
    """Tracer displacements and the largest velocity error against the steady film profile."""
    out = tracer_displacements(sim)
    if g > 0 and "viscosity" in scene.effects:
        _, _, x, u = _fluid(sim)
        ref = film_reference(scene, x[:, -1])
        if ref is not None:
            scale = float(np.max(np.abs(ref)))
            out["film_velocity_linf_error"] = float(np.max(np.abs(u[:, 0] - ref)) / scale) if scale > 0 else None
    return out


def _glide_box(scene, sim, g: float) -> dict:
    """Tracer displacements of the marked column (the glide study's U_a, U_g, V_a)."""
    return tracer_displacements(sim)


def _couette(scene, sim, g: float) -> dict:
    """Largest velocity error over u0 against the transient Couette series."""
    _, _, x, u = _fluid(sim)
    c = scene.case
    nu = (scene.fluid.viscosity_pa_s or 0.0) / scene.fluid.density_kg_per_m3
    ref = analytic.couette(x[:, -1], sim.t, c.gap_m, c.wall_speed_m_per_s, nu)
    return {"couette_linf_error_over_u0": float(np.max(np.abs(u[:, 0] - ref)) / abs(c.wall_speed_m_per_s))}


def _poiseuille(scene, sim, g: float) -> dict:
    """Largest velocity error over the steady maximum against the transient Poiseuille series."""
    if g <= 0:
        return {}
    _, _, x, u = _fluid(sim)
    c = scene.case
    nu = (scene.fluid.viscosity_pa_s or 0.0) / scene.fluid.density_kg_per_m3
    ref = analytic.poiseuille(x[:, -1], sim.t, c.gap_m, g, nu)
    umax = g * c.gap_m ** 2 / (8 * nu)
    return {"poiseuille_linf_error_over_umax": float(np.max(np.abs(u[:, 0] - ref)) / umax)}


#: case kind -> the accuracy figures of a finished run
CASE_FIGURES = {"hydrostatic": _hydrostatic, "dam_break": _dam_break, "film": _film, "glide_box": _glide_box,
                "couette": _couette, "poiseuille": _poiseuille}


def case_figures_numbers(scene, sim, setup) -> dict:
    """Case-specific accuracy figures against the references of :mod:`mps.fluid.analytic`."""
    figures = CASE_FIGURES.get(scene.case.kind)
    return figures(scene, sim, gravity_of(scene)) if figures is not None else {}


def film_reference(scene, y):
    """Steady film velocity at heights ``y`` for the scene's rheology and slip."""
    c, eff = scene.case, scene.effects
    beta = eff.wall_slip.beta_pa_s_per_m if "wall_slip" in eff else None
    if beta == 0.0:
        return None
    common = dict(thickness=c.thickness_m, density=scene.fluid.density_kg_per_m3, slope_deg=c.slope_deg,
                  beta_s=beta, g=eff.gravity.acceleration_m_per_s2)
    if "bingham" in eff:
        b = eff.bingham
        return analytic.film_velocity(y, law=b.law, tau_y=b.yield_stress_pa, mu_p=b.plastic_viscosity_pa_s,
                                      mu_0=b.plastic_viscosity_pa_s / b.yield_point_r, m=b.papanastasiou_m_s,
                                      **common)
    return analytic.film_velocity(y, law="newtonian", viscosity=scene.fluid.viscosity_pa_s, **common)


def _dam_break_png(scene, sim, products, out_dir: Path, g: float) -> list[str]:
    """Front history against Martin & Moyce (1952) and Koshizuka & Oka (1996)."""
    if g <= 0 or not products.series.rows:
        return []
    a = scene.case.column_width_m
    rows = np.array(products.series.rows, dtype=float)
    front_figure(out_dir / "front.png", rows[:, 0] * np.sqrt(2 * g / a), rows[:, 2] / a,
                 {"Martin & Moyce 1952": analytic.MARTIN_MOYCE_FRONT,
                  "Koshizuka & Oka 1996 MPS": analytic.KOSHIZUKA_OKA_MPS}, scene.name)
    return ["front.png"]


def _film_png(scene, sim, products, out_dir: Path, g: float) -> list[str]:
    """Velocity profile against the steady film profile."""
    if g <= 0 or "viscosity" not in scene.effects:
        return []
    y = sim.particles.x[:sim.n_fluid, -1]
    yr = np.linspace(0.0, scene.case.thickness_m, 200)
    ref = film_reference(scene, yr)
    if ref is None:
        return []
    profile_figure(out_dir / "profile.png", y, sim.particles.u[:sim.n_fluid, 0], yr, ref, scene.name)
    return ["profile.png"]


#: case kind -> the PNGs of a finished run
CASE_PNGS = {"dam_break": _dam_break_png, "film": _film_png}


def case_figures(scene, sim, setup, products, out_dir: Path) -> dict:
    """Case PNGs (front history, film profile); returns their names."""
    pngs = CASE_PNGS.get(scene.case.kind)
    return {"figures": pngs(scene, sim, products, out_dir, gravity_of(scene)) if pngs is not None else []}
