"""The physical effects of the MPS model: each one switches on by being listed in the scene
(``[effects.NAME]``) and contributes its stages; an absent effect adds nothing to the step.

Every effect is one class here that follows :class:`MpsEffect` and declares everything about itself:
its name, the slot of the step it fills, its parameter schema and what it requires (registration, by
:func:`effect`); the packing of its validated parameters into plain numbers (``__init__``); what it
contributes to the step (``stages``: stages of :mod:`mps.fluid.stages`); the solver state it sets
(``sets`` and ``state``: keyword arguments of :class:`mps.fluid.solver.Simulation`); and the checks a
scene that lists it must pass (``check_scene``). Adding an effect is adding a class (and its tests).

=============  ==================  ===========================================================
effect         slot                contributes / sets
=============  ==================  ===========================================================
gravity        body_force          ``gravity`` stage (body force in the predictor); sets ``gravity``
pressure       incompressibility   ``pressure_predictor`` (with a viscous stress only),
                                   ``number_density``, ``free_surface``, ``pressure``, ``correction``
viscosity      viscous_stress      ``viscosity`` (explicit or implicit, chosen by the diffusion number)
bingham        rheology            ``rheology`` (bi-viscosity or Papanastasiou viscosity from the strain
                                   rate); sets ``viscosity`` (the unyielded μ_0 before the first step)
wall_slip      bed_slip            no stage; sets ``slip``: the Navier slip coefficient of the bed walls
collision      collision           ``collision`` (safety net, counted)
=============  ==================  ===========================================================
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from mps.fluid import stages as st
from mps.fluid.config import SolverConfig
from mps.fluid.linalg import SPDSolver
from mps.fluid.rheology import LAWS
from runout.effects import EffectRegistry
from runout.schema import Boolean, Context, Number, Section, String, Table

EFFECTS = EffectRegistry("mps")

#: the slot whose effect reads the Newtonian viscosity of ``[fluid]``
VISCOUS_STRESS = "viscous_stress"


@dataclass
class BuildContext:
    """What the effects need to build their stages.

    Attributes
    ----------
    config : SolverConfig
    gravity_direction : ndarray
        Unit vector of gravity in the case frame.
    slots : frozenset of str
        The slots the scene's effects fill.
    """

    config: SolverConfig
    gravity_direction: np.ndarray
    slots: frozenset = frozenset()


class MpsEffect:
    """The protocol of an MPS effect (the base class of every effect here).

    Attributes
    ----------
    name, slot, doc : str
        Scene key ``[effects.NAME]``, the slot of the step it fills (one effect per slot) and one line
        for the scene reference.
    schema : Table
        Its parameters.
    requires : tuple of str
        Effects that must be listed too.
    sets : tuple of str
        The solver state it sets (keys of :meth:`state`): ``gravity``, ``viscosity`` or ``slip``.
    """

    name: ClassVar[str]
    slot: ClassVar[str]
    doc: ClassVar[str]
    schema: ClassVar[Table]
    requires: ClassVar[tuple[str, ...]] = ()
    sets: ClassVar[tuple[str, ...]] = ()

    def __init__(self, params: Section):
        self.params = params

    def stages(self, ctx: BuildContext) -> list:
        """The stages it adds to the step (none by default)."""
        return []

    def state(self, ctx: BuildContext) -> dict[str, Any]:
        """The solver state it sets, ``{key: value}`` for the keys of :attr:`sets`."""
        return {}

    @classmethod
    def check_scene(cls, scene: Section, ctx: Context) -> None:
        """Checks across sections for a scene that lists this effect (one-line errors)."""


def effect(cls: type[MpsEffect]) -> type[MpsEffect]:
    """Register an effect class by its declarations."""
    return EFFECTS.register(cls.name, cls.schema, cls.doc, requires=cls.requires, slot=cls.slot)(cls)


def setters(key: str) -> tuple[str, ...]:
    """The registered effects that set the solver state ``key``."""
    return tuple(n for n in EFFECTS.names() if key in EFFECTS.spec(n).factory.sets)


@effect
class Gravity(MpsEffect):
    """Gravity body force :math:`g` along the case's direction (down, or the slope frame)."""

    name, slot, doc = "gravity", "body_force", "gravity body force"
    schema = Table({
        "acceleration_m_per_s2": Number("magnitude of gravity (m/s^2); the case sets its direction "
                                        "(down, or the slope frame)", minimum=0, default=9.81),
    })
    sets = ("gravity",)

    def __init__(self, params: Section):
        super().__init__(params)
        self.g = float(params.acceleration_m_per_s2)

    def vector(self, ctx: BuildContext) -> np.ndarray:
        return self.g * np.asarray(ctx.gravity_direction, dtype=float)

    def stages(self, ctx: BuildContext):
        return [st.GravityStage(self.vector(ctx))]

    def state(self, ctx: BuildContext):
        return {"gravity": self.vector(ctx)}


@effect
class Pressure(MpsEffect):
    """Incompressibility: pressure Poisson equation, free surface and correction (physics.md §4.4)."""

    name, slot = "pressure", "incompressibility"
    doc = "incompressibility: pressure Poisson equation, free surface, correction"
    schema = Table({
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
    })

    def stages(self, ctx: BuildContext):
        c = ctx.config
        solver = SPDSolver("pressure", c.pressure_tol, c.max_iterations, c.solver, c.amg_threshold)
        omega = self.params.viscous_coupling if VISCOUS_STRESS in ctx.slots else 0.0
        out = []
        if omega > 0.0:
            out.append(st.PressurePredictorStage())
        out += [st.NumberDensityStage(),
                st.FreeSurfaceStage(self.params.surface_ratio, self.params.surface_count_ratio),
                st.PressureStage(self.params.relaxation_gamma, self.params.compressibility_per_pa,
                                 self.params.clamp_negative, solver, omega),
                st.CorrectionStage()]
        return out


