"""Hazard studies with flow members: pressure zones, member percentiles, the member engines, the scene.

The flow runs on a small synthetic parabola (81 x 21 nodes at 10 m, a Voellmy flow that stops within
~70 s in a fraction of a second per member).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from flow_factory import flow_hazard_data

from runout.errors import InputError
from runout.hazard.flow_members import FlowHazardSetup, flow_hazard_fields
from runout.hazard.flow_study import run_flow_study, sample
from runout.hazard.parallel import chunks, run_members
from runout.hazard.zones import pressure_zones, zone_areas
from runout.scene.load import validate


def flow_scene(**hazard):
    return validate(flow_hazard_data(**hazard), source="<test>")


def test_zone_classes_are_the_thresholds_reached():
    p = np.array([0.0, 2.99, 3.0, 29.99, 30.0, 500.0, np.nan])
    assert pressure_zones(p).tolist() == [0, 0, 1, 1, 2, 2, 0]           # default 30 / 3 kPa
    assert pressure_zones(p, (3.0, 30.0)).tolist() == [0, 0, 1, 1, 2, 2, 0]   # order does not matter
    assert pressure_zones(p, (1.0, 10.0, 100.0)).tolist() == [0, 1, 1, 2, 2, 3, 0]
    assert zone_areas(pressure_zones(p), (30.0, 3.0), 25.0) == {">= 3 kPa": 50.0, ">= 30 kPa": 50.0}
    with pytest.raises(InputError, match="zone_classes_kpa"):
        pressure_zones(p, (3.0, -1.0))


def test_member_percentiles_reach_and_max():
    # four members at three nodes; node 2 is never reached
    pressure = [np.array([0.0, 4.0, 0.0]), np.array([10.0, 8.0, 0.0]), np.array([20.0, 0.0, 0.0]),
                np.array([30.0, 2.0, 0.0])]
    members = [{"pressure": p.astype(np.float32), "speed": np.sqrt(p).astype(np.float32),
                "thickness": (p > 0).astype(np.float32) * 0.5} for p in pressure]
    f = flow_hazard_fields(members, (50.0, 90.0))
    assert f["reach_probability"].tolist() == [0.75, 0.75, 0.0]
    # linear interpolation between order statistics: node 0 sorted 0, 10, 20, 30
    assert f["max_pressure_p50"][0] == pytest.approx(15.0)
    assert f["max_pressure_p90"][0] == pytest.approx(27.0)
    assert f["max_pressure_p50"][1] == pytest.approx(3.0)                # 0, 2, 4, 8
    assert f["max_pressure"][:2].tolist() == [30.0, 8.0] and math.isnan(f["max_pressure"][2])
    assert f["max_thickness_p50"].tolist() == [0.5, 0.5, 0.0]
    assert f["max_speed_p50"][0] == pytest.approx((math.sqrt(10.0) + math.sqrt(20.0)) / 2, rel=1e-6)


def test_chunks_cover_every_member_once():
    assert [list(c) for c in chunks(7, 3)] == [[0, 1, 2], [3, 4, 5], [6]]


def test_flow_members_identical_serial_two_workers_and_dask():
    import distributed
    scene = flow_scene()
    setup = FlowHazardSetup(scene)
    _, values, overrides, factors = sample(setup, scene, None)
    assert values.shape == (4, 2) and np.ptp(values[:, 0]) > 0 and np.ptp(factors) > 0
    job = setup.job(overrides, factors)
    serial = run_members(job, 4)
    two = run_members(job, 4, workers=2)
    with distributed.Client(processes=False, n_workers=2, threads_per_worker=1, dashboard_address=None) as client:
        dask = run_members(job, 4, client=client, chunk_members=1)
    for other in (two, dask):
        for a, b in zip(serial, other):
            for key in ("thickness", "speed", "pressure"):
                assert np.array_equal(a[key], b[key])
    # the members differ (their values do) and each one stopped and conserved its mass
    assert not np.array_equal(serial[0]["pressure"], serial[3]["pressure"])
    for m in serial:
        assert m["figures"]["end_reason"] == "kinetic_energy_below_fraction"
        assert abs(m["figures"]["mass_balance_relative_error"]) < 1e-12


def test_flow_study_products_and_zones(tmp_path):
    import rasterio

    scene = flow_scene(zone_classes_kpa=[30.0, 3.0], zone_percentile=90.0)
    summary = run_flow_study(scene, tmp_path)
    assert summary["members"] == 4 and summary["member_model"] == "flow"
    assert summary["effects"]["voellmy"]["mu"] == 0.3
    for name in ("reach_probability", "max_thickness_p50", "max_speed_p99", "max_pressure_p90", "pressure_zones"):
        with rasterio.open(tmp_path / f"{name}.tif") as src:
            assert src.shape == (21, 81)
    assert (tmp_path / "pressure_zones.png").stat().st_size > 0
    with rasterio.open(tmp_path / "max_pressure_p90.tif") as src:
        p90 = src.read(1)
    with rasterio.open(tmp_path / "pressure_zones.tif") as src:
        zones = src.read(1)
    valid = p90 != -9999.0
    np.testing.assert_array_equal(zones[valid], pressure_zones(p90[valid]))
    assert (zones == 2).any() and (zones == 1).any()
    assert summary["zones"]["area_m2"][">= 30 kPa"] == pytest.approx(100.0 * np.count_nonzero(zones == 2))
    assert summary["nominal"]["end_reason"] == "kinetic_energy_below_fraction"
    assert summary["runout_angle_deg"] > 0


def test_flow_hazard_scene_keys():
    with pytest.raises(InputError, match="calibration"):
        validate({**flow_scene().raw, "calibration": {"target": "volume_class"}}, source="<test>")
    with pytest.raises(InputError, match="footprint_width_m"):
        flow_scene(footprint_width_m=50.0)
    raw = flow_scene().raw
    raw["ensemble"]["vary"]["effects.samosat.mu"] = {"distribution": "normal", "std": 0.02}
    with pytest.raises(InputError, match="effects.samosat.mu"):
        validate(raw, source="<test>")
    with pytest.raises(InputError, match="hazard.model"):
        flow_scene(model="mps")


@pytest.mark.parametrize("case, sim_type, extra", [("avaKot", "null", set()),
                                                   ("avaHelixChannel", "ent", {"entrainment"}),
                                                   ("avaParabola", "res", {"resistance"})])
def test_avaframe_flow_scene_takes_the_reference_simulation_type(tmp_path, capsys, case, sim_type, extra):
    from runout.cli.main import main
    from runout.scene.load import load_scene

    out = tmp_path / "flow.toml"
    assert main(["hazard", "--avaframe", f"examples/avaframe/{case}", "--model", "flow", "--members", "3",
                 "--write-scene", str(out)]) == 0
    scene = load_scene(str(out))
    assert scene.hazard.model == "flow" and "calibration" not in scene.raw
    # samosAT with com1DFA's default curvature term in the friction (curvAccInFriction = 1)
    assert set(scene.effects) == {"samosat", "curvature"} | extra and scene.effects["samosat"].parameter_set == "auto"
    from runout.analysis.reference import read_reference

    assert scene.ensemble.members == 3
    assert (read_reference(scene.reference.directory).sim_type or "null") == sim_type


def test_flow_model_options(capsys):
    from runout.cli.main import main

    with pytest.raises(SystemExit):
        main(["hazard", "--help"])
    assert "--model {pointmass,flow}" in capsys.readouterr().out
    assert main(["hazard", "--avaframe", "examples/avaframe/avaKot", "--model", "flow", "--calibrate",
                 "reference"]) == 2
    assert "no fit" in capsys.readouterr().err


#: measured with the flow model on the shipped avaKot (benchmarks/flow-avaframe.md): runout angle minus
#: com1DFA's (avaKotNullTest, AIMEC along path_aimec, 1 kPa) and IoU of peak pressure > 1 kPa (2026-12-25:
#: terrain-following gravity of moving cells, implicit drag, com1DFA's curvature term in the friction, its
#: bed Hessian from directional second differences; before: 0.897 and 0.612, then 0.367 and 0.793 with the
#: bicubic Hessian, whose oblique-gully artefact slowed the gullies; the goals are |d angle| <= 0.5 deg and
#: IoU >= 0.8, both missed)
AVAKOT_ANGLE_DIFFERENCE_DEG = 0.667
AVAKOT_IOU = 0.794


def test_flow_side_by_side_with_com1dfa_on_avakot():
    """samosAT small (release volume class), null run, nothing fitted: the measured figures, within
    0.1 deg (two runout cells of the 5 m grid move the angle by ~0.1 deg) and 0.02 in IoU."""
    from runout.analysis.reference import resample_to_terrain
    from runout.hazard.validate import load_case, predict_flow, score

    case = load_case("examples/avaframe/avaKot", members=1)
    params = {}
    pred = predict_flow(case, params)
    assert params["how"].startswith("samosAT small (mu 0.22), null")
    sc = score(case, pred, resample_to_terrain(case.reference.ppr_path, case.setup.terrain, "nearest"))
    assert sc["angle_error_deg"] == pytest.approx(AVAKOT_ANGLE_DIFFERENCE_DEG, abs=0.1)
    assert sc["iou"] == pytest.approx(AVAKOT_IOU, abs=0.02)
