"""The physical effects of the MPS model: each one switches on by being listed in the scene
(``[effects.NAME]``) and contributes its stages; an absent effect adds nothing to the step.

=============  =========================================================================
effect         stages it contributes
=============  =========================================================================
gravity        ``gravity`` (body force in the predictor)
pressure       ``pressure_predictor`` (viscous coupling, with viscosity only), ``number_density``,
               ``free_surface``, ``pressure``, ``correction``
viscosity      ``viscosity`` (explicit or implicit, chosen by the diffusion number)
bingham        ``rheology`` (bi-viscosity or Papanastasiou viscosity from the strain rate)
wall_slip      no stage: sets the Navier slip coefficient of the bed walls in the viscous terms
collision      ``collision`` (safety net, counted)
=============  =========================================================================
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mps.fluid import stages as st
from mps.fluid.config import SolverConfig
from mps.fluid.linalg import SPDSolver
from mps.fluid.rheology import LAWS
from runout.effects import EffectRegistry
from runout.schema import Boolean, Context, Number, Section, String, Table

EFFECTS = EffectRegistry("mps")


@dataclass
class BuildContext:
    """What the effects need to build their stages."""

    config: SolverConfig
    gravity_direction: np.ndarray
    viscous: bool = False


@EFFECTS.register("gravity", Table({
    "acceleration_m_per_s2": Number("magnitude of gravity (m/s^2); the case sets its direction "
                                    "(down, or the slope frame)", minimum=0, default=9.81),
}), "gravity body force")
class Gravity:
    def __init__(self, params: Section):
        self.g = float(params.acceleration_m_per_s2)

    def stages(self, ctx: BuildContext):
        return [st.GravityStage(self.g * np.asarray(ctx.gravity_direction, dtype=float))]


@EFFECTS.register("pressure", Table({
    "relaxation_gamma": Number("relaxation coefficient gamma of the number-density source (-)",
                               exclusive_minimum=0, maximum=1, default=0.2),
    "compressibility_per_pa": Number("compressibility alpha of the PPE (1/Pa), > 0 keeps it definite",
                                     exclusive_minimum=0, default=0.45e-9),
    "surface_ratio": Number("free surface if n* < ratio n0 (-)", exclusive_minimum=0, exclusive_maximum=1,
                            default=0.97),
    "surface_count_ratio": Number("... and neighbour count < ratio N0 (-)", exclusive_minimum=0,
                                  maximum=1, default=0.85),
    "clamp_negative": Boolean("set negative pressure to zero after the solve", default=True),
    "viscous_coupling": Number("relaxation omega of the Stokes pressure carried into the viscous "
                               "predictor (0 = off; weighted to vanish in inertial flow)", minimum=0,
                               maximum=1.5, default=1.0),
}), "incompressibility: pressure Poisson equation, free surface, correction")
class Pressure:
    def __init__(self, params: Section):
        self.params = params

    def stages(self, ctx: BuildContext):
        c = ctx.config
        solver = SPDSolver("pressure", c.pressure_tol, c.max_iterations, c.solver, c.amg_threshold)
        omega = self.params.viscous_coupling if ctx.viscous else 0.0
        out = []
        if omega > 0.0:
            out.append(st.PressurePredictorStage())
        out += [st.NumberDensityStage(),
                st.FreeSurfaceStage(self.params.surface_ratio, self.params.surface_count_ratio),
                st.PressureStage(self.params.relaxation_gamma, self.params.compressibility_per_pa,
                                 self.params.clamp_negative, solver, omega),
                st.CorrectionStage()]
        return out


@EFFECTS.register("viscosity", Table({}), "viscous stress (Newtonian from [fluid], or the Bingham law)")
class Viscosity:
    def __init__(self, params: Section):
        self.params = params

    def stages(self, ctx: BuildContext):
        c = ctx.config
        solver = SPDSolver("viscosity", c.viscosity_tol, c.max_iterations, c.solver, c.amg_threshold)
        return [st.ViscosityStage(c.viscosity_mode, solver)]


@EFFECTS.register("bingham", Table({
    "yield_stress_pa": Number("yield value tau_y (Pa)", minimum=0),
    "plastic_viscosity_pa_s": Number("plastic viscosity mu_p (Pa s)", exclusive_minimum=0),
    "yield_point_r": Number("yield point parameter r = mu_p / mu_0 (-)", exclusive_minimum=0,
                            exclusive_maximum=1, default=0.01),
    "law": String("constitutive law", choices=LAWS, default="bi_viscosity"),
    "papanastasiou_m_s": Number("exponent m of the Papanastasiou law (s)", exclusive_minimum=0,
                                default=1000.0),
}), "Bingham fluid: bi-viscosity (two forms) or Papanastasiou", requires=("viscosity",))
class Bingham:
    def __init__(self, params: Section):
        self.params = params
        self.tau_y = float(params.yield_stress_pa)
        self.mu_p = float(params.plastic_viscosity_pa_s)
        self.mu_0 = self.mu_p / float(params.yield_point_r)

    @property
    def rest_viscosity(self) -> float:
        """Viscosity of material at rest (the unyielded branch), used before the first strain rate."""
        return self.mu_0

    def stages(self, ctx: BuildContext):
        return [st.RheologyStage(self.params.law, self.tau_y, self.mu_p, self.mu_0,
                                 self.params.papanastasiou_m_s)]


@EFFECTS.register("wall_slip", Table({
    "beta_pa_s_per_m": Number("Navier slip coefficient beta_s of the bed: tau_b = beta_s u_b (Pa s/m); "
                              "0 is free slip, large is no slip", minimum=0),
}), "basal Navier slip (McClung & Clarke 1987) on the bed walls", requires=("viscosity",))
class WallSlip:
    def __init__(self, params: Section):
        self.beta = float(params.beta_pa_s_per_m)

    def stages(self, ctx: BuildContext):
        return []


@EFFECTS.register("collision", Table({
    "distance_ratio": Number("pairs closer than ratio * l0 collide (-)", exclusive_minimum=0,
                             exclusive_maximum=1, default=0.5),
    "restitution": Number("restitution coefficient of the collision (-)", minimum=0, maximum=1, default=0.2),
}), "collision safety net for particles that come too close (counted)")
class Collision:
    def __init__(self, params: Section):
        self.params = params

    def stages(self, ctx: BuildContext):
        return [st.CollisionStage(self.params.distance_ratio, self.params.restitution)]


def build_stages(effects: dict, ctx: BuildContext) -> list:
    """Stages of the listed effects (instances from ``EFFECTS.build``)."""
    out = []
    for effect in effects.values():
        out += effect.stages(ctx)
    return out


def effects_from_dict(spec: dict) -> dict:
    """Build effect instances from plain parameter dicts, e.g. ``{"gravity": {}, "pressure": {}}``.

    Validates through the registry schema (defaults filled), for Python callers without a scene file.
    """
    table = EFFECTS.table_spec()
    section = table.check(spec, "effects", Context(source="<python>"))
    return EFFECTS.build(section)
