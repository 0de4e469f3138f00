"""The AvaFrame cases as they are (shipped in examples/avaframe): scene building and a calibrated avaKot run.

Skipped cleanly when the shared data are absent.
"""

import json

import numpy as np
import pytest

from hz_scenes import AVAFRAME, ZERO_VISCOUS
from runout.cli.main import main
from runout.hazard.avaframe import avaframe_scene



def test_scenes_built_from_the_directories():
    kot = avaframe_scene(AVAFRAME / "avaKot")
    assert kot["terrain"]["path"].endswith("avaKot.tif") and kot["release"]["path"].endswith("relKot.shp")
    assert kot["reference"]["directory"].endswith("avaKotNullTest")   # the null test, not ResTest
    assert kot["hazard"]["thalweg"].endswith("path_aimec.shp") and kot["calibration"] == {"parameters": ["mu"]}
    assert kot["ensemble"]["vary"]["release.thickness_m"]["distribution"] == "normal"  # relKot has no ci95
    gar = avaframe_scene(AVAFRAME / "avaGar")
    assert gar["release"]["path"].endswith("relGar.shp")   # of three: the reference's releaseScenario
    assert gar["effects"]["turbulent_drag"]["flow_height_m"] == 1.2   # relGar's thickness attribute
    alr = avaframe_scene(AVAFRAME / "avaAlr", release="relAlr")
    assert alr["terrain"]["path"].endswith("avaAlr.tif")
    assert alr["ensemble"]["vary"]["release.thickness_m"]["distribution"] == "ci95"   # relAlr: ci95 = 0.3


def test_calibrated_avakot_ensemble_matches_the_reference_runout_angle(tmp_path, capsys):
    """avaKot from its directory: mu calibrated to com1DFA's 31.03 deg (main path within 0.1 deg: the
    runout station moves in ~5 m steps), a 30-member ensemble whose median pressure field has a runout
    angle within 0.75 deg of 31.03 (0.40 deg measured with 500 members), rasters aligned with the DEM, and
    footprints that overlap the reference's by at least 40 % (intersection over union)."""
    import rasterio

    code = main(["hazard", "--avaframe", str(AVAFRAME / "avaKot"), "--members", "30", "--out", str(tmp_path),
                 "--set", ZERO_VISCOUS])
    assert code == 0
    printed = capsys.readouterr().out
    assert "calibrated mu" in printed and "angle difference" in printed
    summary = json.loads((tmp_path / "summary.json").read_text())
    comp = summary["comparison"]
    assert comp["reference"]["runoutAngle"] == pytest.approx(31.03, abs=0.005)
    cal = comp["calibration"]
    assert cal["runout_angle_deg"] == pytest.approx(31.03, abs=0.1)
    assert 0.15 < cal["values"]["effects.friction.mu"] < 0.35
    assert comp["ours"]["runout_angle_deg"] == pytest.approx(31.03, abs=0.75)
    assert comp["footprint_overlap"]["jaccard"] > 0.4
    with rasterio.open(AVAFRAME / "avaKot" / "Inputs" / "avaKot.tif") as src:
        transform, shape = src.transform, src.shape
    # the DEM has no CRS: the rasters take the one of the release's relKot.prj (MGI Austria Lambert)
    crs = rasterio.crs.CRS.from_wkt((AVAFRAME / "avaKot" / "Inputs" / "REL" / "relKot.prj").read_text())
    for name in ("reach_probability", "max_pressure", "max_speed_p50", "comparison", "reference_ppr"):
        with rasterio.open(tmp_path / f"{name}.tif") as src:
            assert src.transform.almost_equals(transform, precision=1e-6) and src.shape == shape
            assert src.crs == crs
            if name == "reach_probability":
                reach = src.read(1, masked=True)
                assert reach.min() >= 0 and reach.max() == 1.0
    assert (tmp_path / "hazard_map.png").stat().st_size > 10_000
    assert np.isfinite(comp["runout_angle_difference_deg"])


@pytest.mark.parametrize("case", ["avaKot", "avaGar", "avaAlr"])
def test_example_scenes_point_at_the_shared_data(case):
    """examples/<case>.toml validate as they are (relative paths to examples/avaframe)."""
    from hz_scenes import REPO
    from runout.scene.load import load_scene

    scene = load_scene(REPO / "examples" / f"{case}.toml")
    assert scene.model == "hazard" and scene.reference.directory.endswith("NullTest")
    assert scene.calibration.parameters == ("mu",) and scene.ensemble.members == 500
