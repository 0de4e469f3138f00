"""A scene turned into a running simulation: effects, pair table, case, time step, solver and phases.

Phases: a case may settle first (``settle_time_s``, gravity along ``settle_direction``, mould walls in
place); time then runs from ``-settle_time_s`` to 0, when the moulds vanish, gravity takes its final
direction, the dissipated energies restart from zero and displacements are measured from there.
"""

from __future__ import annotations

import math

import numpy as np

from mps.granular import materials as M
from mps.granular.particles import ParticleArrays
from mps.granular.solver import GranularSolver, TerrainWall
from mps.granular.timestep import MAX_IMPACT_OVERLAP, choose_time_step, impact_overlaps, stiffening_needed
from runout.adapters.granular.cases import Setup, build_case, materials_of
from runout.adapters.granular.effects import EFFECTS, NORMAL, effect_slots, fill_table, law_names, modes, solver_state
from runout.errors import InputError


class Simulation:
    """Build and advance the run a scene describes.

    Parameters
    ----------
    scene : Scene
        Validated granular scene.
    drop_effects : sequence of str
        Effects to leave out (``rolling_check`` runs without ``rolling_resistance``).
    """

    def __init__(self, scene, *, drop_effects=()):
        self.scene = scene
        sections = {k: v for k, v in scene.effects.items() if k not in drop_effects}
        self.effects = EFFECTS.build(sections)
        self.effect_names = tuple(self.effects)
        numerics = scene.numerics
        self.dimension = numerics.dimension
        self.materials = materials_of(scene)
        self.effect_slots = effect_slots(self.effects)
        self.solver_state = solver_state(self.effects)
        self.table = fill_table(self.effects, M.PairTable(self.materials), self.dimension)
        self.g = self.solver_state.get("gravity", 0.0)
        laws = law_names(self.effects)
        rng = np.random.default_rng(scene.seed)
        self.setup: Setup = build_case(scene, self.table, rng, gravity=self.g,
                                       normal_law=None if laws is None else laws[NORMAL])
        speed_scale = numerics.max_speed_m_per_s or self._speed_scale()
        r_min = 0.5 * min(m.min_diameter_m for m in self.materials)
        if laws is None:
            self.time_step = None
            dt = numerics.speed_step_fraction * r_min / max(speed_scale, 1e-9)
        else:
            self.time_step = choose_time_step(self.table, self.dimension, laws["normal"], modes(self.effects),
                                              fraction=numerics.time_step_fraction, speed_scale=speed_scale,
                                              speed_fraction=numerics.speed_step_fraction)
            dt = self.time_step.dt_s
            # the impact check takes the drop-height estimate even when max_speed_m_per_s is lower: grains
            # reach that speed whatever the time step's scale (with 0.05 m/s given for a 12 mm column,
            # contacts 3 times too soft were accepted and 96 of its 97 grains fell through the floor)
            self._check_overlap(laws["normal"], max(speed_scale, self._speed_scale()))
        self.dt = dt
        densities = [m.density_kg_per_m3 for m in self.materials]
        particles = ParticleArrays.create(self.setup.positions, self.setup.radius, self.setup.material, densities,
                                          self.dimension, self.setup.velocity, self.setup.spin)
        self.settle_steps = int(round(self.setup.settle_time_s / dt))
        self.main_steps = int(math.ceil(numerics.t_end_s / dt - 1e-9))
        settling = self.settle_steps > 0
        direction = self.setup.settle_direction if settling else self.setup.gravity_direction
        gravity = None if "gravity" not in self.solver_state else self.g * np.asarray(direction, dtype=float)
        terrain = TerrainWall(self.setup.terrain) if self.setup.terrain is not None else None
        skin = numerics.skin_fraction * min(m.min_diameter_m for m in self.materials)
        self.solver = GranularSolver(particles, self.setup.walls, self.table, laws, self.effect_slots,
                                     dimension=self.dimension, dt=dt, gravity=gravity, skin=skin, terrain=terrain)
        self.solver.t0 = -self.settle_steps * dt
        self.solver.initialize()
        self.x0 = particles.x.copy()
        if not settling:
            self._remove_moulds()

    def _check_overlap(self, law: str, speed_scale: float) -> None:
        """Refuse contacts so soft that an impact at the speed scale pushes a grain through a wall; the
        message names the key that sets the stiffness of the pairs over the limit and its allowed range
        (the stiffening the worst of the pairs that key sets needs)."""
        overlaps = impact_overlaps(self.table, self.dimension, law, speed_scale, self.g)
        pair = max(overlaps, key=overlaps.get)
        if overlaps[pair] > MAX_IMPACT_OVERLAP:
            needs = {}
            for name in (p for p, v in overlaps.items() if v > MAX_IMPACT_OVERLAP):
                key, param, value = self.effects[self.effect_slots[NORMAL]].stiffness_key(*name.split("-"))
                factor = stiffening_needed(self.table, self.dimension, law, speed_scale, self.g, name)
                if factor > needs.get(key, (0.0,))[0]:
                    needs[key] = (factor, param, value)
            key = max(needs, key=lambda k: needs[k][0])
            factor, param, value = needs[key]
            if param == "contact_time_s":
                allowed = f"{param} <= {value / math.sqrt(factor):.4g} s"
            else:
                allowed = f"{param} >= {value * factor:.4g} {'Pa' if law == 'hertz' else 'N/m'}"
            raise InputError(
                f"{self.scene.source}: {key} = {value:.6g} is too soft for this scene: an impact at the speed "
                f"scale {speed_scale:.3g} m/s overlaps the pair {pair} by {overlaps[pair]:.3g} grain radii (at "
                f"most {MAX_IMPACT_OVERLAP:g}: deeper, grains pass through walls and each other); allowed: "
                f"{allowed}")

    def _speed_scale(self) -> float:
        """Largest initial speed (translation or rim speed of the spin) plus the free-fall speed."""
        setup = self.setup
        speed = 0.0 if setup.velocity is None else float(np.max(np.linalg.norm(setup.velocity, axis=1)))
        if setup.spin is not None:
            speed = max(speed, float(np.max(np.abs(setup.spin))) * float(setup.radius.max()))
        return speed + math.sqrt(2.0 * self.g * setup.drop_height_m)

    # -- phases ------------------------------------------------------------------------------------
    @property
    def total_steps(self) -> int:
        return self.settle_steps + self.main_steps

    @property
    def steps(self) -> int:
        return self.solver.steps

    @property
    def settled(self) -> bool:
        return self.solver.steps >= self.settle_steps

    def start_main_phase(self) -> None:
        """t = 0: remove the moulds, tilt gravity, restart the dissipation, remember the positions."""
        self._remove_moulds()
        if "gravity" in self.solver_state:
            self.solver.gravity[:] = self.g * np.asarray(self.setup.gravity_direction, dtype=float)
        self.solver.recompute_forces()
        self.solver.reset_dissipation()
        self.x0 = self.solver.p.x.copy()

    def _remove_moulds(self) -> None:
        count = self.setup.mould_walls
        if count and self.solver.contacts is not None:
            self.solver.remove_walls(range(len(self.setup.walls) - count, len(self.setup.walls)))

    def advance(self, steps: int) -> None:
        """Advance ``steps`` steps, switching phase at t = 0."""
        remaining = int(steps)
        while remaining > 0:
            if self.solver.steps < self.settle_steps:
                chunk = min(remaining, self.settle_steps - self.solver.steps)
                self.solver.step(chunk)
                remaining -= chunk
                if self.solver.steps == self.settle_steps:
                    self.start_main_phase()
            else:
                self.solver.step(remaining)
                remaining = 0

    # -- measurements ------------------------------------------------------------------------------
    def displacement(self) -> np.ndarray:
        """Distance of each particle from its position at t = 0 (m)."""
        return np.linalg.norm(self.solver.p.x - self.x0, axis=1)

    def moving_fraction(self, speed: float) -> float:
        v = np.linalg.norm(self.solver.p.v, axis=1)
        return float(np.mean(v > speed))

    def front_position(self) -> float:
        """99th percentile of the down-slope coordinate (m)."""
        return float(np.percentile(self.solver.p.x @ self.setup.downslope, 99.0))

    def layer_figures(self) -> dict:
        """Per material: median displacement in diameters and fraction moved more than half a diameter."""
        p = self.solver.p
        disp = self.displacement()
        out = {}
        for k, mat in enumerate(self.materials):
            sel = p.material == k
            if not np.any(sel):
                continue
            d = disp[sel] / (2.0 * p.radius[sel])
            out[mat.name] = {"particles": int(sel.sum()), "median_displacement_diameters": float(np.median(d)),
                             "fraction_moved_over_half_diameter": float(np.mean(d > 0.5))}
            if self.setup.lip_m is not None:
                out[mat.name]["fraction_past_lip"] = float(np.mean(p.x[sel] @ self.setup.downslope > self.setup.lip_m))
        return out

    # -- checkpoints ------------------------------------------------------------------------------
    def state(self) -> dict:
        out = self.solver.state()
        out["sim_x0"] = self.x0
        return out

    def restore(self, state: dict) -> None:
        self.solver.restore(state)
        self.x0 = np.array(state["sim_x0"])
