"""The point-mass model in Python: a terrain, a set of effects and numerics, and the kernel they select.

:class:`PointMassModel` packs the scene into the plain arrays of the kernels
(:mod:`runout.pointmass.layout`): the terrain code and table (:mod:`runout.pointmass.surfaces`) and the
member parameter rows with the effects' switches (:mod:`runout.pointmass.protocol`); the same compiled
kernel runs every terrain and effect combination, serially or in parallel. Results come back as
:class:`MemberResults` (per-member figures, distinct visited nodes with their largest speed, and the
recorded paths of member 0 when asked).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from dem_terrains.sampler import aligned_empty
from runout.errors import InputError
from runout.pointmass import layout as L
from runout.pointmass.effects import EFFECTS, default_row
from runout.pointmass.kernel import FP_SIZE, run_parallel, run_serial
from runout.pointmass.protocol import SLOT_NAMES
from runout.pointmass.steppers import tolerances
from runout.pointmass.surfaces import (
    TERRAIN_KERNELS,
    no_table,
    terrain_code,
    uses_table,
)

#: records of member 0 are taken at most this many (a larger need reruns member 0 once)
MAX_RECORDS = 20_000_000
#: below this many members the serial kernel runs them (thread start-up outweighs the work, and the
#: serial kernel is the one a single run has compiled already); results are identical either way
PARALLEL_MIN_MEMBERS = 64
#: members per kernel call of a large ensemble: their visit buffers (``VISIT_BUFFER_BYTES``, reused from
#: block to block) stay small, instead of one buffer for all members (200 MB for 10 000 members, whose
#: first touch cost up to 0.5 s of system time)
MEMBER_BLOCK = 2048
#: size of the per-block visit buffers (node index + speed per slot: 16 bytes)
VISIT_BUFFER_BYTES = 4e7
#: lift-off tolerance on a DEM, in cells: with ``lift_off = "end"`` a path ends when a free point would
#: fly higher than this above the surface. The bicubic interpolant of a slope break of ``Δ = tan α``
#: dips up to ``(2/27) Δ dx`` below the incoming slope line (a Hermite cubic with the central-difference
#: slope at the break node), a spurious convex bump whose negative normal force at speed ended paths at
#: ordinary slope feet; a real crest separates the flight without bound.
LIFT_HEIGHT_CELLS = 0.25


@dataclass(frozen=True)
class Numerics:
    """Integration settings (the scene's ``[numerics]``, SI units).

    Attributes
    ----------
    dt_s : float
        Fixed step of RK4, largest step of Dormand-Prince (s).
    t_max_s : float
        Time limit (s).
    integrator : str
        ``"rk4"`` or ``"dopri5"``.
    rtol, atol_m, atol_mps : float
        Error tolerances of ``dopri5`` (relative; positions m; velocities m/s).
    min_mass_fraction : float
        A point whose mass falls to this fraction of its start mass is exhausted.
    stop_speed_mps : float
        Optional stop speed for runs without friction (0: off).
    max_substeps : int
        Largest number of RK4 stability sub-steps per step.
    stop_rtol : float
        A velocity reversal is a stop when the speed at the root is below this fraction of the speed at
        the start of the step (else it is a sharp turn).
    lift_off : str
        ``"end"``: a negative normal force ends the path (``lift_off``); ``"continue"``: the point keeps
        to the surface with no friction while N < 0 (a short hop over a crest), and such steps are
        counted.
    """

    dt_s: float = 0.05
    t_max_s: float = 300.0
    integrator: str = "rk4"
    rtol: float = 1e-8
    atol_m: float = 1e-6
    atol_mps: float = 1e-6
    min_mass_fraction: float = 1e-6
    stop_speed_mps: float = 0.0
    max_substeps: int = 100000
    stop_rtol: float = 1e-6
    lift_off: str = "end"

    @classmethod
    def from_section(cls, section) -> "Numerics":
        return cls(dt_s=section.dt_s, t_max_s=section.t_max_s, integrator=section.integrator,
                   rtol=section.rtol, atol_m=section.atol_m, atol_mps=section.atol_mps,
                   min_mass_fraction=section.min_mass_fraction, stop_speed_mps=section.stop_speed_mps,
                   max_substeps=section.max_substeps, stop_rtol=section.stop_rtol,
                   lift_off=section.lift_off)

    def array(self, record: bool) -> np.ndarray:
        num = np.zeros(L.N_SIZE)
        num[L.N_DT] = self.dt_s
        num[L.N_TMAX] = self.t_max_s
        num[L.N_METHOD] = L.METHOD_RK4 if self.integrator == "rk4" else L.METHOD_DOPRI5
        num[L.N_RTOL] = self.rtol
        num[L.N_ATOL_X] = self.atol_m
        num[L.N_ATOL_V] = self.atol_mps
        num[L.N_MIN_MASS] = self.min_mass_fraction
        num[L.N_MIN_SPEED] = self.stop_speed_mps
        num[L.N_RECORD] = 1.0 if record else 0.0
        num[L.N_MAX_SUB] = self.max_substeps
        num[L.N_STOP_RTOL] = self.stop_rtol
        num[L.N_LIFT_END] = 1.0 if self.lift_off == "end" else 0.0
        return num


def _gather_visits(vis_node: np.ndarray, vis_v: np.ndarray, cap: int, counts: np.ndarray):
    """The first ``counts[i]`` entries of every slot ``i`` (``cap`` entries each) of the visit buffers,
    concatenated in slot order."""
    total = int(counts.sum())
    first = np.cumsum(counts) - counts
    idx = np.arange(total, dtype=np.int64) + np.repeat(np.arange(counts.size, dtype=np.int64) * cap - first, counts)
    return vis_node[idx], vis_v[idx]


@dataclass
class MemberResults:
    """Results of a set of members.

    Attributes
    ----------
    out : ndarray of shape (n, N_OUT)
        Per-member figures (columns ``layout.O_*``).
    visit_offsets : ndarray of shape (n + 1,)
        Member m's distinct visited nodes are ``visit_nodes[visit_offsets[m]:visit_offsets[m + 1]]``.
    visit_nodes, visit_speeds : ndarray
        Node indices (ascending per member) and the member's largest speed there (m/s).
    records : ndarray of shape (k, N_REC) or None
        Path records of member 0 (columns ``layout.R_*``) when recorded.
    counters : None
        Kept for callers that pass it on (the kernel has no counting build; see
        :func:`runout.accuracy.effect_probes.pointmass_counts` for the proof of absent effects).
    n_nodes : int
        Number of grid nodes.
    """

    out: np.ndarray
    visit_offsets: np.ndarray
    visit_nodes: np.ndarray
    visit_speeds: np.ndarray
    records: np.ndarray | None
    counters: None
    n_nodes: int

    @property
    def size(self) -> int:
        return int(self.out.shape[0])

    def reasons(self) -> list[str]:
        """End reason of every member's main point."""
        return [L.REASON_NAMES[int(r)] for r in self.out[:, L.O_REASON]]

    def visits(self, m: int) -> tuple[np.ndarray, np.ndarray]:
        """Distinct nodes reached by member ``m`` and its largest speed there."""
        a, b = self.visit_offsets[m], self.visit_offsets[m + 1]
        return self.visit_nodes[a:b], self.visit_speeds[a:b]

    @property
    def member_steps(self) -> int:
        """Accepted steps summed over members and their points."""
        return int(self.out[:, L.O_STEPS].sum())


class PointMassModel:
    """A terrain, the active effects and the numerics, ready to run members.

    Parameters
    ----------
    terrain : dem_terrains.Terrain
        Terrain (analytic formula or DEM through the bicubic sampler).
    effects : mapping of str to effect object
        Built effects (``EFFECTS.build(scene.effects)``), in registry order.
    numerics : Numerics
        Integration settings.
    """

    def __init__(self, terrain, effects: Mapping[str, object], numerics: Numerics):
        self.terrain = terrain
        self.effects = dict(effects)
        self.numerics = numerics
        surface = terrain.surface
        # a DEM sampler's evaluator for hot loops (the same interpolant on cell coefficients), if it has one
        surface = getattr(surface, "fast_evaluator", surface)
        code = terrain_code(surface.kernel)
        if code is None:
            raise InputError(f"point-mass model: terrain {terrain.name!r} has a surface kernel "
                             f"{getattr(surface.kernel, '__name__', surface.kernel)!r} the model does not know; "
                             f"supported: {', '.join(k.__name__ for k in TERRAIN_KERNELS if k is not None)}")
        self.tcode = code
        self.table = no_table()
        if uses_table(surface.kernel):
            # a writable copy whose rows keep the cache-line alignment of the sampler's coefficient table
            self.table = aligned_empty(np.shape(surface.table))
            self.table[...] = surface.table
        self.fparams = np.ascontiguousarray(surface.fparams, dtype=np.float64)
        grid = terrain.grid
        x0, y0 = (float(v) for v in grid.xy_of_lower_left)
        nrows, ncols = grid.shape
        self.geo = np.array([x0, y0, float(grid.dx), float(ncols), float(nrows)])
        self.n_nodes = int(grid.number_of_nodes)
        #: lift-off tolerance (m): 0 on exact surfaces; on a DEM a fraction of the cell (see
        #: :data:`LIFT_HEIGHT_CELLS`), above the dip of the interpolant at a slope break
        self.lift_height_m = LIFT_HEIGHT_CELLS * float(grid.dx) if uses_table(surface.kernel) else 0.0

    # -- what is compiled --------------------------------------------------------------------------
    def slot_functions(self) -> dict:
        """The njit function every slot of the kernel calls in this model's runs (no-ops for absent effects).

        Read from the switches of the packed parameter row, which is what the slot dispatchers test.
        """
        row = self.base_row()
        chosen = {}
        for name in EFFECTS.names():
            effect = EFFECTS.spec(name).factory
            on = row[effect.SWITCH] != 0.0
            for slot in effect.SLOTS:
                chosen[slot] = effect.SLOTS[slot] if on else effect.NOOPS[slot]
        return {slot: chosen[slot] for slot in SLOT_NAMES}

    def kernel_effects(self) -> list[str]:
        """Effects whose switch is on in the packed parameter row (what the kernel actually computes)."""
        row = self.base_row()
        return [name for name in EFFECTS.names() if row[EFFECTS.spec(name).factory.SWITCH] != 0.0]

    def base_row(self) -> np.ndarray:
        """The member parameter row of the effects' validated parameters."""
        return self.pack_effects(self.effects)

    @staticmethod
    def pack_effects(effects: Mapping[str, object]) -> np.ndarray:
        """A member parameter row from built effects (absent effects keep their switches off)."""
        row = default_row()
        for effect in effects.values():
            effect.pack(row)
        return row

    # -- running -----------------------------------------------------------------------------------
    def run(self, starts: np.ndarray, params: np.ndarray | None = None, fparams: np.ndarray | None = None,
            *, record: bool = False, parallel: bool | None = None) -> MemberResults:
        """Run members from ``starts`` (rows ``x, y, u, w, M``).

        Parameters
        ----------
        starts : ndarray of shape (n, 5)
            Start position (m), horizontal velocity (m/s) and mass (kg) of every member.
        params : ndarray of shape (n, N_PARAMS), optional
            Member parameter rows (default: :meth:`base_row` for all).
        fparams : ndarray of shape (n, P), optional
            Terrain parameters per member (analytic terrains; default: the terrain's own).
        record : bool
            Record the paths of member 0 (every step of every point).
        parallel : bool, optional
            Run members on ``numba.get_num_threads()`` threads (default: from
            :data:`PARALLEL_MIN_MEMBERS` members on).
        """
        starts = np.array(starts, dtype=np.float64, order="C").reshape(-1, L.N_START)
        n = starts.shape[0]
        if n == 0:
            raise InputError("point-mass model: no member to run")
        prm2 = np.array(np.broadcast_to(self.base_row(), (n, L.N_PARAMS)) if params is None else params,
                        dtype=np.float64, order="C")
        fp2 = np.array(np.broadcast_to(self.fparams, (n, self.fparams.size)) if fparams is None else fparams,
                       dtype=np.float64, order="C")
        if prm2.shape != (n, L.N_PARAMS) or fp2.shape[0] != n or fp2.shape[1] > FP_SIZE:
            raise InputError(f"point-mass model: parameter arrays of shapes {prm2.shape}, {fp2.shape} do not "
                             f"match {n} members (at most {FP_SIZE} surface parameters)")
        fp2 = np.pad(fp2, ((0, 0), (0, FP_SIZE - fp2.shape[1])))
        num = self.numerics.array(record)
        num[L.N_LIFT_HEIGHT] = self.lift_height_m
        driver = run_parallel if (parallel if parallel is not None else n >= PARALLEL_MIN_MEMBERS) else run_serial
        rec_cap = self._record_capacity() if record else 1
        block = min(n, MEMBER_BLOCK)
        vis_cap = min(self._visit_capacity(), max(64, int(VISIT_BUFFER_BYTES // (16 * block))))
        out = np.zeros((n, L.N_OUT))
        rec = np.zeros((rec_cap, L.N_REC))
        vis_node = np.empty(block * vis_cap, dtype=np.int64)
        vis_v = np.empty(block * vis_cap)
        inputs = (np.int64(self.tcode), fp2, self.table, prm2, starts, num, self.geo, tolerances(num))
        node_parts, speed_parts, over = [], [], []
        for a in range(0, n, block):
            members = np.arange(a, min(a + block, n), dtype=np.int64)
            driver(members, inputs, (rec, vis_node, vis_v, out), vis_cap)
            counts = out[members, L.O_VISITS].astype(np.int64)
            fits = counts <= vis_cap
            over.extend(members[~fits].tolist())
            nodes, speeds = _gather_visits(vis_node, vis_v, vis_cap, np.where(fits, counts, 0))
            node_parts.append(nodes)
            speed_parts.append(speeds)
        if record and out[0, L.O_RECORDS] > rec_cap:
            need = int(out[0, L.O_RECORDS])
            if need > MAX_RECORDS:
                raise InputError(f"point-mass model: the recorded path needs {need} rows (> {MAX_RECORDS}); "
                                 "use a larger numerics.dt_s or fewer sub-points")
            rec = np.zeros((need, L.N_REC))
            self._rerun(run_serial, np.array([0], dtype=np.int64), inputs, rec, out)
        counts = out[:, L.O_VISITS].astype(np.int64)
        offsets = np.zeros(n + 1, dtype=np.int64)
        np.cumsum(counts, out=offsets[1:])
        nodes = np.empty(int(offsets[-1]), dtype=np.int64)
        speeds = np.empty(int(offsets[-1]))
        over = np.array(over, dtype=np.int64)
        fit = np.ones(n, dtype=bool)
        fit[over] = False
        # the members that fitted, in member order (blocks are consecutive): their visits as gathered
        at = np.repeat(fit, counts)
        nodes[at] = np.concatenate(node_parts)
        speeds[at] = np.concatenate(speed_parts)
        if over.size:
            cap2 = int(counts[over].max())
            vn2 = np.zeros(over.size * cap2, dtype=np.int64)
            vv2 = np.zeros(over.size * cap2)
            out2 = out.copy()
            rec2 = np.zeros((1, L.N_REC)) if not record else np.zeros((max(int(out[0, L.O_RECORDS]), 1), L.N_REC))
            driver(over, inputs, (rec2, vn2, vv2, out2), cap2)
            for k, m in enumerate(over):
                a = k * cap2
                nodes[offsets[m]:offsets[m + 1]] = vn2[a:a + counts[m]]
                speeds[offsets[m]:offsets[m + 1]] = vv2[a:a + counts[m]]
        records = rec[:int(out[0, L.O_RECORDS])].copy() if record else None
        return MemberResults(out=out, visit_offsets=offsets, visit_nodes=nodes, visit_speeds=speeds,
                             records=records, counters=None, n_nodes=self.n_nodes)

    @staticmethod
    def _rerun(driver, members, inputs, rec, out):
        vis_cap = max(int(out[members, L.O_VISITS].max()), 1)
        vn = np.zeros(members.size * vis_cap, dtype=np.int64)
        vv = np.zeros(members.size * vis_cap)
        driver(members, inputs, (rec, vn, vv, out), vis_cap)

    def _visit_capacity(self) -> int:
        nrows, ncols = int(self.geo[L.G_NROWS]), int(self.geo[L.G_NCOLS])
        points = 1
        if "spreading" in self.effects:
            points = min(int(self.effects["spreading"].params.max_points), 64)
        return int(min(self.n_nodes, 4 * (nrows + ncols) * points))

    def _record_capacity(self) -> int:
        steps = int(math.ceil(self.numerics.t_max_s / self.numerics.dt_s)) + 64
        points = 1
        if "spreading" in self.effects:
            points = int(self.effects["spreading"].params.max_points)
        return int(min(steps * points, 2_000_000))
