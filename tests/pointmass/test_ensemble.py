"""Ensembles and sweeps: determinism (threads, chunks, Dask), hazard maps, Latin hypercube, the CLI."""

from __future__ import annotations

import json
import sys

import numba
import numpy as np
import pytest
import rasterio

from runout.cli.main import main
from runout.errors import InputError
from runout.io.table import read_csv
from runout.pointmass import layout as L
from runout.pointmass.ensemble import build_members, hazard_maps, run_members
from runout.pointmass.model import MemberResults
from runout.pointmass.sweep import latin_hypercube, load_sweep, member_scenes
from runout.scene.load import load_scene

SWEEP = """base = "valley_runout"
samples = 4
seed = 3
percentiles = [50, 90]
chunk_members = 3
[vary]
"effects.friction.mu" = [0.22, 0.3]
"effects.turbulent_drag.C_kg_per_m" = { min = 800.0, max = 3000.0, sample = "lhs" }
"terrain.slope_deg" = { min = 28.0, max = 32.0, sample = "lhs" }
[output]
directory = "out"
"""


@pytest.fixture(scope="module")
def plan(tmp_path_factory):
    path = tmp_path_factory.mktemp("sweep") / "sweep.toml"
    path.write_text(SWEEP)
    return load_sweep(path)


@pytest.fixture(scope="module")
def members(plan):
    return build_members(plan.base, member_scenes(plan))


def _same(a: MemberResults, b: MemberResults) -> None:
    np.testing.assert_array_equal(a.out, b.out)
    np.testing.assert_array_equal(a.visit_offsets, b.visit_offsets)
    np.testing.assert_array_equal(a.visit_nodes, b.visit_nodes)
    np.testing.assert_array_equal(a.visit_speeds, b.visit_speeds)


def test_sweep_plan_expands_lists_and_latin_hypercube(plan):
    assert plan.size == 8 and plan.columns == ["effects.friction.mu", "effects.turbulent_drag.C_kg_per_m",
                                               "terrain.slope_deg"]
    mus = sorted({o["effects.friction.mu"] for o in plan.overrides})
    assert mus == [0.22, 0.3]
    c = np.array([o["effects.turbulent_drag.C_kg_per_m"] for o in plan.overrides[:4]])
    strata = np.floor((c - 800.0) / (2200.0 / 4)).astype(int)
    assert sorted(strata) == [0, 1, 2, 3]                               # one sample per stratum
    again = latin_hypercube(4, [(800.0, 3000.0), (28.0, 32.0)], 3)
    np.testing.assert_array_equal(again[:, 0], c)                       # the seed fixes the samples


def test_members_vary_terrain_parameters_in_one_kernel(members, plan):
    slopes = np.array([o["terrain.slope_deg"] for o in plan.overrides])
    tan_a = members.fparams[:, 6]                                       # ParabolicValley: z0, tan a, b, ...
    np.testing.assert_allclose(tan_a, np.tan(np.radians(slopes)), rtol=1e-15)
    assert np.unique(members.fparams[:, 5]).size == np.unique(slopes).size   # z0 follows the slope


def test_results_do_not_depend_on_threads_chunks_or_dask(members):
    single = run_members(members, parallel=True)                        # one parallel kernel
    threads = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one_thread = run_members(members, parallel=True)
    finally:
        numba.set_num_threads(threads)
    _same(single, one_thread)
    _same(single, run_members(members, parallel=False))                 # the serial kernel
    _same(single, run_members(members, chunk_members=3))                 # serial chunks of 3
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        _same(single, run_members(members, chunk_members=3, client=client))
    assert set(single.reasons()) == {"stopped"}


def test_member_blocks_and_visit_buffer_overflow_give_the_same_results(members, monkeypatch):
    """Large ensembles run in blocks of members with small reused visit buffers; members whose distinct
    visits overflow a buffer slot are rerun with an exact one. Neither changes a single bit."""
    from runout.pointmass import model as pm_model

    single = run_members(members, parallel=True)
    assert single.visit_offsets[-1] > 0
    monkeypatch.setattr(pm_model, "MEMBER_BLOCK", 3)                    # blocks of 3, 3, 2 members
    _same(single, run_members(members, parallel=True))
    monkeypatch.setattr(pm_model, "VISIT_BUFFER_BYTES", 16.0)            # 64 slots: every long path overflows
    counts = np.diff(single.visit_offsets)
    assert counts.max() > 64
    _same(single, run_members(members, parallel=True))