@effect
class Viscosity(MpsEffect):
    """Viscous stress with the Newtonian viscosity of ``[fluid]`` or the one an effect sets (Bingham)."""

    name, slot = "viscosity", VISCOUS_STRESS
    doc = "viscous stress (Newtonian from [fluid], or the Bingham law)"
    schema = Table({})

    def stages(self, ctx: BuildContext):
        c = ctx.config
        solver = SPDSolver("viscosity", c.viscosity_tol, c.max_iterations, c.solver, c.amg_threshold)
        return [st.ViscosityStage(c.viscosity_mode, solver)]

    @classmethod
    def check_scene(cls, scene: Section, ctx: Context) -> None:
        laws = setters("viscosity")
        if scene.fluid.viscosity_pa_s is None and not any(n in scene.effects for n in laws):
            raise ctx.error("fluid.viscosity_pa_s", f"missing required key ([effects.{cls.name}] needs the "
                                                    "Newtonian viscosity, or add "
                                                    + " or ".join(f"[effects.{n}]" for n in laws) + ")")


@effect
class Bingham(MpsEffect):
    """Bingham fluid: bi-viscosity (two forms) or Papanastasiou (physics.md §4.2)."""

    name, slot = "bingham", "rheology"
    doc = "Bingham fluid: bi-viscosity (two forms) or Papanastasiou"
    schema = Table({
        "yield_stress_pa": Number("yield value tau_y (Pa)", minimum=0),
        "plastic_viscosity_pa_s": Number("plastic viscosity mu_p (Pa s)", exclusive_minimum=0),
        "yield_point_r": Number("yield point parameter r = mu_p / mu_0 (-)", exclusive_minimum=0,
                                exclusive_maximum=1, default=0.01),
        "law": String("constitutive law", choices=LAWS, default="bi_viscosity"),
        "papanastasiou_m_s": Number("exponent m of the Papanastasiou law (s)", exclusive_minimum=0,
                                    default=1000.0),
    })
    requires = ("viscosity",)
    sets = ("viscosity",)

    def __init__(self, params: Section):
        super().__init__(params)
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

    def state(self, ctx: BuildContext):
        return {"viscosity": self.rest_viscosity}

    @classmethod
    def check_scene(cls, scene: Section, ctx: Context) -> None:
        if scene.fluid.viscosity_pa_s is not None:
            raise ctx.error("fluid.viscosity_pa_s", "the Bingham law sets the viscosity; remove this key or "
                                                    f"[effects.{cls.name}]")


@effect
class WallSlip(MpsEffect):
    """Basal Navier slip :math:`\\tau_b = \\beta_s u_b` on the bed walls (McClung & Clarke 1987)."""

    name, slot = "wall_slip", "bed_slip"
    doc = "basal Navier slip (McClung & Clarke 1987) on the bed walls"
    schema = Table({
        "beta_pa_s_per_m": Number("Navier slip coefficient beta_s of the bed: tau_b = beta_s u_b (Pa s/m); "
                                  "0 is free slip, large is no slip", minimum=0),
    })
    requires = ("viscosity",)
    sets = ("slip",)
    #: cases whose walls are all moving or periodic plates: no bed to slip on
    NO_BED = ("couette", "poiseuille")

    def __init__(self, params: Section):
        super().__init__(params)
        self.beta = float(params.beta_pa_s_per_m)

    def state(self, ctx: BuildContext):
        return {"slip": self.beta}

    @classmethod
    def check_scene(cls, scene: Section, ctx: Context) -> None:
        if scene.case.kind in cls.NO_BED:
            raise ctx.error(f"effects.{cls.name}", f"case {scene.case.kind!r} has no slip walls (the bed of "
                                                   "film, glide_box, grid and the tank cases slips)")


@effect
class Collision(MpsEffect):
    """Collision safety net: pairs closer than a fraction of l0 exchange momentum (counted)."""

    name, slot = "collision", "collision"
    doc = "collision safety net for particles that come too close (counted)"
    schema = Table({
        "distance_ratio": Number("pairs closer than ratio * l0 collide (-)", exclusive_minimum=0,
                                 exclusive_maximum=1, default=0.5),
        "restitution": Number("restitution coefficient of the collision (-)", minimum=0, maximum=1,
                              default=0.2),
    })

    def stages(self, ctx: BuildContext):
        return [st.CollisionStage(self.params.distance_ratio, self.params.restitution)]


def build_stages(effects: dict, ctx: BuildContext) -> list:
    """Stages of the listed effects (instances from ``EFFECTS.build``)."""
    out = []
    for e in effects.values():
        out += e.stages(ctx)
    return out


def solver_state(effects: dict, ctx: BuildContext) -> dict[str, Any]:
    """The solver state the listed effects set (``gravity``, ``viscosity``, ``slip``)."""
    out: dict[str, Any] = {}
    for e in effects.values():
        out.update(e.state(ctx))
    return out


def filled_slots(effects: dict) -> frozenset:
    """The slots the listed effects fill."""
    return frozenset(e.slot for e in effects.values())


def effects_from_dict(spec: dict) -> dict:
    """Build effect instances from plain parameter dicts, e.g. ``{"gravity": {}, "pressure": {}}``.

    Validates through the registry schema (defaults filled), for Python callers without a scene file.
    """
    table = EFFECTS.table_spec()
    section = table.check(spec, "effects", Context(source="<python>"))
    return EFFECTS.build(section)
