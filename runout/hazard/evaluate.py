"""Run variants of a point-mass scene on one terrain and measure each member along the thalweg.

:class:`HazardSetup` holds what every evaluation shares: the point-mass base scene of a hazard scene,
its terrain (read once), the release nodes, the thalweg frame, the lateral footprint width, the flow
density and the pressure threshold. :meth:`HazardSetup.evaluate` runs a list of dotted-key overrides as
members of one kernel call (:func:`runout.pointmass.ensemble.run_members`), widens their paths into
bands (:mod:`runout.hazard.footprint`), gives the release nodes the speed of the snow leaving them
(:mod:`runout.hazard.releases`) and returns per-member figures: runout along the thalweg with ana3AIMEC's
definitions (the nodes above the threshold give both the start and the runout station), max speed, stop
time and end reason. A release of several separate regions starts one point per region; a member is the
union of its regions' points.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from runout.errors import InputError
from runout.hazard.releases import G, release_regions
from runout.pointmass import layout as L


@dataclass
class Evaluation:
    """Members of one evaluation.

    Attributes
    ----------
    results : MemberResults
        The kernel's results with the visits widened into bands (and the release added).
    figures : dict of ndarray
        Per member: ``runout_angle_deg``, ``s_start_m``, ``s_runout_m``, ``delta_s_xy_m``, ``delta_z_m``
        (NaN without a thalweg or when no band node exceeds the threshold), ``max_speed_mps``,
        ``travel_angle_deg`` (of the main point: drop over horizontal path), ``runout_length_m``,
        ``stop_time_s``, ``final_x_m``, ``final_y_m``; ``end_reason`` (list of str).
    """

    results: object
    figures: dict


class HazardSetup:
    """The shared inputs of every evaluation of a hazard scene.

    Parameters
    ----------
    scene : Scene
        A validated ``hazard`` scene.
    """

    def __init__(self, scene):
        from runout.analysis.frame import ThalwegFrame
        from runout.analysis.thalweg import Thalweg
        from runout.pointmass.inputs import build_start
        from runout.pointmass.simulation import model_from_scene

        self.scene = scene
        self.pm = pointmass_base(scene)
        self.terrain, self.model = model_from_scene(self.pm)
        self.start = build_start(self.terrain, self.pm.values.get("release"), self.pm.values.get("start"),
                                 scene.source)
        grid = self.terrain.grid
        if "snow__release_depth" in grid.at_node:
            depth = np.nan_to_num(np.asarray(grid.at_node["snow__release_depth"], dtype=float))
            self.release_nodes = np.flatnonzero(depth > 0).astype(np.int64)
            self.release_thickness_m = float(depth[self.release_nodes].mean()) if self.release_nodes.size else None
        else:
            self.release_nodes = np.zeros(0, dtype=np.int64)
            self.release_thickness_m = None
        self.regions = release_regions(self.terrain, grid.at_node["snow__release_depth"]) \
            if self.release_nodes.size else []
        st = self.pm.values.get("start")
        own_start = st is not None and (st.x_m is not None or st.y_m is not None)
        #: one point per release region (not when [start] places the point)
        self.region_starts = self._region_starts(scene.source) if len(self.regions) > 1 and not own_start else None
        hz = scene.hazard
        self.threshold_kpa = float(hz.threshold_kpa)
        self.density = float(scene.output.flow_density_kg_per_m3)
        if hz.footprint_width_m is not None:
            self.width_m = float(hz.footprint_width_m)
        else:
            self.width_m = self._release_width()
        self.thalweg = None
        if hz.thalweg is not None:
            self.thalweg = Thalweg.from_file(hz.thalweg)
        elif hz.thalweg_points_m is not None:
            self.thalweg = Thalweg.from_points(hz.thalweg_points_m)
        self.frame = ThalwegFrame(self.terrain, self.thalweg, hz.domain_width_m) if self.thalweg else None
        self.evaluations = 0
        self.members_run = 0

    # -- helpers ------------------------------------------------------------------------------------
    def _region_starts(self, source) -> np.ndarray:
        """Start rows (x, y, u, w, mass fraction) of the regions' points."""
        from runout.pointmass.inputs import check_on_terrain

        rows = np.zeros((len(self.regions), 5))
        for r, reg in enumerate(self.regions):
            check_on_terrain(self.terrain, reg.x_m, reg.y_m, f"{source}: key 'release' (region {r + 1})")
            rows[r] = (reg.x_m, reg.y_m, 0.0, 0.0, reg.mass_fraction)
        return rows

    def nominal_scene(self):
        """The point-mass scene of the recorded nominal path: the largest region's point when the release
        has several regions (each runs its own point), else the base scene."""
        if self.region_starts is None:
            return self.pm
        x, y, _, _, frac = self.region_starts[0]
        return self.pm.with_values({"start.x_m": float(x), "start.y_m": float(y),
                                    "start.mass_kg": float(self.start.mass_kg * frac)})

    def _release_width(self) -> float:
        """Default band width: the release width across the fall line (:func:`release_width_m`); with
        several regions the volume-weighted mean of their own widths (each point runs from one region)."""
        from runout.hazard.footprint import release_width_m

        if not self.release_nodes.size:
            return 0.0
        if self.region_starts is None:
            return release_width_m(self.terrain)
        depth = np.nan_to_num(np.asarray(self.terrain.grid.at_node["snow__release_depth"], dtype=float))
        width = 0.0
        for reg in self.regions:
            own = np.zeros_like(depth)
            own[reg.nodes] = depth[reg.nodes]
            width += reg.mass_fraction * release_width_m(self.terrain, own)
        return float(width)

    @property
    def points_per_member(self) -> int:
        """Point masses run per member: one per release region."""
        return 1 if self.region_starts is None else len(self.region_starts)

    def pressure(self, speed) -> np.ndarray:
        """Dynamic pressure rho V^2 in kPa."""
        return self.density * np.asarray(speed, dtype=float) ** 2 / 1000.0

    def value(self, dotted: str):
        """The base scene's validated value of a dotted key (None if unset)."""
        node = self.pm.values
        for key in dotted.split("."):
            if node is None or key not in node:
                return None
            node = node[key]
        return node

    def drag_key(self) -> str | None:
        """Dotted key of the turbulent drag coefficient the scene uses (its reading), or None."""
        if "turbulent_drag" not in self.pm.effects:
            return None
        td = self.pm.effects["turbulent_drag"]
        for key in ("xi_m_per_s2", "C_kg_per_m", "c_per_unit_mass_per_m"):
            if td[key] is not None:
                return f"effects.turbulent_drag.{key}"
        return None

    def set_base(self, overrides: dict) -> None:
        """Make the base scene the variant ``overrides`` (e.g. the calibrated values)."""
        if overrides:
            self.pm = self.pm.with_values(overrides)

    # -- running ------------------------------------------------------------------------------------
    def members(self, overrides: list[dict], mass_factors=None):
        """Packed members of the overrides (validated variants of the base scene)."""
        from runout.pointmass.effects import EFFECTS
        from runout.pointmass.ensemble import Members, build_members
        from runout.pointmass.model import PointMassModel

        scenes = []
        for m, over in enumerate(overrides):
            try:
                scenes.append(self.pm.with_values(over) if over else self.pm)
            except InputError as exc:
                raise InputError(f"{self.scene.source}: member {m} "
                                 f"({', '.join(f'{k}={v!r}' for k, v in over.items())}): {exc}") from None
        if all(k.startswith("effects.") for over in overrides for k in over):
            base_effects = tuple(self.pm.effects)
            params = np.empty((len(scenes), L.N_PARAMS))
            for m, s in enumerate(scenes):
                if tuple(s.effects) != base_effects:
                    raise InputError(f"{self.scene.source}: member {m} has effects {list(s.effects)}, the scene "
                                     f"{list(base_effects)}; vary the parameters of listed effects only")
                params[m] = PointMassModel.pack_effects(EFFECTS.build(s.effects))
            n = len(scenes)
            members = Members(scene=self.pm, terrain=self.terrain, model=self.model,
                              starts=np.tile(self.start.row(), (n, 1)), params=params,
                              fparams=np.tile(self.model.fparams, (n, 1)))
        else:
            members = build_members(self.pm, scenes, what=self.scene.source, terrain=self.terrain)
        if mass_factors is not None:
            members.starts[:, L.S_M] *= np.asarray(mass_factors, dtype=float)
        if self.region_starts is not None:
            members = self._per_region(members)
        return members

    def _per_region(self, members):
        """Every member repeated once per release region (member m, region r at m R + r)."""
        from runout.pointmass.ensemble import Members

        r = len(self.region_starts)
        starts = np.repeat(members.starts, r, axis=0)
        rows = np.tile(self.region_starts, (members.size, 1))
        starts[:, [L.S_X, L.S_Y, L.S_U, L.S_W]] = rows[:, :4]
        starts[:, L.S_M] *= rows[:, 4]
        return Members(scene=members.scene, terrain=members.terrain, model=members.model, starts=starts,
                       params=np.repeat(members.params, r, axis=0), fparams=np.repeat(members.fparams, r, axis=0))

    def evaluate(self, overrides: list[dict], mass_factors=None) -> Evaluation:
        """Run the overrides as members of one kernel call; widen; measure each member."""
        from runout.hazard.footprint import widen
        from runout.pointmass.ensemble import run_members

        members = self.members(overrides, mass_factors)
        raw = run_members(members)
        raw, bound = self.bounded_speeds(raw, overrides, members)
        if self.region_starts is not None:
            raw = merge_regions(raw, len(self.region_starts))
            bound = bound.reshape(-1, len(self.region_starts)).max(axis=1)
        wide = widen(raw, self.terrain, self.width_m, self.release_nodes)
        wide = self.with_release_speeds(wide, overrides)
        self.evaluations += 1
        self.members_run += members.size
        figures = self.member_figures(wide)
        figures["max_speed_bound_mps"] = bound
        kmax = self.kernel_max_speed
        figures["kernel_max_speed_mps"] = kmax.reshape(-1, self.points_per_member).max(axis=1)
        return Evaluation(results=wide, figures=figures)

    def bounded_speeds(self, raw, overrides, members):
        """Visit speeds capped by what the physics of the point allows; the per-member bound.

        Two bounds of a point with Coulomb friction (mu >= 0) and turbulent drag g V²/(ξ h) (or c V²):
        energy, V² <= 2 g (z0 - z) at a path node of elevation z below the start z0 (friction and drag
        only dissipate); and the terminal speed on a vertical face without friction, V <= sqrt(ξ h)
        (sqrt(g / c)): above it dV/dt = g sin θ - ... - g V²/(ξ h) < 0. Speeds above either come from
        ``lift_off = "continue"`` holding a point on the surface across a convex break steeper than
        ~60° with its horizontal velocity (the surface speed then grows with the slope: avaGar, 47 →
        71 m/s over a 7 m drop, where energy allows 48.4 m/s); they are capped here (docs/hazard.md).
        """
        n = raw.size
        per = self.points_per_member
        bound = np.full(n, np.inf)
        key = self.drag_key()
        if key is not None and not key.endswith("C_kg_per_m"):
            base = self.value(key)
            h0 = self.value("effects.turbulent_drag.flow_height_m")
            for m in range(n):
                over = overrides[m // per]
                k = float(over.get(key, base))
                if key.endswith("xi_m_per_s2"):
                    h = over.get("effects.turbulent_drag.flow_height_m", h0)
                    bound[m] = math.sqrt(k * float(h)) if h is not None else np.inf
                elif k > 0:
                    bound[m] = math.sqrt(G / k)
        nodes = np.asarray(raw.visit_nodes)
        member = np.repeat(np.arange(n), np.diff(np.asarray(raw.visit_offsets)))
        z = np.asarray(self.terrain.grid.at_node["topographic__elevation"], dtype=float)[nodes]
        drop = np.maximum(raw.out[member, L.O_Z0] - z, 0.0)
        cap = np.minimum(np.sqrt(2.0 * G * drop), bound[member])
        speeds = np.minimum(np.asarray(raw.visit_speeds, dtype=float), np.nan_to_num(cap, nan=np.inf))
        out = raw.out.copy()
        self.kernel_max_speed = out[:, L.O_VMAX_ALL].copy()
        vmax = np.zeros(n)
        if speeds.size:
            np.maximum.at(vmax, member, speeds)
        out[:, L.O_VMAX] = np.minimum(out[:, L.O_VMAX], vmax)
        out[:, L.O_VMAX_ALL] = np.minimum(out[:, L.O_VMAX_ALL], vmax)
        return replace(raw, visit_speeds=speeds, out=out), bound

    def with_release_speeds(self, results, overrides):
        """The release nodes of every member get the speed of the snow leaving them (:mod:`releases`),
        with the member's mu, capped by its max speed; the larger of that and a band's speed."""
        if not self.regions:
            return results
        base_mu = self.value("effects.friction.mu") or 0.0
        mu = np.array([float(o.get("effects.friction.mu", base_mu)) for o in overrides])
        lookup = np.full(results.n_nodes, -1, dtype=np.int64)
        nodes = np.concatenate([r.nodes for r in self.regions])
        dist = np.concatenate([r.distance_m for r in self.regions])
        tan = np.concatenate([np.full(r.nodes.size, r.tan_slope) for r in self.regions])
        lookup[nodes] = np.arange(nodes.size)
        visit = np.asarray(results.visit_nodes)
        idx = lookup[visit]
        rel = idx >= 0
        member = np.repeat(np.arange(results.size), np.diff(np.asarray(results.visit_offsets)))[rel]
        k = idx[rel]
        v = np.sqrt(np.maximum(2.0 * G * dist[k] * (tan[k] - mu[member]), 0.0))
        v = np.minimum(v, results.out[member, L.O_VMAX_ALL])
        speeds = np.array(results.visit_speeds, dtype=float)
        speeds[rel] = np.maximum(speeds[rel], v)
        return replace(results, visit_speeds=speeds)

    def member_figures(self, results) -> dict:
        """Per-member figures of widened results (see :class:`Evaluation`).

        The runout of all members at once: the same definitions as :meth:`ThalwegFrame.runout` (tested
        equal) and ana3AIMEC's: the start station is the smallest of the nodes above the threshold (the
        release nodes exceed it where the snow leaving them does).
        """
        out = results.out
        n = results.size
        fig = {k: np.full(n, np.nan) for k in ("runout_angle_deg", "s_start_m", "s_runout_m", "delta_s_xy_m",
                                               "delta_z_m")}
        if self.frame is not None and results.visit_nodes.size:
            fr = self.frame
            nodes = results.visit_nodes
            offsets = np.asarray(results.visit_offsets)
            hit = (self.pressure(results.visit_speeds) > self.threshold_kpa) & fr.in_band[nodes]
            s = fr.s[nodes]
            counts = np.diff(offsets)
            starts = np.minimum(offsets[:-1], nodes.size - 1)
            s_max = np.maximum.reduceat(np.where(hit, s, -np.inf), starts)
            s_min = np.minimum.reduceat(np.where(hit, s, np.inf), starts)
            s_max[counts == 0] = -np.inf
            s_min[counts == 0] = np.inf
            ok = np.isfinite(s_max)
            if ok.any():
                ends = fr.thalweg.point_at(np.concatenate([s_min[ok], s_max[ok]]))
                z = fr.elevation_at(ends[:, 0], ends[:, 1])
                k = int(ok.sum())
                dz, ds = z[:k] - z[k:], s_max[ok] - s_min[ok]
                fig["s_start_m"][ok] = s_min[ok]
                fig["s_runout_m"][ok] = s_max[ok]
                fig["delta_s_xy_m"][ok] = ds
                fig["delta_z_m"][ok] = dz
                fig["runout_angle_deg"][ok] = np.degrees(np.arctan2(dz, ds))
        sh = out[:, L.O_SH]
        drop = out[:, L.O_Z0] - out[:, L.O_Z]
        with np.errstate(invalid="ignore", divide="ignore"):
            fig["travel_angle_deg"] = np.where(sh > 0, np.degrees(np.arctan2(drop, sh)), np.nan)
        fig["runout_length_m"] = sh.copy()
        fig["max_speed_mps"] = out[:, L.O_VMAX].copy()
        fig["stop_time_s"] = out[:, L.O_T].copy()
        fig["final_x_m"] = out[:, L.O_X].copy()
        fig["final_y_m"] = out[:, L.O_Y].copy()
        fig["end_reason"] = results.reasons()
        return fig


def merge_regions(raw, regions: int):
    """Members of ``regions`` points each (member m, region r at m R + r) merged into one member each.

    A member's visits are the union of its points' (the largest speed where they overlap); its ``out``
    row is that of its largest region (the first) with the largest speed of all its points.
    """
    n = raw.size // regions
    counts = np.diff(np.asarray(raw.visit_offsets))
    member = np.repeat(np.arange(raw.size) // regions, counts)
    key = member.astype(np.int64) * raw.n_nodes + np.asarray(raw.visit_nodes, dtype=np.int64)
    order = np.argsort(key, kind="stable")
    uniq, first = np.unique(key[order], return_index=True)
    speeds = np.maximum.reduceat(np.asarray(raw.visit_speeds, dtype=float)[order], first) if uniq.size \
        else np.zeros(0)
    offsets = np.searchsorted(uniq // raw.n_nodes, np.arange(n + 1)).astype(np.int64)
    out = raw.out[::regions].copy()
    out[:, L.O_VMAX_ALL] = raw.out[:, L.O_VMAX_ALL].reshape(n, regions).max(axis=1)
    return replace(raw, out=out, visit_offsets=offsets, visit_nodes=(uniq % raw.n_nodes).astype(np.int64),
                   visit_speeds=speeds, counters=None)


def pointmass_base(scene):
    """The point-mass scene of a hazard scene: its own tables without the hazard ones."""
    from runout.hazard.tables import HAZARD_TABLES
    from runout.scene.load import validate

    raw = {k: v for k, v in scene.raw.items() if k not in HAZARD_TABLES and k not in ("model", "output")}
    raw["model"] = "pointmass"
    raw["output"] = {"flow_density_kg_per_m3": scene.output.flow_density_kg_per_m3, "figures": False}
    return validate(raw, source=scene.source, base_dir=scene.base_dir)
