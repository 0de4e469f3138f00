"""The stages of the semi-implicit MPS step, in the order :data:`ORDER` (run by
:class:`mps.core.stages.StageRunner`, which times and counts them).

The order follows the algorithm (MPS-Basic's ``stepForward``; physics.md §4.4)::

    rheology -> gravity -> pressure_predictor -> viscosity -> move -> neighbors -> collision
    -> number_density -> free_surface -> pressure -> correction -> courant

Effects contribute stages (:mod:`runout.adapters.mps.effects`); ``move``, ``neighbors`` and ``courant`` are always
there. ``rheology`` comes first: the viscosity of the step is a function of the strain rate of
:math:`u^n`, before gravity adds its uniform increment (which the walls would turn into a spurious
shear). An effect that is not in the scene contributes nothing, so its kernels are never called: the
runner's counters prove it.
"""

from __future__ import annotations

import numpy as np

from mps.core.stages import Stage
from mps.fluid import collision as collision_kernels
from mps.fluid import operators as ops
from mps.fluid import pressure as ppe
from mps.fluid import rheology
from mps.fluid import viscosity as visc
from mps.fluid.linalg import SPDSolver

ORDER = ("rheology", "gravity", "pressure_predictor", "viscosity", "move", "neighbors", "collision",
         "number_density", "free_surface", "pressure", "correction", "courant")


# --- always present -----------------------------------------------------------------------------
class MoveStage(Stage):
    """:math:`x^* = x^n + \\Delta t\\,u^*`; walls move with their prescribed velocity; periodic wrap."""

    name = "move"

    def run(self, sim, dt):
        p = sim.particles
        nf = sim.n_fluid
        p.x[:nf] += dt * p.u[:nf]
        if sim.moving_walls is not None:
            p.x[sim.moving_walls] += dt * p.wall_velocity[sim.moving_walls]
        sim.wrap_periodic()


class NeighborStage(Stage):
    """Keeps the Verlet list valid at the current positions (rebuilt when particles moved skin/2)."""

    name = "neighbors"

    def run(self, sim, dt):
        sim.update_neighbors()


class CourantStage(Stage):
    """Next time step: :math:`\\Delta t = \\min(\\Delta t_{max}, C l_0/|u|_{max}, \\Delta t_{visc})`."""

    name = "courant"

    def run(self, sim, dt):
        sim.choose_dt()


# --- effects ------------------------------------------------------------------------------------
class GravityStage(Stage):
    """:math:`u \\leftarrow u + \\Delta t\\,g` (body force of the predictor)."""

    name = "gravity"

    def __init__(self, g: np.ndarray):
        self.g = np.asarray(g, dtype=np.float64)

    def run(self, sim, dt):
        sim.particles.u[:sim.n_fluid] += dt * self.g


class RheologyStage(Stage):
    """Bingham viscosity :math:`\\eta_i(\\dot\\gamma_i)` from the corrected velocity gradient at :math:`t^n`."""

    name = "rheology"

    def __init__(self, law: str, tau_y: float, mu_p: float, mu_0: float, m: float):
        self.law = rheology.law_code(law)
        self.tau_y, self.mu_p, self.mu_0, self.m = float(tau_y), float(mu_p), float(mu_0), float(m)

    def run(self, sim, dt):
        p, c = sim.particles, sim.config
        nf = sim.n_fluid
        grad = np.empty((nf, c.dim, c.dim))
        velocity = p.u.copy()
        velocity[:nf] = sim.u_star
        ops.velocity_gradient(p.x, velocity, p.kind, p.wall_normal, p.wall_depth, p.wall_velocity, p.wall_slip,
                              sim.mu, sim.beta_s, sim.slip_on, c.d_min, sim.nlist.indptr, sim.nlist.indices,
                              c.consts.re_n, c.consts.n0, c.per, c.box, nf, grad)
        ops.strain_rate(grad, nf, sim.shear_rate)
        rheology.viscosity_field(sim.shear_rate, self.law, self.tau_y, self.mu_p, self.mu_0, self.m, nf,
                                 sim.mu)


