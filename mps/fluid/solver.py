"""The MPS integrator: particle state, the ordered stages, time-step control and checkpoint state.

:class:`Simulation` advances a :class:`~mps.fluid.particles.ParticleArrays` with the stages built from a
scene's effects (:func:`runout.adapters.mps.effects.build_stages`). It keeps everything that carries over between
steps either in its state (positions, velocities, pressure: the warm start) or rebuilds it
deterministically at checkpoint steps (the neighbour list and the AMG hierarchies), so a run resumed
from a checkpoint equals the uninterrupted run bit for bit.
"""

from __future__ import annotations

import time
from typing import Callable

import numba
import numpy as np
from numba import njit, prange

from dem_terrains.errors import SimulationError
from mps.core.neighbors import NeighborList
from mps.fluid.config import SolverConfig
from mps.fluid.particles import FLUID, ParticleArrays
from mps.fluid.stages import CourantStage, MoveStage, NeighborStage, Stage, StageRunner


@njit(cache=True, parallel=True)
def _max_speed2(u, n):
    """Largest squared speed of the first ``n`` rows; NaN when any of them is NaN (numba's ``max``
    skipped NaN, so a diverged state looked like a fluid at rest)."""
    best = np.zeros(n)
    for i in prange(n):
        s = 0.0
        for a in range(u.shape[1]):
            s += u[i, a] * u[i, a]
        best[i] = s
    m = 0.0
    for i in range(n):
        v = best[i]
        if v != v:
            return v
        if v > m:
            m = v
    return m


#: below this many particles the kernels run on one thread (config.threads = 0)
SERIAL_BELOW = 5000

#: a step whose velocity would move a particle farther than this many Courant distances C l0 is
#: taken again with a shorter step (see :meth:`Simulation.guarded_step`)
STEP_GUARD = 1.05
#: largest number of shorter retries of one step
MAX_STEP_RETRIES = 30


