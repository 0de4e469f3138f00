"""Hazard studies on a synthetic DEM (AvaFrame's parabola written as a GeoTIFF): calibration against the
energy line, GeoTIFF products that overlay the DEM, pressures, ensembles, identical-field comparison."""

import json
import math

import numpy as np
import pytest
import rasterio

from hz_scenes import DX, Y0_MAP, energy_line_speed, hazard_scene, write_parabola_dem
from runout.run import run_scene
from runout.scene.load import validate

MU_TRUE = 0.4


@pytest.fixture(scope="module")
def dem(tmp_path_factory):
    return write_parabola_dem(tmp_path_factory.mktemp("dem") / "parabola.tif")


@pytest.fixture(scope="module")
def calibrated(dem, tmp_path_factory):
    """One calibrated nominal run (no ensemble): target angle atan(0.4), start mu 0.3."""
    target = math.degrees(math.atan(MU_TRUE))
    scene = validate(hazard_scene(dem, mu=0.3, calibration={"target_runout_angle_deg": target,
                                                            "mu_range": [0.2, 0.7], "scan_points": 21}))
    out = tmp_path_factory.mktemp("calibrated")
    summary, _ = run_scene(scene, out_dir=out, progress=False)
    return scene, summary, out


def test_calibration_recovers_mu_of_the_energy_line(calibrated):
    """Coulomb friction only (no curvature, no drag) on a straight path: the mass stops where the energy
    line of slope mu from the release meets the profile, so the runout angle is atan(mu) (physics.md 2.4).
    Calibrating to atan(0.4) must give mu = 0.4 within 0.003: the runout station is a node (5 m cells over
    1300 m: dmu = 5 x 0.4 / 1300 = 0.0015) and the last 1 kPa node lies up to 0.6 m before the stop."""
    _, summary, _ = calibrated
    cal = summary["comparison"]["calibration"]
    assert cal["values"]["effects.friction.mu"] == pytest.approx(MU_TRUE, abs=0.003)
    assert abs(cal["residual_deg"]) < 0.1
    assert cal["crossings"] == 1 and cal["converged"]
    assert cal["evaluations"] <= 6  # one scan + a few batched refinements
    assert summary["main_path_runout_angle_deg"] == pytest.approx(cal["runout_angle_deg"])


def test_geotiffs_overlay_the_dem_and_pressure_is_rho_v2(calibrated, dem):
    """Every raster has the DEM's transform, CRS and shape; reach probability is in [0, 1] and 1 at the
    release; max pressure = rho V^2 / 1000 (float32 rounding), and at a node on the axis the speed is the
    energy-line speed of the calibrated mu (within 1 %: the node keeps the largest speed of the path samples
    within half a cell), the same across the lateral band."""
    _, summary, out = calibrated
    mu = summary["comparison"]["calibration"]["values"]["effects.friction.mu"]
    with rasterio.open(dem) as src:
        transform, crs, shape = src.transform, src.crs, src.shape
    names = ["reach_probability", "max_speed", "max_pressure", "max_speed_p50", "max_pressure_p90"]
    data = {}
    for name in names:
        with rasterio.open(out / f"{name}.tif") as src:
            assert src.transform == transform and src.crs == crs and src.shape == shape
            data[name] = src.read(1, masked=True)
    reach = data["reach_probability"]
    assert reach.min() >= 0.0 and reach.max() <= 1.0
    row = int(round((transform.f - Y0_MAP) / DX - 0.5))       # the axis y = Y0_MAP
    col0 = int(round(60.0 / DX))                              # the release node, x = 60 m from the top
    assert reach[row, col0] == 1.0
    v, p = data["max_speed"], data["max_pressure"]
    ok = ~np.ma.getmaskarray(v)
    assert np.allclose(p[ok], 200.0 * np.asarray(v[ok], float) ** 2 / 1000.0, rtol=2e-6)
    col = int(round(400.0 / DX))
    expected = float(energy_line_speed(400.0, mu))
    assert float(v[row, col]) == pytest.approx(expected, rel=0.01)
    assert float(p[row, col]) == pytest.approx(0.2 * expected ** 2, rel=0.02)
    assert float(v[row - 3, col]) == float(v[row, col]) == float(v[row + 3, col])  # band of 40 m: +-4 cells
    assert np.ma.is_masked(v[row - 6, col])  # beyond the band: never reached


