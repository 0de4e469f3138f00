"""Scenes, products, checkpoint/resume equality, bad input, absent effects and determinism."""

import json

import numpy as np
import pytest
from mps_factory import scene_dict

from mps.fluid import stages
from runout.adapters.mps.build import build_simulation
from runout.adapters.mps.run import COLUMNS
from runout.errors import InputError
from runout.io.table import read_csv
from runout.models import RunOptions
from runout.run import run_scene
from runout.scene.catalog import embedded_scenes
from runout.scene.load import load_scene, validate

MPS_SCENES = sorted(name for name, s in embedded_scenes().items() if s.package == "runout.adapters.mps.scenes")


def test_embedded_scenes_validate_and_build():
    assert set(MPS_SCENES) >= {"hydrostatic", "dam_break", "couette", "poiseuille", "film", "glide_box", "grid"}
    for name in MPS_SCENES:
        scene = load_scene(name)
        assert scene.model == "mps"
        if name != "grid":  # the grid case needs the terrain package; see test_grid.py
            sim, setup = build_simulation(scene)
            assert sim.n_fluid > 0 and len(sim.particles) > sim.n_fluid


def _couette(tmp_path, **numerics):
    num = {"l0_m": 1e-3, "t_end_s": 0.05, "dt_max_s": 0.005, "viscosity": "implicit", "frame_interval_s": 0.01}
    num.update(numerics)
    data = scene_dict({"kind": "couette", "gap_m": 0.01, "length_m": 0.01, "wall_speed_m_per_s": 1e-3},
                      effects={"viscosity": {}}, fluid={"density_kg_per_m3": 1000.0, "viscosity_pa_s": 1.0},
                      numerics=num)
    data["output"] = {"directory": str(tmp_path), "figures": True, "frames": True, "snapshots": 2}
    return validate(data)


def test_products_of_a_run(tmp_path):
    summary, out = run_scene(_couette(tmp_path), out_dir=tmp_path / "run", progress=False)
    header, rows = read_csv(out / "timeseries.csv")
    assert tuple(header) == COLUMNS
    assert len(rows) == summary["steps"] == 10
    assert float(rows[-1][0]) == pytest.approx(0.05)
    from mps.core.vtk_series import read_pvd

    frames = read_pvd(out / "fluid.pvd")
    assert [round(t, 6) for t, _ in frames] == [0.0, 0.01, 0.02, 0.03, 0.04, 0.05]
    assert all(path.exists() for _, path in frames)
    import pyvista as pv

    last = pv.read(str(frames[-1][1]))
    assert last.n_points == summary["fluid_particles"]
    assert {"velocity", "pressure", "displacement", "marker", "speed"} <= set(last.point_data.keys())
    assert (out / "walls.vtp").exists()
    assert summary["snapshots"] == ["snapshot_0.png", "snapshot_1.png"]
    assert all((out / name).stat().st_size > 1000 for name in summary["snapshots"])
    written = json.loads((out / "summary.json").read_text())
    assert written["scene"]["case"]["kind"] == "couette"
    assert written["stage_calls"] == {"viscosity": 10, "move": 10, "neighbors": 10, "courant": 10}
    assert written["couette_linf_error_over_u0"] < 0.05


def test_absent_effects_cost_nothing(monkeypatch, tmp_path):
    """A scene with viscosity only: the kernels of pressure, gravity, collision and Bingham never run."""
    def forbidden(*args, **kwargs):
        raise AssertionError("a kernel of an absent effect was called")

    for module, name in ((stages.ppe, "assemble_ppe"), (stages.ppe, "free_surface"),
                         (stages.ops, "number_density"), (stages.ops, "pressure_gradient"),
                         (stages.ops, "velocity_gradient"), (stages.collision_kernels, "collide"),
                         (stages.rheology, "viscosity_field")):
        monkeypatch.setattr(module, name, forbidden)
    scene = _couette(tmp_path)
    sim, _ = build_simulation(scene)
    sim.run(scene.numerics.t_end_s)
    assert sim.stage_names == ("viscosity", "move", "neighbors", "courant")
    assert sim.runner.calls["viscosity"] == sim.step_count == 10