class Simulation:
    """One MPS run.

    Parameters
    ----------
    particles : ParticleArrays
        Fluid, wall and dummy particles (fluid first).
    config : SolverConfig
    stages : list of Stage
        The effect stages (``move``, ``neighbors`` and ``courant`` are added here).
    viscosity : float
        Newtonian dynamic viscosity (Pa s) of every fluid particle; a rheology stage overrides it.
    slip : float or None
        Navier slip coefficient :math:`\\beta_s` (Pa s/m) of the walls flagged ``wall_slip``; ``None``:
        no slip law (no-slip walls).
    gravity : ndarray of shape (d,), optional
        Body force (m/s^2) the walls' hydrostatic pressure extrapolation uses (the ``gravity`` stage
        applies it).
    rebuild_every : int
        Force a neighbour-list and hierarchy rebuild every this many steps (the checkpoint interval),
        0 for never.
    """

    def __init__(self, particles: ParticleArrays, config: SolverConfig, stages: list[Stage], *,
                 viscosity: float = 0.0, slip: float | None = None, rebuild_every: int = 0,
                 gravity=None):

        self.config = config
        self.particles = particles
        self.runner = StageRunner(list(stages) + [MoveStage(), NeighborStage(), CourantStage()])
        self.viscosity = float(viscosity)
        self.slip_on = slip is not None
        self.beta_s = float(slip) if slip is not None else 0.0
        self.rebuild_every = int(rebuild_every)
        self.gravity = np.zeros(config.dim) if gravity is None else np.asarray(gravity, dtype=np.float64)
        self.nlist = NeighborList(config.search_radius, config.skin,
                                  periodic=list(config.per[:config.dim]), box_lo=list(config.lo[:config.dim]),
                                  box=list(config.box[:config.dim]))
        self.t = 0.0
        self.step_count = 0
        self.dt = config.dt_initial if config.dt_initial is not None else config.dt_max
        self.totals = {"collisions": 0, "neighbor_builds": 0}
        self.step_stats: dict = {}
        self.neighbor_seconds = 0.0
        self.step_seconds = 0.0
        self._setup_arrays()
        self.update_neighbors(force=True)

    # -- bookkeeping ----------------------------------------------------------------------------
    def _setup_arrays(self) -> None:
        p = self.particles
        self.n_fluid = p.n_fluid
        self.n_unknowns = p.n_unknowns
        if len(p) and np.any(p.kind[:self.n_fluid] != FLUID):
            raise ValueError("fluid particles must come first")
        nf, nu, d = self.n_fluid, self.n_unknowns, self.config.dim
        self.mu = np.full(nf, self.viscosity)
        self.shear_rate = np.zeros(nf)
        self.grad_old = np.zeros((nf, d))
        self.u_star = self.particles.u[:nf].copy()
        self.n_star = np.zeros(nu)
        self.p_proj = self.particles.p[:nu] - self.particles.p_visc[:nu]
        self.count = np.zeros(nu, dtype=np.int64)
        self.surface = np.zeros(nu, dtype=np.bool_)
        moving = np.flatnonzero((p.kind != FLUID) & np.any(p.wall_velocity != 0.0, axis=1))
        self.moving_walls = moving if len(moving) else None

    def replace_particles(self, particles: ParticleArrays) -> None:
        """Swap in a new particle set (walls grown, particles removed); rebuilds the lists and solvers."""
        self.particles = particles
        self._setup_arrays()
        self.runner.reset()
        self.update_neighbors(force=True)

    def threads(self) -> int:
        """Threads for the particle kernels of this run (results do not depend on it)."""
        available = numba.config.NUMBA_NUM_THREADS
        wanted = self.config.threads or (1 if len(self.particles) < SERIAL_BELOW else available)
        return max(1, min(wanted, available))

    def update_neighbors(self, force: bool = False) -> None:
        start = time.perf_counter()
        if self.nlist.update(self.particles.x, force=force):
            self.totals["neighbor_builds"] += 1
        self.neighbor_seconds += time.perf_counter() - start

    def wrap_periodic(self) -> None:
        c = self.config
        for a in range(c.dim):
            if c.per[a]:
                x = self.particles.x[:, a]
                np.subtract(x, c.box[a] * np.floor((x - c.lo[a]) / c.box[a]), out=x)

    @property
    def stage_names(self) -> tuple[str, ...]:
        return self.runner.names

    def max_speed(self) -> float:
        return float(np.sqrt(_max_speed2(self.particles.u, self.n_fluid)))

    def kinetic_energy(self) -> float:
        """:math:`\\sum \\tfrac12 m |u|^2` with :math:`m = \\rho l_0^d` (J, per metre of depth in 2-D)."""
        u = self.particles.u[:self.n_fluid]
        mass = self.config.density * self.config.l0 ** self.config.dim
        return float(0.5 * mass * np.sum(u * u))

    def front_position(self) -> float:
        """Largest coordinate of the fluid along ``config.front_axis`` (m)."""
        if self.n_fluid == 0:
            return float("nan")
        return float(self.particles.x[:self.n_fluid, self.config.front_axis].max())

    def diffusion_number(self, dt: float) -> float:
        """:math:`\\nu_{max}\\Delta t/l_0^2` with the largest particle viscosity."""
        if self.n_fluid == 0:
            return 0.0
        return float(self.mu.max()) / self.config.density * dt / self.config.l0 ** 2

    def coupling_weight(self, dt: float) -> float:
        """Weight of the Stokes-pressure update: :math:`s = \\mathrm{clip}(\\log_{10} D_L / 2, 0, 1)`.

        :math:`D_L = \\nu_{max}\\Delta t/L^2` with L the largest fluid extent: 0 in inertial flow
        (:math:`D_L \\le 1`), 1 in creeping flow (:math:`D_L \\ge 100`), where it is then exactly 1
        so that creeping runs scale exactly with viscosity and time.
        """
        if self.n_fluid == 0:
            return 0.0
        x = self.particles.x[:self.n_fluid]
        extent = float(np.max(x.max(axis=0) - x.min(axis=0))) + self.config.l0
        d = float(self.mu.max()) / self.config.density * dt / extent ** 2
        if d <= 1.0:
            return 0.0
        return min(1.0, 0.5 * float(np.log10(d)))

    def explicit_dt_limit(self) -> float:
        """Largest stable step of forced explicit viscosity, :math:`D\\,l_0^2/\\nu_{max}` (inf otherwise)."""
        c = self.config
        visc = self.runner.get("viscosity")
        if visc is not None and visc.mode == "explicit" and self.n_fluid:
            numax = float(self.mu.max()) / c.density
            if numax > 0.0:
                return c.diffusion_number * c.l0 ** 2 / numax
        return np.inf

    def choose_dt(self) -> None:
        """Next step: :math:`\\min(\\Delta t_{max}, C l_0/|u|_{max}, \\Delta t_{visc})`.

        Raises
        ------
        SimulationError
            When the fluid velocity is not finite (the run diverged): the run stops with that reason
            instead of stepping on with NaN.
        """
        c = self.config
        dt = c.dt_max
        vmax = self.max_speed()
        if not np.isfinite(vmax):
            raise SimulationError(f"MPS run diverged: non-finite fluid velocity after step {self.step_count + 1} "
                                  f"(t = {self.t:.6g} s, dt = {self.dt:.3g} s)")
        if vmax > 0.0:
            dt = min(dt, c.courant * c.l0 / vmax)
        self.dt = min(dt, self.explicit_dt_limit())

    # -- stepping --------------------------------------------------------------------------------
    def _saved_step(self) -> tuple:
        """What a step changes and a retry must restore (see :meth:`guarded_step`)."""
        p, nf, nu = self.particles, self.n_fluid, self.n_unknowns
        return (p.x.copy(), p.u[:nf].copy(), p.p[:nu].copy(), p.p_visc[:nu].copy(), self.u_star.copy(),
                self.mu.copy(), self.totals["collisions"])

    def _restore_step(self, saved: tuple) -> None:
        p, nf, nu = self.particles, self.n_fluid, self.n_unknowns
        x, u, pressure, p_visc, u_star, mu, collisions = saved
        p.x[:] = x
        p.u[:nf] = u
        p.p[:nu] = pressure
        p.p_visc[:nu] = p_visc
        self.u_star[:] = u_star
        self.mu[:] = mu
        self.totals["collisions"] = collisions

    def guarded_step(self, dt: float) -> float:
        """Run the stages of one step; return the step length they were run with.

        The Courant control (:meth:`choose_dt`) sees only the velocity at the start of a step. A fluid
        at rest (the first step, the start after settling) or a sudden acceleration gives it nothing to
        go on: a dam break at ``dt_max = 0.05 s`` moved particles 1e5 l0 in its first step and then
        crawled on at 1e-7 s steps. So a step whose velocity breaks the Courant limit by more than
        ``STEP_GUARD`` (5 %), :math:`\\Delta t\\,|u|_{max} > 1.05\\,C l_0`, checked on the predicted
        velocity :math:`u^*` before the particles move and on :math:`u^{n+1}` at the end, is taken again
        from its start with :math:`\\Delta t = C l_0/|u|_{max}` (``totals["step_retries"]`` counts
        them). A run that keeps to the limit never retries, so its results are unchanged.
        """
        c = self.config
        move, courant = self.runner.index("move"), self.runner.index("courant")
        limit = STEP_GUARD * c.courant * c.l0
        saved = self._saved_step()
        for attempt in range(MAX_STEP_RETRIES + 1):
            last = attempt == MAX_STEP_RETRIES
            self.step_stats = {"pressure_iterations": 0, "viscosity_iterations": 0, "collisions": 0,
                               "surface_particles": 0}
            self.runner.run(self, dt, 0, move)
            vmax = self.max_speed()
            if vmax * dt <= limit or last:
                self.runner.run(self, dt, move, courant)
                vmax = self.max_speed()
                if vmax * dt <= limit or last:
                    self.runner.run(self, dt, courant)
                    return dt
            self._restore_step(saved)
            dt = c.courant * c.l0 / vmax if np.isfinite(vmax) else 0.01 * dt
            self.totals["step_retries"] = self.totals.get("step_retries", 0) + 1
        raise AssertionError("unreachable")

    def step(self, t_end: float | None = None) -> float:
        """Advance one step (truncated to end at ``t_end``); return the step length.

        The step is at most the explicit viscous limit when explicit viscosity is forced (also the
        first step and the settling steps, which :meth:`choose_dt` has not seen), and it is shortened
        when its velocity would break the Courant limit (:meth:`guarded_step`).
        """
        dt = min(self.dt, self.explicit_dt_limit())
        if t_end is not None and self.t + dt > t_end:
            dt = t_end - self.t
        forced = self.rebuild_every > 0 and self.step_count % self.rebuild_every == 0
        start = time.perf_counter()
        previous = numba.get_num_threads()
        numba.set_num_threads(self.threads())
        try:
            if forced:
                self.runner.reset()
            self.update_neighbors(force=forced)
            dt = self.guarded_step(dt)
        except SimulationError as exc:  # say where and what to change (one line for the CLI, exit 3)
            where = ("" if " step " in str(exc)
                     else f"step {self.step_count + 1} (t = {self.t:.6g} s, dt = {dt:.3g} s): ")
            raise SimulationError(f"{where}{exc}; the keys to change: numerics.dt_max_s or numerics.courant "
                                  "(smaller), numerics.max_iterations (larger) or numerics.l0_m") from None
        finally:
            numba.set_num_threads(previous)
            self.step_seconds += time.perf_counter() - start
        self.t += dt
        self.step_count += 1
        return dt

    def settle(self, steps: int, dt: float) -> None:
        """Settling before release: ``steps`` steps of length ``dt`` with the velocity reset to zero
        after each, then time, step count and the initial positions ``x0`` reset.

        The pressure (including its Stokes part) relaxes to the load while the particles hardly move,
        so that the run starts from a settled packing and a balanced pressure instead of a lattice at
        rest with no pressure.
        """
        saved = self.dt
        for _ in range(int(steps)):
            self.dt = dt
            self.step()
            self.particles.u[:self.n_fluid] = 0.0
        self.t = 0.0
        self.step_count = 0
        self.dt = saved
        self.particles.x0[:] = self.particles.x
        self.totals["settling_steps"] = int(steps)

    def run(self, t_end: float, callback: Callable[["Simulation", float], None] | None = None,
            max_steps: int | None = None) -> None:
        """Step until ``t_end`` (s) or ``max_steps``; ``callback(sim, dt)`` after each step."""
        steps = 0
        while self.t < t_end * (1 - 1e-12) and (max_steps is None or steps < max_steps):
            dt = self.step(t_end)
            steps += 1
            if callback is not None:
                callback(self, dt)

    # -- checkpoint state -------------------------------------------------------------------------
    def state(self) -> dict:
        """Everything the next step reads (arrays and scalars) for :class:`runout.io.checkpoint.Checkpointer`."""
        state = {f"p_{k}": v.copy() for k, v in self.particles.as_dict().items()}
        state.update({"t": self.t, "step_count": self.step_count, "dt": self.dt,
                      "totals": dict(self.totals), "calls": dict(self.runner.calls)})
        return state

    def load_state(self, state: dict) -> None:
        arrays = {k[2:]: np.asarray(v) for k, v in state.items() if k.startswith("p_")}
        self.particles = ParticleArrays(self.config.dim, arrays)
        self._setup_arrays()
        self.t = float(state["t"])
        self.step_count = int(state["step_count"])
        self.dt = float(state["dt"])
        self.totals = {k: int(v) for k, v in dict(state["totals"]).items()}
        for k, v in dict(state.get("calls", {})).items():
            if k in self.runner.calls:
                self.runner.calls[k] = int(v)
        self.runner.reset()
        self.update_neighbors(force=True)