def test_ensemble_maps_and_members(dem, tmp_path):
    """40 members (Latin hypercube over mu and the release thickness): reach probability in [0, 1], 1 at
    the release; percentile fields ordered (p50 <= p90 <= max); members.csv has one row per member with the
    sampled values; the median field's runout angle lies between the members' 5 % and 95 % angles."""
    data = hazard_scene(dem, mu=MU_TRUE, ensemble={
        "members": 40, "percentiles": [50.0, 90.0],
        "vary": {"effects.friction.mu": {"distribution": "normal", "std": 0.02},
                 "release.thickness_m": {"distribution": "uniform", "min": 0.5, "max": 1.5}}})
    summary, _ = run_scene(validate(data), out_dir=tmp_path, progress=False)
    assert summary["members"] == 40 and summary["varied"] == ["effects.friction.mu", "release.thickness_m"]
    with rasterio.open(tmp_path / "reach_probability.tif") as src:
        reach = src.read(1, masked=True)
    assert 0.0 <= reach.min() and reach.max() == 1.0
    fields = {}
    for name in ("max_speed_p50", "max_speed_p90", "max_speed"):
        with rasterio.open(tmp_path / f"{name}.tif") as src:
            fields[name] = np.ma.filled(src.read(1, masked=True).astype(float), 0.0)
    assert np.all(fields["max_speed_p50"] <= fields["max_speed_p90"] + 1e-4)
    assert np.all(fields["max_speed_p90"] <= fields["max_speed"] + 1e-4)
    from runout.io.table import read_csv

    header, rows = read_csv(tmp_path / "members.csv")
    assert len(rows) == 40 and header[:4] == ["member", "effects.friction.mu", "release.thickness_m", "mass_factor"]
    thickness = np.array([float(r[2]) for r in rows])
    assert sorted(np.floor((thickness - 0.5) / 1.0 * 40).astype(int)) == list(range(40))  # one per stratum
    assert np.allclose([float(r[3]) for r in rows], thickness)  # nominal thickness 1 m
    comp = summary["comparison"]
    band = comp["members_runout_angle_deg"]
    assert band["p5"] <= comp["ours"]["runout_angle_deg"] <= band["p95"]
    # Coulomb-only members: each member that stops on the grid has the runout angle atan(its mu) within
    # 0.1 deg; those that leave it at x = 1500 m have mu below z(60 m) / 1440 m = 0.3624
    mus = np.array([float(r[1]) for r in rows])
    angles = np.array([float(r[header.index("runout_angle_deg")]) for r in rows])
    stopped = np.array([r[header.index("end_reason")] == "stopped" for r in rows])
    assert stopped.sum() >= 30
    assert np.allclose(angles[stopped], np.degrees(np.arctan(mus[stopped])), atol=0.1)
    assert np.all(mus[~stopped] < 0.3625)


def test_comparison_of_identical_fields_is_all_both(calibrated, dem, tmp_path):
    """Our own p50 pressure written as a reference (ppr GeoTIFF on the same grid, its runout as the AIMEC
    summary): the footprints overlap completely (only ours = only theirs = 0) and the runout difference
    is 0."""
    scene, summary, out = calibrated
    ref = tmp_path / "ref"
    (ref / "aimec").mkdir(parents=True)
    with rasterio.open(out / "max_pressure_p50.tif") as src:
        profile = src.profile
        values = src.read(1)
    with rasterio.open(ref / "own_ppr.tif", "w", **profile) as dst:
        dst.write(values, 1)
    ours = summary["comparison"]["ours"]
    (ref / "aimec" / "aimec_summary.json").write_text(json.dumps(
        {"runoutAngle": ours["runout_angle_deg"], "sRunout": ours["s_runout_m"]}))
    mu = summary["comparison"]["calibration"]["values"]["effects.friction.mu"]
    data = hazard_scene(dem, mu=mu, reference={"directory": str(ref)})
    s2, _ = run_scene(validate(data), out_dir=tmp_path / "again", progress=False)
    comp = s2["comparison"]
    o = comp["footprint_overlap"]
    assert o["only_ours_m2"] == 0.0 and o["only_theirs_m2"] == 0.0 and o["jaccard"] == 1.0
    assert o["both_m2"] == pytest.approx(comp["ours_area_above_threshold_m2"]) and o["both_m2"] > 0
    assert comp["runout_angle_difference_deg"] == pytest.approx(0.0, abs=1e-9)
    assert comp["runout_difference_m"] == pytest.approx(0.0, abs=1e-9)
    with rasterio.open(tmp_path / "again" / "comparison.tif") as src:
        codes = src.read(1, masked=True)
    assert set(np.unique(codes.compressed())) <= {0, 3}


