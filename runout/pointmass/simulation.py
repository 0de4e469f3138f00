"""One run of the point-mass model from a scene: terrain, start, kernel, and the figures of the result."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from runout.pointmass import layout as L
from runout.pointmass.effects import EFFECTS
from runout.pointmass.inputs import Start, build_start
from runout.pointmass.model import MemberResults, Numerics, PointMassModel
from runout.pointmass.spreading import envelope_from_paths
from runout.scene.terrain import build_terrain


def model_from_scene(scene, terrain=None) -> tuple[object, PointMassModel]:
    """The terrain of ``scene`` (built unless given) and the model of its effects and numerics."""
    if terrain is None:
        terrain = build_terrain(scene.terrain)
    effects = EFFECTS.build(scene.effects)
    return terrain, PointMassModel(terrain, effects, Numerics.from_section(scene.numerics))


@dataclass
class PathRun:
    """A single run (main point and its sub-points) with its recorded paths.

    Attributes
    ----------
    scene : Scene or None
    terrain : dem_terrains.Terrain
    model : PointMassModel
    start : Start
    results : MemberResults
        One member, recorded.
    flow_density_kg_per_m3 : float
        Density of the pressure product.
    """

    scene: object
    terrain: object
    model: PointMassModel
    start: Start
    results: MemberResults
    flow_density_kg_per_m3: float = 200.0

    @property
    def out(self) -> np.ndarray:
        return self.results.out[0]

    @property
    def records(self) -> np.ndarray:
        return self.results.records

    def end_reason(self) -> str:
        return L.REASON_NAMES[int(self.out[L.O_REASON])]

    def point_ids(self) -> np.ndarray:
        return np.unique(self.records[:, L.R_ID]).astype(int)

    def point_records(self, pid: int) -> np.ndarray:
        """Records of point ``pid`` in time order."""
        return self.records[self.records[:, L.R_ID] == pid]

    def node_max_speed(self) -> np.ndarray:
        """Largest speed of any point at every node (m/s); NaN where no point passed."""
        nodes, speeds = self.results.visits(0)
        out = np.full(self.results.n_nodes, np.nan)
        out[nodes] = speeds
        return out

    def envelope(self) -> np.ndarray:
        """Envelope bins (rows: left max, right min offset, m) of the sub-points around the main path."""
        main = self.point_records(0)
        mp = main[:, [L.R_X, L.R_Y, L.R_SH]]
        bin_m = float(self.model.effects["spreading"].params.interval_m) if "spreading" in self.model.effects \
            else 1.0
        points = []
        for pid in self.point_ids():
            if pid == 0:
                continue
            r = self.point_records(pid)
            points.append((r[:, L.R_X], r[:, L.R_Y], self._cursor0(mp, r[0])))
        return envelope_from_paths(mp, points, bin_m)

    @staticmethod
    def _cursor0(mp: np.ndarray, first) -> int:
        d2 = (mp[:, 0] - first[L.R_X]) ** 2 + (mp[:, 1] - first[L.R_Y]) ** 2
        return int(max(np.argmin(d2) - 1, 0))

    def summary(self) -> dict:
        """The figures of ``summary.json`` (the framework adds the scene echo and provenance)."""
        o = self.out
        sh = float(o[L.O_SH])
        drop = float(o[L.O_Z0] - o[L.O_Z])
        vmax_node = self.node_max_speed()
        reached = np.isfinite(vmax_node)
        rho = self.flow_density_kg_per_m3
        summary = {
            "runout_length_m": sh,
            "travel_angle_deg": math.degrees(math.atan2(drop, sh)) if sh > 0.0 else None,
            "max_speed_mps": float(o[L.O_VMAX]),
            "stop_time_s": float(o[L.O_T]),
            "final_mass_kg": float(o[L.O_MASS_TOTAL]),
            "main_point_final_mass_kg": float(o[L.O_MASS]),
            "final_position_m": [float(o[L.O_X]), float(o[L.O_Y]), float(o[L.O_Z])],
            "end_reason": self.end_reason(),
            "start_position_m": [float(o[L.O_X0]), float(o[L.O_Y0]), float(o[L.O_Z0])],
            "start_mass_kg": float(self.start.mass_kg),
            "slid_path_length_m": float(o[L.O_S]),
            "drop_height_m": drop,
            "max_speed_any_point_mps": float(o[L.O_VMAX_ALL]),
            "max_pressure_kpa": float(rho * np.nanmax(vmax_node) ** 2 / 1000.0) if reached.any() else 0.0,
            "footprint_area_m2": float(reached.sum() * self.terrain.cell_size_m ** 2),
            "flow_density_kg_per_m3": rho,
            "points": int(o[L.O_POINTS]),
            "member_steps": int(o[L.O_STEPS]),
            "rejected_steps": int(o[L.O_REJECTED]),
            "lift_off_steps": int(o[L.O_LIFT_STEPS]),
            "kernel_effects": self.model.kernel_effects(),
            "kernel_slots": {k: f.__name__ for k, f in self.model.slot_functions().items()},
            "integrator": self.model.numerics.integrator,
        }
        if "spreading" in self.model.effects:
            summary["spread_width_m"] = float(o[L.O_WIDTH])
            summary["sub_points_dropped"] = int(o[L.O_DROPPED])
        if self.start.release is not None:
            info = self.start.release
            summary.update({
                "release_area_m2": info.area_m2,
                "release_volume_m3": info.volume_m3,
                "release_mass_kg": info.mass_kg,
                "release_centroid_m": [info.centroid_x_m, info.centroid_y_m],
            })
        return summary


def run_path(scene, terrain=None) -> PathRun:
    """Run the main path of ``scene`` (with its sub-points), recording every step."""
    terrain, model = model_from_scene(scene, terrain)
    start = build_start(terrain, scene.values.get("release"), scene.values.get("start"), scene.source)
    results = model.run(start.row()[None, :], record=True, parallel=False)
    return PathRun(scene=scene, terrain=terrain, model=model, start=start, results=results,
                   flow_density_kg_per_m3=scene.output.flow_density_kg_per_m3)