class PressurePredictorStage(Stage):
    """Viscous coupling: :math:`u \\leftarrow u - \\Delta t\\langle\\nabla P_v^n\\rangle/\\rho` (corrected
    gradient, :func:`mps.fluid.operators.corrected_gradient`) before the viscous solve.

    :math:`P_v` is the Stokes part of the pressure (see :class:`PressureStage`); putting it in the
    predictor lets the implicit viscous solve balance it, which a projection alone cannot do when the
    diffusion number is huge (creeping flow).
    """

    name = "pressure_predictor"

    def run(self, sim, dt):
        p, c = sim.particles, sim.config
        nf = sim.n_fluid
        if not np.any(p.p_visc[:sim.n_unknowns]):  # inertial flow: the coupling weight is 0
            sim.grad_old[:] = 0.0
            return
        ops.corrected_gradient(p.x, p.p_visc, p.kind, sim.nlist.indptr, sim.nlist.indices, c.consts.re_n,
                               c.consts.n0, c.per, c.box, nf, sim.grad_old)
        p.u[:nf] -= (dt / c.density) * sim.grad_old


class ViscosityStage(Stage):
    """Explicit or implicit (backward Euler) viscous update, chosen per step by the diffusion number."""

    name = "viscosity"

    def __init__(self, mode: str, solver: SPDSolver):
        self.mode = mode
        self.solver = solver
        self.last_mode = None

    def implicit_needed(self, sim, dt) -> bool:
        if self.mode != "auto":
            return self.mode == "implicit"
        return sim.diffusion_number(dt) > sim.config.diffusion_number

    def reset(self):
        self.solver.reset()

    def run(self, sim, dt):
        p, c = sim.particles, sim.config
        nf = sim.n_fluid
        coef = c.consts.laplacian_factor / c.density
        args = (p.kind, p.wall_normal, p.wall_depth, p.wall_velocity, p.wall_slip, sim.mu, sim.beta_s,
                sim.slip_on, c.d_min)
        if not self.implicit_needed(sim, dt):
            out = np.empty((nf, c.dim))
            visc.explicit_viscosity(p.x, p.u, *args, sim.nlist.indptr, sim.nlist.indices, c.consts.re_lap,
                                    coef, dt, c.per, c.box, nf, out)
            p.u[:nf] = out
            self.last_mode = "explicit"
            sim.u_star[:] = out
            return
        rowptr, cols, vals, rhs = visc.assemble_implicit(p.x, p.u, *args, sim.nlist.indptr, sim.nlist.indices,
                                                         c.consts.re_lap, coef, dt, c.per, c.box, nf)
        sol = np.ascontiguousarray(p.u[:nf]).reshape(-1).copy()
        stats = self.solver.solve(rowptr, cols, vals, rhs, sol)
        p.u[:nf] = sol.reshape(nf, c.dim)
        self.last_mode = "implicit"
        sim.step_stats["viscosity_iterations"] = stats.iterations
        sim.u_star[:] = p.u[:nf]


class CollisionStage(Stage):
    """Collision safety net (:mod:`mps.fluid.collision`), counted."""

    name = "collision"

    def __init__(self, distance_ratio: float, restitution: float):
        self.distance_ratio = float(distance_ratio)
        self.restitution = float(restitution)

    def run(self, sim, dt):
        p, c = sim.particles, sim.config
        hits = collision_kernels.collide(p.x, p.u, p.kind, sim.nlist.indptr, sim.nlist.indices,
                                         self.distance_ratio * c.l0, self.restitution, dt, c.per, c.box,
                                         sim.n_fluid)
        sim.step_stats["collisions"] = hits
        sim.totals["collisions"] += hits


class NumberDensityStage(Stage):
    """:math:`n^*_i` and neighbour counts at the predicted positions."""

    name = "number_density"

    def run(self, sim, dt):
        p, c = sim.particles, sim.config
        nu = sim.n_unknowns
        ops.number_density(p.x, sim.nlist.indptr, sim.nlist.indices, c.consts.re_n, c.per, c.box, nu,
                           sim.n_star, sim.count)


class FreeSurfaceStage(Stage):
    """Surface flags from number density and neighbour count (:func:`mps.fluid.pressure.free_surface`)."""

    name = "free_surface"

    def __init__(self, beta: float, beta_count: float):
        self.beta, self.beta_count = float(beta), float(beta_count)

    def run(self, sim, dt):
        c = sim.config
        ppe.free_surface(sim.n_star, sim.count, c.consts.n0, c.consts.count0, self.beta, self.beta_count,
                         sim.n_unknowns, sim.surface)
        sim.step_stats["surface_particles"] = int(np.count_nonzero(sim.surface[:sim.n_fluid]))


