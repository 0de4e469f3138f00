"""A scene without an effect never calls that effect's kernel, for every model.

Each model's scene with all its effects (runout/accuracy/effect_probes.py) is run with one effect removed
at a time (and the effects that require it); the kernels run are counted: the point-mass kernel's
Python source under a profile hook that counts every call of each effect's laws, counting wrappers
around the MPS kernels, and a counter per effect around the granular contact stage (whose compiled
variant binds each law or its no-op) and gravity. Asserted: every removed
effect's counter is 0, every remaining one's is at least one call per step.
"""

from __future__ import annotations

import pytest

from runout.accuracy import effect_probes as P


def _check(model: str, removed: str, result: dict, calls_per_step: int = 1):
    remaining = P.without(model, removed)
    gone = set(P.all_effects(model)) - set(remaining)
    assert removed in gone
    counts = result["effects"]
    assert set(counts) == set(P.all_effects(model))
    for name in gone:
        assert counts[name] == 0, f"{model}: {name} is absent but its kernel ran {counts[name]} times"
    steps = result["steps"]
    assert steps >= 3
    for name in remaining:
        assert counts[name] >= calls_per_step * steps if name != "spreading" else counts[name] > 0, \
            f"{model}: {name} is present but ran {counts[name]} times in {steps} steps"
    return gone, remaining


@pytest.mark.parametrize("removed", P.all_effects("mps"))
def test_mps(removed):
    result = P.mps_counts(P.mps_scene(P.without("mps", removed)))
    gone, remaining = _check("mps", removed, result)
    stages = set(result["stage_calls"])
    assert {"move", "neighbors", "courant"} <= stages
    if "pressure" in gone:
        assert not stages & {"number_density", "free_surface", "pressure", "correction", "pressure_predictor"}
    if "bingham" in gone:
        assert "rheology" not in stages and result["sim"].mu.max() == pytest.approx(2000.0) or "viscosity" in gone
    if "wall_slip" in gone:
        assert not result["sim"].slip_on


@pytest.mark.parametrize("removed", P.all_effects("granular"))
def test_granular(removed):
    result = P.granular_counts(P.granular_scene(P.without("granular", removed)))
    gone, remaining = _check("granular", removed, result)
    kernel = result["kernel"]
    if "contact" in gone:
        assert kernel is None and "neighbours" not in result["sim"].solver.runner.names
    else:
        laws = kernel.split("_")
        for name in set(P.GRANULAR_SLOTS):
            slot, absent = P.GRANULAR_SLOTS[name]
            assert (laws[slot] == absent) == (name in gone)     # the no-op law exactly where absent
    # the runner's own bookkeeping agrees: absent effects were never evaluated
    assert set(result["effect_calls"]) == set(remaining)
    energies = result["sim"].solver.energies()
    if "rolling_resistance" in gone:
        assert energies["dissipated_rolling_J"] == 0.0
    if "twisting_resistance" in gone:
        assert energies["dissipated_twisting_J"] == 0.0


@pytest.mark.usefixtures("pointmass_kernels")
@pytest.mark.parametrize("removed", P.all_effects("pointmass"))
def test_pointmass(removed):
    scene = P.pointmass_scene(P.without("pointmass", removed))
    result = P.pointmass_counts(scene)
    gone, remaining = _check("pointmass", removed, result)
    run = result["run"]
    # the slots of the removed effects call their no-ops, and the summary says so
    functions = run.model.slot_functions()
    for name in gone:
        effect = P.registry("pointmass").spec(name).factory
        for slot in effect.SLOTS:
            assert functions[slot] is effect.NOOPS[slot]
    assert run.model.kernel_effects() == list(remaining)
    assert result["counters"]["friction"] >= 4 * result["steps"] or "friction" in gone   # 4 RK4 stages


def test_effects_benchmark_times_every_variant(capsys):
    """The benchmark's machinery on the cheapest model (no timing is asserted, only its bookkeeping)."""
    from runout.accuracy.effects_bench import bench_model, print_rows

    rows = bench_model("mps", quick=True, rounds=1)
    assert [r["variant"] for r in rows] == ["all effects"] + [f"without {e}" for e in P.all_effects("mps")]
    assert rows[0]["cost_ratio_all_over_this"] == 1.0
    assert all(r["us_per_particle_step"] > 0 and r["cost_ratio_all_over_this"] > 0 for r in rows)
    assert rows[3]["effects"] == ["gravity", "pressure", "collision"]          # without viscosity
    print_rows("mps", rows)
    assert "without collision" in capsys.readouterr().out