def test_present_effects_contribute_their_stages():
    scene = load_scene("glide_box")
    sim, _ = build_simulation(scene)
    assert sim.stage_names == ("rheology", "gravity", "pressure_predictor", "viscosity", "move", "neighbors",
                               "number_density", "free_surface", "pressure", "correction", "courant")
    dam, _ = build_simulation(load_scene("dam_break"))
    assert "collision" in dam.stage_names and "rheology" not in dam.stage_names


def _resume_case(tmp_path, name, overrides, stop_after):
    scene = load_scene(name).with_values({**overrides, "output.figures": False, "output.frames": True})
    full, interrupted = tmp_path / "full", tmp_path / "interrupted"
    run_scene(scene, out_dir=full, progress=False)
    partial = scene.spec.run(scene, RunOptions(out_dir=interrupted, resume=False, progress=False,
                                               max_steps=stop_after))
    assert partial["interrupted_after_steps"] == stop_after
    summary, _ = run_scene(scene, out_dir=interrupted, resume=True, progress=False)
    return full, interrupted, summary


@pytest.mark.parametrize("name, overrides, stop_after, resumed", [
    # creep with Bingham, slip and the viscous coupling; checkpoints every 5 steps
    ("glide_box", {"numerics.l0_m": 0.002, "numerics.t_end_s": 60.0, "numerics.dt_max_s": 2.0,
                   "numerics.checkpoint_interval_steps": 5, "numerics.frame_interval_s": 10.0}, 13, 10),
    # inertial flow with collisions and the AMG hierarchy reused between checkpoints
    ("dam_break", {"numerics.l0_m": 0.0146, "numerics.t_end_s": 0.06, "numerics.checkpoint_interval_steps": 20,
                   "numerics.solver": "amg", "numerics.amg_threshold": 100, "numerics.frame_interval_s": 0.02},
     47, 40),
])
def test_resumed_run_equals_the_uninterrupted_run(tmp_path, name, overrides, stop_after, resumed):
    """Bitwise: the time series and every frame of the resumed run equal the uninterrupted run's."""
    import pyvista as pv

    full, interrupted, summary = _resume_case(tmp_path, name, overrides, stop_after)
    assert summary["resumed_from_step"] == resumed
    assert (full / "timeseries.csv").read_bytes() == (interrupted / "timeseries.csv").read_bytes()
    frames_full = sorted((full / "frames").iterdir())
    frames_int = sorted((interrupted / "frames").iterdir())
    assert [f.name for f in frames_full] == [f.name for f in frames_int]
    for a, b in zip(frames_full, frames_int):
        pa, pb = pv.read(str(a)), pv.read(str(b))
        assert np.array_equal(pa.points, pb.points)
        for key in ("velocity", "pressure"):
            assert np.array_equal(pa.point_data[key], pb.point_data[key])
    assert (full / "fluid.pvd").read_text() == (interrupted / "fluid.pvd").read_text()


def test_resume_needs_a_checkpoint(tmp_path):
    scene = _couette(tmp_path)
    with pytest.raises(InputError, match="no checkpoint to resume from"):
        scene.spec.run(scene, RunOptions(out_dir=tmp_path / "empty", resume=True, progress=False))


def test_results_do_not_depend_on_the_number_of_threads():
    def run(threads):
        scene = load_scene("film").with_values({"numerics.threads": threads, "numerics.t_end_s": 3.0})
        sim, _ = build_simulation(scene)
        sim.run(3.0)
        return sim.particles

    one, two = run(1), run(2)
    assert np.array_equal(one.x, two.x) and np.array_equal(one.u, two.u) and np.array_equal(one.p, two.p)