class PressureStage(Stage):
    """Assemble and solve the PPE (warm start from the previous projection pressure), clamp P >= 0.

    With ``viscous_coupling`` the Stokes part of the pressure is updated after the solve by the local
    Uzawa step with the viscous Schur-complement approximation :math:`S^{-1} \\approx \\mu`
    (Cahouet & Chabard 1988; :func:`mps.fluid.pressure.viscous_pressure_update`, divergence from the corrected
    velocity gradient):

    .. math::

        P_{v,i} \\leftarrow \\max\\big(0,\\; P_{v,i} - \\omega\\, s\\, \\mu_i (\\nabla\\cdot u^*)_i\\big),
        \\qquad s = \\mathrm{clip}\\Big(\\tfrac12\\log_{10} D_L, 0, 1\\Big),\\; D_L = \\frac{\\nu_{max}\\Delta t}{L^2}

    where :math:`L` is the extent of the fluid: the weight :math:`s` switches the update off in inertial
    flow (where the projection alone is right and the coupled update is unstable, physics of the
    linear model in docs/mps.md) and on in creeping flow. The reported pressure is the sum.
    """

    name = "pressure"

    def __init__(self, gamma: float, compressibility: float, clamp: bool, solver: SPDSolver,
                 viscous_coupling: float = 0.0):
        self.gamma = float(gamma)
        self.alpha = float(compressibility)
        self.clamp = bool(clamp)
        self.solver = solver
        self.omega = float(viscous_coupling)
        self.workspace: dict = {}  # the matrix arrays, reused from step to step

    def reset(self):
        self.solver.reset()

    def run(self, sim, dt):
        p, c = sim.particles, sim.config
        nu = sim.n_unknowns
        k = c.consts
        coef = k.laplacian_factor / c.density
        diag_extra = self.alpha / (dt * dt)
        surface = sim.surface
        rhs = np.empty(nu)
        ppe.baseline_rhs(sim.n_star, k.n0, self.gamma, dt, surface, nu, rhs)
        rowptr, cols, vals = ppe.assemble_ppe(p.x, p.kind, surface, sim.nlist.indptr, sim.nlist.indices,
                                              k.re_lap, coef, diag_extra, c.per, c.box, nu, self.workspace)
        sol = np.where(surface[:nu], 0.0, p.p[:nu] - p.p_visc[:nu])
        stats = self.solver.solve(rowptr, cols, vals, rhs, sol)
        if self.clamp:
            ppe.clamp_pressure(sol, surface, nu)
        sim.p_proj[:nu] = sol
        weight = sim.coupling_weight(dt) if self.omega > 0.0 else 0.0
        if weight == 0.0:
            p.p_visc[:nu] = 0.0  # inertial flow: the projection alone carries the pressure
        else:
            nf = sim.n_fluid
            grad = np.empty((nf, c.dim, c.dim))
            ops.velocity_gradient(p.x, p.u, p.kind, p.wall_normal, p.wall_depth, p.wall_velocity, p.wall_slip,
                                  sim.mu, sim.beta_s, sim.slip_on, c.d_min, sim.nlist.indptr, sim.nlist.indices,
                                  k.re_n, k.n0, c.per, c.box, nf, grad)
            div = np.trace(grad, axis1=1, axis2=2).copy()
            ppe.viscous_pressure_update(p.x, p.kind, sim.mu, div, surface, sim.nlist.indptr, sim.nlist.indices,
                                        k.re_n, self.omega * weight, sim.gravity, c.density, c.per, c.box, nf, nu,
                                        p.p_visc)
        p.p[:nu] = sol + p.p_visc[:nu]
        sim.step_stats["pressure_iterations"] = stats.iterations


class CorrectionStage(Stage):
    """:math:`u' = -\\frac{\\Delta t}{\\rho}\\langle\\nabla P^{n+1}\\rangle` (projection pressure), :math:`u \\mathrel{+}= u'`, :math:`x \\mathrel{+}= \\Delta t\\,u'`."""

    name = "correction"

    def run(self, sim, dt):
        p, c = sim.particles, sim.config
        nf = sim.n_fluid
        grad = np.empty((nf, c.dim))
        ops.pressure_gradient(p.x, sim.p_proj, p.kind, sim.nlist.indptr, sim.nlist.indices, c.consts.re_n,
                              c.consts.n0, c.per, c.box, nf, grad)
        du = (-dt / c.density) * grad
        p.u[:nf] += du
        p.x[:nf] += dt * du
        sim.wrap_periodic()