def test_member_runouts_equal_the_field_analysis(dem):
    """The runout of all members at once (HazardSetup.member_figures) equals ThalwegFrame.runout on each
    member's field (ana3AIMEC: the nodes above the threshold give both stations); a member that does not
    move has no runout (NaN)."""
    from runout.hazard.evaluate import HazardSetup

    setup = HazardSetup(validate(hazard_scene(dem)))
    ev = setup.evaluate([{"effects.friction.mu": mu} for mu in (0.36, 0.4, 0.47, 3.0)])
    fig = ev.figures
    for m in range(3):
        nodes, speeds = ev.results.visits(m)
        hit = nodes[setup.pressure(speeds) > setup.threshold_kpa]
        r = setup.frame.runout(hit)
        assert fig["runout_angle_deg"][m] == pytest.approx(r.runout_angle_deg, abs=1e-12)
        assert fig["s_start_m"][m] == r.s_start_m and fig["s_runout_m"][m] == r.s_runout_m
        assert fig["delta_z_m"][m] == pytest.approx(r.delta_z_m, abs=1e-9)
    assert np.isnan(fig["runout_angle_deg"][3]) and fig["end_reason"][3] == "stopped"
    assert fig["runout_length_m"][3] == 0.0


def test_calibration_to_the_reference_says_so_first(calibrated, dem, tmp_path):
    """target = 'reference': the study's first note (and the CLI's first line) says the agreement is
    fitted; the target angle is the reference's runoutAngle; a res reference adds the warning."""
    from runout.hazard.calibrate import FITTED_NOTE

    _, summary, out = calibrated
    ref = tmp_path / "ref"
    (ref / "aimec").mkdir(parents=True)
    with rasterio.open(out / "max_pressure_p50.tif") as src:
        profile, values = src.profile, src.read(1)
    with rasterio.open(ref / "rel_1a2b_C_L_res_dfa_ppr.tif", "w", **profile) as dst:   # a res run
        dst.write(values, 1)
    (ref / "aimec" / "aimec_summary.json").write_text(json.dumps({"runoutAngle": 20.0, "sRunout": 900.0}))
    data = hazard_scene(dem, mu=0.3, reference={"directory": str(ref)},
                        calibration={"target": "reference", "mu_range": [0.2, 0.7], "scan_points": 11})
    s2, _ = run_scene(validate(data), out_dir=tmp_path / "fitted", progress=False)
    comp = s2["comparison"]
    assert comp["notes"][0] == FITTED_NOTE and s2["notes"][0] == FITTED_NOTE
    assert comp["notes"][1].startswith("WARNING: reference ref is a res simulation")   # named in the scene
    assert comp["calibration"]["target_runout_angle_deg"] == 20.0
    assert comp["calibration"]["source"] == {"target": "reference", "reference": "ref"}


def test_volume_class_target_takes_mu_from_the_class(dem, tmp_path):
    """target = 'volume_class': no search; mu of the release's class (com1DFA's samosATAuto bounds
    25 000 and 60 000 m3), evaluated once."""
    from runout.hazard.friction_sets import class_mu, volume_class

    assert [volume_class(v) for v in (24_999.0, 25_000.0, 59_999.0, 60_000.0)] == \
        ["small", "medium", "medium", "large"]
    assert class_mu(70_000.0, (0.3, 0.2, 0.1)) == 0.1
    data = hazard_scene(dem, mu=0.3, calibration={"target": "volume_class", "volume_class_mu": [0.41, 0.3, 0.2]})
    summary, _ = run_scene(validate(data), out_dir=tmp_path, progress=False)
    cal = summary["comparison"]["calibration"]
    assert cal["source"]["target"] == "volume_class" and cal["source"]["volume_class"] == "small"
    assert cal["values"]["effects.friction.mu"] == 0.41 and cal["evaluations"] == 1
    assert summary["comparison"]["notes"] == []