def test_hazard_maps_are_percentiles_over_all_members():
    rng = np.random.default_rng(11)
    n_members, n_nodes = 7, 5
    dense = np.where(rng.random((n_members, n_nodes)) < 0.6, rng.uniform(1.0, 30.0, (n_members, n_nodes)), 0.0)
    offsets, nodes, speeds = [0], [], []
    for m in range(n_members):
        hit = np.flatnonzero(dense[m] > 0)
        nodes.extend(hit)
        speeds.extend(dense[m, hit])
        offsets.append(len(nodes))
    res = MemberResults(out=np.zeros((n_members, L.N_OUT)), visit_offsets=np.array(offsets),
                        visit_nodes=np.array(nodes, dtype=np.int64), visit_speeds=np.array(speeds),
                        records=None, counters=None, n_nodes=n_nodes)
    maps = hazard_maps(res, (50.0, 90.0, 12.5))
    np.testing.assert_allclose(maps["reach_probability"], (dense > 0).mean(axis=0))
    reached = (dense > 0).any(axis=0)
    for q in (50.0, 90.0, 12.5):
        expected = np.percentile(dense, q, axis=0)                      # non-reaching members count as 0
        got = maps[f"max_speed_p{q:g}".replace(".", "_")]
        np.testing.assert_allclose(got[reached], expected[reached], rtol=1e-12, atol=1e-12)
        assert np.all(np.isnan(got[~reached]))


def test_sweep_cli_writes_table_rasters_and_figure(tmp_path, monkeypatch):
    (tmp_path / "sweep.toml").write_text(SWEEP)
    monkeypatch.chdir(tmp_path)
    assert main(["sweep", "sweep.toml"]) == 0
    out = tmp_path / "out"
    header, rows = read_csv(out / "results.csv")
    assert len(rows) == 8 and header[:4] == ["member", "effects.friction.mu",
                                             "effects.turbulent_drag.C_kg_per_m", "terrain.slope_deg"]
    runout = np.array([float(r[header.index("runout_length_m")]) for r in rows])
    mu = np.array([float(r[1]) for r in rows])
    # members k (mu = 0.22) and k + 4 (mu = 0.3) share the Latin-hypercube sample: more friction, shorter
    assert np.all(mu[:4] == 0.22) and np.all(mu[4:] == 0.3)
    assert np.all(runout[4:] < runout[:4])
    with rasterio.open(out / "reach_probability.tif") as src:
        reach = src.read(1)
    assert reach.max() == pytest.approx(1.0) and reach.min() >= 0.0
    assert {p.name for p in out.iterdir()} >= {"results.csv", "reach_probability.tif", "max_speed_p50.tif",
                                              "max_speed_p90.tif", "sweep.png", "sweep_summary.json"}
    summary = json.loads((out / "sweep_summary.json").read_text())
    assert summary["members"] == 8 and summary["end_reasons"] == {"stopped": 8}


def test_sweep_with_scheduler_but_no_dask_is_one_clear_line(tmp_path, monkeypatch, capsys):
    (tmp_path / "sweep.toml").write_text(SWEEP)
    monkeypatch.setitem(sys.modules, "distributed", None)               # as if not installed
    assert main(["sweep", str(tmp_path / "sweep.toml"), "--scheduler", "tcp://127.0.0.1:8786"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "--scheduler needs Dask distributed" in err and "pip install" in err


@pytest.mark.parametrize("text, fragment", [
    ('base = "valley"\n', "missing required table [vary]"),
    ('base = "valley"\n[vary]\n"effects.friction.mu" = { min = 0.3, max = 0.2, steps = 3 }\n',
     "key 'vary.effects.friction.mu.max'"),
    ('base = "valley"\n[vary]\n"effects.friction.mu" = { min = 0.2, max = 0.3, sample = "lhs" }\n',
     "key 'samples'"),
    ('base = "valley"\n[vary]\n"effects.friction.mux" = [0.2]\n', "key 'effects.friction.mux': unknown key"),
    ('base = "valley"\n[vary]\n"effects.friction.mu" = [-1.0]\n', "member 0"),
])
def test_bad_sweeps(tmp_path, text, fragment):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(InputError) as info:
        member_scenes(load_sweep(path))
    assert fragment in str(info.value) and "\n" not in str(info.value)


def test_members_that_change_the_grid_are_refused():
    base = load_scene("valley_runout")
    with pytest.raises(InputError, match="changes the terrain's kind or grid"):
        build_members(base, [base.with_values({"terrain.length_m": 400.0})])