BASE = {"model": "mps", "case": {"kind": "couette"}, "fluid": {"viscosity_pa_s": 1.0},
        "effects": {"viscosity": {}}, "numerics": {"l0_m": 0.001, "t_end_s": 0.1}}


def _with(path: str, value):
    import copy

    data = copy.deepcopy(BASE)
    node = data
    keys = path.split(".")
    for key in keys[:-1]:
        node = node.setdefault(key, {})
    if value is None:
        node.pop(keys[-1])
    else:
        node[keys[-1]] = value
    return data


@pytest.mark.parametrize("data, message", [
    (_with("case.gap_mm", 0.01), "key 'case.gap_mm': unknown key"),
    (_with("effects.friction", {}), "key 'effects.friction': unknown effect for model 'mps'"),
    (_with("numerics.courant", 0.5), "key 'numerics.courant': 0.5: out of range, allowed: number > 0 <= 0.2"),
    (_with("numerics.l0_m", -1.0), "key 'numerics.l0_m': -1.0: out of range"),
    (_with("case.kind", "tank"), "key 'case.kind': 'tank': allowed: 'hydrostatic'"),
    (_with("numerics.viscosity", "magic"), "key 'numerics.viscosity': 'magic': allowed: one of 'auto'"),
    (_with("fluid.viscosity_pa_s", None), "key 'fluid.viscosity_pa_s': missing required key"),
    (_with("effects.bingham", {"yield_stress_pa": 1.0, "plastic_viscosity_pa_s": 1.0}),
     "key 'fluid.viscosity_pa_s': the Bingham law sets the viscosity"),
    (_with("effects.wall_slip", {"beta_pa_s_per_m": 1.0}), "key 'effects.wall_slip': case 'couette' has no slip walls"),
    (_with("case.width_m", 0.01), "key 'case.width_m': 0.01: only used with dimension = 3"),
    (_with("terrain", {"kind": "flat"}), "key 'terrain': only used with case kind = 'grid'"),
    (_with("effects.bingham", {"yield_stress_pa": 1.0, "plastic_viscosity_pa_s": 1.0, "yield_point_r": 1.5}),
     "key 'effects.bingham.yield_point_r': 1.5: out of range"),
])
def test_bad_scenes_give_one_clear_line(data, message):
    with pytest.raises(InputError) as info:
        validate(data, source="bad.toml")
    text = str(info.value)
    assert message in text
    assert text.startswith("bad.toml: ") and "\n" not in text


def test_bingham_needs_viscosity():
    data = _with("effects.viscosity", None)
    data["effects"]["bingham"] = {"yield_stress_pa": 1.0, "plastic_viscosity_pa_s": 1.0}
    data["fluid"].pop("viscosity_pa_s")
    with pytest.raises(InputError, match="key 'effects.bingham': needs effect 'viscosity' too"):
        validate(data, source="bad.toml")


@pytest.mark.parametrize("case, message", [
    ({"kind": "dam_break", "column_width_m": 0.7, "column_height_m": 0.2, "tank_length_m": 0.5},
     "column_width_m = 0.7 m must be less than tank_length_m = 0.5 m"),
    ({"kind": "couette", "gap_m": 0.0105}, "is not a whole number of spacings l0 = 0.001 m"),
    ({"kind": "couette", "length_m": 0.005}, "length_m = 0.005 m is shorter than twice the search radius"),
    ({"kind": "glide_box", "block_height_m": 0.02}, "block_height_m = 0.02 m exceeds box_depth_m = 0.015 m"),
])
def test_inconsistent_geometry_is_reported_with_the_case(case, message):
    data = _with("case", case)
    data["effects"] = {"viscosity": {}}
    scene = validate(data, source="bad.toml")
    with pytest.raises(InputError) as info:
        build_simulation(scene)
    assert message in str(info.value)
    assert str(info.value).startswith("bad.toml: [case] kind = ")
