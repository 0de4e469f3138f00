"""Flow ensemble members of a hazard study: one depth-averaged flow per member, reduced to peak fields.

A member is the scene's flow (:mod:`runout.flow`) with its ``[ensemble.vary]`` values (friction
parameters such as ``effects.samosat.mu`` or ``effects.voellmy.xi_m_per_s2``, drawn by the hazard
sampler :func:`runout.hazard.study.sample_members` from the scene seed) and its release thickness scaled by
the drawn ``release.thickness_m`` over the nominal one. :class:`FlowJob` runs member ``i`` from these
tables alone, so the result depends only on the member index and the seed, whichever engine
(:mod:`runout.hazard.parallel`) runs it.

``samosat`` with ``parameter_set = "auto"`` is resolved once from the *nominal* release volume
(AvaFrame's samosATAuto classes), so a member with a thicker release keeps the nominal set.

Per-cell reduction (:func:`flow_hazard_fields`): reach probability (fraction of members whose peak
thickness exceeds the flow's ``numerics.peak_threshold_m`` in the cell), the largest peak thickness,
speed and pressure over the members (NaN where none reached) and their member percentiles (a member that
does not reach a cell counts as 0 there).
"""

from __future__ import annotations

import copy
import time
from dataclasses import dataclass

import numpy as np

from runout.errors import InputError

#: per-member node fields kept from a flow result (float32: an ensemble holds n x nodes of each)
MEMBER_FIELDS = {"thickness": "peak_thickness_m", "speed": "peak_speed_mps", "pressure": "peak_pressure_kpa"}


class FlowHazardSetup:
    """Terrain, nominal flow model, release and thalweg frame of a flow hazard scene.

    The attributes the hazard sampler and the comparison read (``scene``, ``pm``, ``release_thickness_m``,
    ``value``, ``terrain``, ``frame``, ``threshold_kpa``, ``density``, ``width_m``) mean what they mean for
    the point-mass setup (:class:`runout.hazard.evaluate.HazardSetup`).
    """

    def __init__(self, scene):
        from runout.analysis.frame import ThalwegFrame
        from runout.analysis.thalweg import Thalweg
        from runout.flow.effects import EFFECTS
        from runout.flow.scene import build

        terrain, model, depth = build(scene)
        volume = float(model.initial_state(depth).sum() * terrain.cell_size_m ** 2)
        if "samosat" in scene.effects and scene.effects["samosat"].parameter_set == "auto":
            from runout.flow.effects import samosat_set_for_volume

            scene = scene.with_values({"effects.samosat.parameter_set": samosat_set_for_volume(volume)})
            model.effects = EFFECTS.build(scene.effects)
        self.scene = self.pm = scene
        self.terrain, self.model, self.depth = terrain, model, depth
        self.release_volume_m3 = volume
        self.effects = model.effect_summary(volume)
        positive = depth[depth > 0]
        thickness = scene.release.get("thickness_m")
        self.release_thickness_m = float(thickness) if thickness else float(positive.mean())
        hz = scene.hazard
        self.threshold_kpa = float(hz.threshold_kpa)
        self.density = float(model.rho)
        self.width_m = None
        self.thalweg = None
        if hz.thalweg is not None:
            self.thalweg = Thalweg.from_file(hz.thalweg)
        elif hz.thalweg_points_m is not None:
            self.thalweg = Thalweg.from_points(hz.thalweg_points_m)
        self.frame = ThalwegFrame(terrain, self.thalweg, hz.domain_width_m) if self.thalweg else None

    def value(self, dotted: str):
        """The scene's value of a dotted key; a samosAT value the scene leaves to its parameter set is the
        set's."""
        node = self.scene.values
        for part in dotted.split("."):
            if node is None or part not in node:
                return None
            node = node[part]
        if node is None and dotted.startswith("effects.samosat."):
            return self.effects["samosat"].get(dotted.rsplit(".", 1)[-1])
        return node

    def job(self, overrides: list[dict], mass_factors) -> FlowJob:
        """The picklable member job of these members."""
        factors = None if mass_factors is None else tuple(float(f) for f in mass_factors)
        return FlowJob(copy.deepcopy(dict(self.scene.raw)), self.scene.source, str(self.scene.base_dir),
                       tuple(dict(o) for o in overrides), factors)


@dataclass(frozen=True)
class FlowJob:
    """Member ``i`` of a flow ensemble: the scene with ``overrides[i]``, release scaled by ``factors[i]``.

    The scene travels as what the user wrote (``raw``, ``source``, ``base_dir``: plain data that pickles)
    and is validated again where the job runs. Calling it returns the member's peak fields (float32 node
    arrays keyed as :data:`MEMBER_FIELDS`) and its figures (``end_reason``, ``end_time_s``, ``steps``,
    ``mass_balance_relative_error``, ``wall_s``). Scene, terrain and nominal model are built once per
    process (cached on the job).
    """

    raw: dict
    source: str
    base_dir: str
    overrides: tuple
    factors: tuple | None

    def _base(self):
        cache = self.__dict__.get("_cache")
        if cache is None:
            from pathlib import Path

            from runout.flow.scene import build
            from runout.scene.load import validate

            scene = validate(self.raw, source=self.source, base_dir=Path(self.base_dir))
            cache = (scene, *build(scene))
            object.__setattr__(self, "_cache", cache)
        return cache

    def __getstate__(self):
        return {k: v for k, v in self.__dict__.items() if k != "_cache"}

    def __setstate__(self, state):
        self.__dict__.update(state)

    def __call__(self, index: int) -> dict:
        from runout.flow.effects import EFFECTS

        scene, _, model, depth = self._base()
        member = copy.copy(model)
        if self.overrides[index]:
            member.effects = EFFECTS.build(scene.with_values(self.overrides[index]).effects)
        if self.factors is not None:
            depth = depth * self.factors[index]
        t = time.perf_counter()
        result = member.run(depth)
        out = {k: np.asarray(getattr(result, name), dtype=np.float32) for k, name in MEMBER_FIELDS.items()}
        s = result.summary
        out["figures"] = {"end_reason": str(s.get("end_reason")), "end_time_s": float(s.get("end_time_s", np.nan)),
                          "steps": int(s.get("steps", 0)),
                          "mass_balance_relative_error": float(s.get("mass_balance_relative_error", np.nan)),
                          "wall_s": time.perf_counter() - t}
        return out


def label(q: float) -> str:
    """Percentile suffix of a field name (``50`` -> ``p50``, ``97.5`` -> ``p97_5``)."""
    return "p" + f"{q:g}".replace(".", "_")


def flow_hazard_fields(members: list[dict], percentiles) -> dict:
    """Reach probability, max and member percentiles of peak thickness, speed and pressure per node.

    Field names: ``reach_probability``, ``max_thickness``, ``max_speed``, ``max_pressure`` and
    ``max_thickness_p{q}``, ``max_speed_p{q}``, ``max_pressure_p{q}`` (m, m/s, kPa).
    """
    if not members:
        raise InputError("ensemble.members: no member to reduce")
    qs = sorted({float(q) for q in percentiles})
    reach = np.stack([m["thickness"] > 0 for m in members])
    fields = {"reach_probability": reach.mean(axis=0)}
    never = ~reach.any(axis=0)
    for key in MEMBER_FIELDS:
        stack = np.stack([np.nan_to_num(m[key].astype(float), nan=0.0) for m in members])
        top = stack.max(axis=0)
        top[never] = np.nan
        fields[f"max_{key}"] = top
        for q, field in zip(qs, np.percentile(stack, qs, axis=0)):
            fields[f"max_{key}_{label(q)}"] = field
    return fields
