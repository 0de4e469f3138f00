"""``runout hazard``: bad scenes and options exit 2 with one line naming the key; a scene round trip."""

import json

import pytest

from hz_scenes import AVAFRAME, hazard_scene, write_parabola_dem
from runout.cli.main import main
from runout.scene.toml_write import dumps


@pytest.fixture(scope="module")
def dem(tmp_path_factory):
    return write_parabola_dem(tmp_path_factory.mktemp("dem") / "parabola.tif")


def _scene_file(tmp_path, data) -> str:
    path = tmp_path / "scene.toml"
    path.write_text(dumps(data))
    return str(path)


def _fails(capsys, argv, *fragments):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err, err
    for fragment in fragments:
        assert fragment in err, err
    return err


@pytest.mark.parametrize("change, fragments", [
    (lambda d: d["hazard"].update(bogus=1), ("'hazard.bogus'", "unknown key")),
    (lambda d: d.update(ensemble={"vary": {"effects.friction.mu": {"distribution": "ci95"}}}), ("'ci95'",)),
    (lambda d: d.update(ensemble={"vary": {"terrain.slope_deg": {"distribution": "normal", "std": 1.0}}}),
     ("ensemble.vary.terrain.slope_deg", "the DEM cannot vary")),
    (lambda d: d.update(ensemble={"vary": {"release.kind": {"distribution": "list", "values": [1.0]}}}),
     ("only thickness_m can vary",)),
    (lambda d: (d["hazard"].pop("thalweg_points_m"), d.update(calibration={"target_runout_angle_deg": 20.0})),
     ("'calibration'", "needs a thalweg")),
    (lambda d: d.update(calibration={}), ("calibration.target", "missing")),
    (lambda d: d.update(calibration={"target": "runout_angle"}), ("calibration.target_runout_angle_deg", "missing")),
    (lambda d: d.update(calibration={"target": "alphabeta"}), ("calibration.ab_path", "missing")),
    (lambda d: d.update(calibration={"target": "reference"}), ("'reference' needs a [reference]",)),
    (lambda d: (d["effects"].pop("turbulent_drag"), d.update(calibration={"parameters": ["mu", "drag"],
                                                                         "target_runout_angle_deg": 20.0})),
     ("'calibration.parameters'", "turbulent_drag")),
    (lambda d: d.update(calibration={"parameters": ["drag"], "target_runout_angle_deg": 20.0}),
     ("'calibration.parameters'",)),
    (lambda d: d.update(calibration={"mu_range": [0.5, 0.2], "target_runout_angle_deg": 20.0}),
     ("'calibration.mu_range'",)),
    (lambda d: d["hazard"].update(thalweg="missing.shp"), ("'hazard.thalweg'", "file not found")),
    (lambda d: d.update(reference={"directory": "."}), ("no *_ppr.* raster",)),
])
def test_bad_scenes_exit_2_with_one_line(tmp_path, dem, capsys, change, fragments):
    data = hazard_scene(dem)
    change(data)
    _fails(capsys, ["hazard", _scene_file(tmp_path, data), "--out", str(tmp_path / "out")], *fragments)


def test_bad_options_exit_2(tmp_path, dem, capsys):
    scene = _scene_file(tmp_path, hazard_scene(dem))
    _fails(capsys, ["hazard", scene, "--members", "0"], "--members 0")
    _fails(capsys, ["hazard", scene, "--release", "relKot"], "--release, --reference", "--avaframe DIR")
    _fails(capsys, ["hazard", scene, "--calibrate", "reference"], "--calibrate")
    _fails(capsys, ["hazard", scene, "--avaframe", str(tmp_path)], "not both")
    _fails(capsys, ["hazard", "--avaframe", str(tmp_path)], "not an AvaFrame avalanche directory")
    _fails(capsys, ["hazard", "valley"], "runs hazard scenes")
    # a varied key of an effect the scene does not list: the member names the key
    data = hazard_scene(dem, ensemble={"members": 3, "vary": {
        "effects.entrainment.alpha_e_kg_per_m": {"distribution": "uniform", "min": 0.1, "max": 0.2}}})
    _fails(capsys, ["hazard", _scene_file(tmp_path, data), "--out", str(tmp_path / "o")],
           "member 0", "vary the parameters of listed effects only")


def test_scene_without_ensemble_runs_and_writes_its_products(tmp_path, dem, capsys):
    assert main(["hazard", _scene_file(tmp_path, hazard_scene(dem)), "--out", str(tmp_path / "o")]) == 0
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["model"] == "hazard" and summary["members"] == 1
    for name in ("reach_probability.tif", "max_speed.tif", "max_pressure.tif", "members.csv", "comparison.json",
                 "paths.geojson", "scene.toml"):
        assert (tmp_path / "o" / name).is_file(), name
    assert not (tmp_path / "o" / "hazard_map.png").exists()   # figures = false in the scene


def test_write_scene_round_trip(tmp_path, capsys):
    target = tmp_path / "alr.toml"
    assert main(["hazard", "--avaframe", str(AVAFRAME / "avaAlr"), "--write-scene", str(target)]) == 0
    from runout.scene.load import load_scene

    scene = load_scene(target)
    assert scene.model == "hazard" and scene.ensemble.vary["release.thickness_m"]["distribution"] == "ci95"
    assert scene.calibration.parameters == ("mu",)
