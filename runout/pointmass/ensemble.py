"""Ensembles: many members of one scene family in one parallel kernel, and their hazard maps.

Members differ in effect parameters, start (position, mass, speed) and, for analytic terrains, terrain
parameters (slope, curvature...) that keep the grid. :func:`build_members` packs validated variant
scenes into the kernel arrays; :func:`run_members` runs them in one call of the threaded driver or in chunks
(serially, or on Dask distributed workers); members are independent, so every way gives identical
results. :func:`hazard_maps` reduces the visits to the reach probability and max-speed percentiles per
node.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

from runout.errors import InputError
from runout.pointmass import layout as L
from runout.pointmass.effects import EFFECTS
from runout.pointmass.inputs import build_start
from runout.pointmass.model import MemberResults, PointMassModel
from runout.pointmass.simulation import model_from_scene
from runout.scene.load import validate
from runout.scene.terrain import build_terrain


@dataclass
class Members:
    """Packed members of an ensemble.

    Attributes
    ----------
    scene : Scene
        The base scene (terrain grid, effects and numerics of the kernel).
    terrain : dem_terrains.Terrain
        The base terrain (its grid carries the rasters).
    model : PointMassModel
        The model of the base scene.
    starts : ndarray of shape (n, 5)
    params : ndarray of shape (n, N_PARAMS)
    fparams : ndarray of shape (n, P)
        Terrain parameters per member.
    """

    scene: object
    terrain: object
    model: PointMassModel
    starts: np.ndarray
    params: np.ndarray
    fparams: np.ndarray

    @property
    def size(self) -> int:
        return int(self.starts.shape[0])


def _key(section) -> str:
    return json.dumps(section.to_dict() if section is not None else None, sort_keys=True)


def build_members(base, variants, *, what: str = "ensemble", terrain=None) -> Members:
    """Pack validated variant scenes of ``base`` into member arrays.

    All variants must use the base scene's effects, numerics and terrain kind with the same grid
    (shape, origin, spacing); otherwise one kernel cannot run them. With ``terrain`` given, every
    member runs on it (the scenes' [terrain] is not used and must not vary).
    """
    given = terrain is not None
    terrain, model = model_from_scene(base, terrain)
    base_effects = tuple(base.effects)
    base_numerics = _key(base.numerics)
    base_grid = (terrain.shape, tuple(float(v) for v in terrain.grid.xy_of_lower_left), terrain.cell_size_m)
    terrains = {_key(base.terrain): terrain}
    starts_cache: dict[str, np.ndarray] = {}
    rows_cache: dict[str, np.ndarray] = {}
    n = len(variants)
    starts = np.empty((n, L.N_START))
    params = np.empty((n, L.N_PARAMS))
    fparams = np.empty((n, model.fparams.size))
    for m, scene in enumerate(variants):
        if tuple(scene.effects) != base_effects:
            raise InputError(f"{what}: member {m} has effects {list(scene.effects)}, the base scene "
                             f"{list(base_effects)}; one kernel runs one set of effects")
        if _key(scene.numerics) != base_numerics:
            raise InputError(f"{what}: member {m} changes [numerics]; one kernel runs one set of numerics")
        tkey = _key(scene.terrain)
        t = terrains.get(tkey)
        if t is None and given:
            raise InputError(f"{what}: member {m} changes [terrain], but the terrain was given")
        if t is None:
            if scene.terrain.kind == "dem" or base.terrain.kind == "dem":
                raise InputError(f"{what}: member {m} changes a DEM terrain; only analytic terrain parameters "
                                 "can vary")
            t = build_terrain(scene.terrain)
            grid = (t.shape, tuple(float(v) for v in t.grid.xy_of_lower_left), t.cell_size_m)
            if grid != base_grid or t.surface.kernel is not terrain.surface.kernel:
                raise InputError(f"{what}: member {m} changes the terrain's kind or grid (shape, origin, "
                                 "spacing); vary only parameters that keep the grid (slope, curvature...)")
            terrains[tkey] = t
        fparams[m] = t.surface.fparams
        skey = tkey + _key(scene.values.get("release")) + _key(scene.values.get("start"))
        row = starts_cache.get(skey)
        if row is None:
            row = build_start(t, scene.values.get("release"), scene.values.get("start"), scene.source).row()
            starts_cache[skey] = row
        starts[m] = row
        ekey = _key(scene.effects)
        prow = rows_cache.get(ekey)
        if prow is None:
            prow = PointMassModel.pack_effects(EFFECTS.build(scene.effects))
            rows_cache[ekey] = prow
        params[m] = prow
    return Members(scene=base, terrain=terrain, model=model, starts=starts, params=params, fparams=fparams)


def run_chunk(scene_data: dict, source: str, starts: np.ndarray, params: np.ndarray,
              fparams: np.ndarray) -> tuple:
    """Run a chunk of members serially (a Dask task; also the in-process chunked path).

    The model is rebuilt from the validated scene data (cached per process), so a worker needs no
    object from the client. Returns the raw arrays of :class:`MemberResults`.
    """
    model = _worker_model(json.dumps(scene_data, sort_keys=True), source)
    res = model.run(starts, params, fparams, parallel=False)
    return res.out, res.visit_offsets, res.visit_nodes, res.visit_speeds


_MODELS: dict[tuple[str, str], PointMassModel] = {}


def _worker_model(scene_json: str, source: str) -> PointMassModel:
    key = (scene_json, source)
    model = _MODELS.get(key)
    if model is None:
        scene = validate(json.loads(scene_json), source=source)
        model = model_from_scene(scene)[1]
        if len(_MODELS) > 8:
            _MODELS.clear()
        _MODELS[key] = model
    return model


def merge_chunks(parts: list[tuple], n_nodes: int) -> MemberResults:
    """Concatenate chunk results in member order."""
    outs = [p[0] for p in parts]
    nodes = [p[2] for p in parts]
    speeds = [p[3] for p in parts]
    counts = np.concatenate([np.diff(p[1]) for p in parts])
    offsets = np.zeros(counts.size + 1, dtype=np.int64)
    np.cumsum(counts, out=offsets[1:])
    return MemberResults(out=np.vstack(outs), visit_offsets=offsets, visit_nodes=np.concatenate(nodes),
                         visit_speeds=np.concatenate(speeds), records=None, counters=None, n_nodes=n_nodes)


def run_members(members: Members, *, chunk_members: int | None = None, client=None,
                parallel: bool | None = None) -> MemberResults:
    """Run the members: one parallel kernel, or chunks (serial in process, or on a Dask ``client``).

    Parameters
    ----------
    members : Members
    chunk_members : int, optional
        Members per chunk (default: all in one kernel, unless a client is given).
    client : distributed.Client, optional
        Run chunks as Dask tasks.
    parallel : bool, optional
        For the one-call run: members on ``numba.get_num_threads()`` threads (default: from
        :data:`runout.pointmass.model.PARALLEL_MIN_MEMBERS` members on).
    """
    n = members.size
    if client is None and chunk_members is None:
        return members.model.run(members.starts, members.params, members.fparams, parallel=parallel)
    size = max(1, int(chunk_members or 1000))
    bounds = [(a, min(a + size, n)) for a in range(0, n, size)]
    data, source = members.scene.to_dict(), members.scene.source
    if client is None:
        parts = [run_chunk(data, source, members.starts[a:b], members.params[a:b], members.fparams[a:b])
                 for a, b in bounds]
    else:
        futures = [client.submit(run_chunk, data, source, members.starts[a:b], members.params[a:b],
                                 members.fparams[a:b], pure=False) for a, b in bounds]
        parts = client.gather(futures)
    return merge_chunks(parts, members.model.n_nodes)


def hazard_maps(results: MemberResults, percentiles=(50.0, 90.0, 99.0)) -> dict:
    """Reach probability and max-speed percentiles per node over all members.

    A member that does not reach a node counts as speed 0 there, so the q-th percentile is the speed
    exceeded by (100 - q) % of the members (numpy's linear interpolation between order statistics).

    Returns
    -------
    dict
        ``"reach_probability"``: node array in [0, 1]; ``"max_speed_p{q}"``: node arrays (m/s, NaN where
        no member reached); ``"members"``: the number of members.
    """
    n_members = results.size
    n_nodes = results.n_nodes
    nodes = results.visit_nodes
    speeds = results.visit_speeds
    counts = np.bincount(nodes, minlength=n_nodes) if nodes.size else np.zeros(n_nodes, dtype=np.int64)
    maps = {"reach_probability": counts / float(n_members), "members": n_members}
    order = np.lexsort((speeds, nodes))
    s_sorted = speeds[order]
    start = np.zeros(n_nodes + 1, dtype=np.int64)
    np.cumsum(counts, out=start[1:])
    reached = np.flatnonzero(counts > 0)
    k = counts[reached]
    zeros = n_members - k
    for q in percentiles:
        h = (n_members - 1) * float(q) / 100.0
        lo = int(np.floor(h))
        hi = min(lo + 1, n_members - 1)
        frac = h - lo

        def value(idx):
            inside = idx >= zeros
            pos = start[reached] + np.where(inside, idx - zeros, 0)
            return np.where(inside, s_sorted[np.minimum(pos, max(s_sorted.size - 1, 0))], 0.0)

        field = np.full(n_nodes, np.nan)
        field[reached] = value(lo) + frac * (value(hi) - value(lo))
        maps[f"max_speed_p{_label(q)}"] = field
    return maps


def _label(q: float) -> str:
    return f"{q:g}".replace(".", "_")
