"""The AvaFrame cases as they are (shipped in examples/avaframe): scene building and a calibrated avaKot run.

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
    assert kot["hazard"]["thalweg"].endswith("path_aimec.shp")
    # default target: the alpha-beta point of pathAB below the split point, never the reference
    cal = kot["calibration"]
    assert cal["target"] == "alphabeta" and cal["ab_path"].endswith("pathAB.shp")
    assert cal["ab_split_point"].endswith("splitPoint.shp")
    assert avaframe_scene(AVAFRAME / "avaKot", calibrate="volume_class")["calibration"]["target"] == "volume_class"
    assert kot["ensemble"]["vary"]["release.thickness_m"]["distribution"] == "normal"  # relKot has no ci95
    gar = avaframe_scene(AVAFRAME / "avaGar")
    assert gar["release"]["path"].endswith("relGar.shp")   # of three: the reference's releaseScenario
    assert gar["effects"]["turbulent_drag"]["flow_height_m"] == 1.2   # relGar's thickness attribute
    alr = avaframe_scene(AVAFRAME / "avaAlr", release="relAlr")
    assert alr["terrain"]["path"].endswith("avaAlr.tif")
    assert alr["ensemble"]["vary"]["release.thickness_m"]["distribution"] == "ci95"   # relAlr: ci95 = 0.3


def test_non_null_references_are_compared_only_when_named():
    """avaParabola has only a forest-resistance run, avaHelixChannel an entrainment run: the scene built
    from the directory has no reference unless it is named, and then the study's notes warn."""
    from runout.analysis.reference import non_null_warning, read_reference

    for case in ("avaParabola", "avaHelixChannel"):
        assert "reference" not in avaframe_scene(AVAFRAME / case)
    named = avaframe_scene(AVAFRAME / "avaParabola", reference="avaParabolaResTest")
    ref = read_reference(named["reference"]["directory"])
    assert ref.sim_type == "res" and not ref.is_null_test and ref.volume_class == "L"
    assert non_null_warning(ref).startswith("WARNING: reference avaParabolaResTest is a res simulation")
    kot = read_reference(AVAFRAME / "avaKot" / "reference" / "avaKotNullTest")
    assert kot.sim_type == "null" and kot.is_null_test and non_null_warning(kot) is None


def test_avakot_predicted_from_alpha_beta_and_rasters(tmp_path, capsys):
    """avaKot from its directory with the default target: mu calibrated to the runout angle of the
    alpha-beta point (not to the reference: no fitted note), the main path within 0.1 deg of that target,
    a 30-member ensemble whose footprint overlaps the reference's (IoU > 0.4), rasters aligned with the
    DEM."""
    import rasterio

    from runout.hazard.calibrate import FITTED_NOTE

    code = main(["hazard", "--avaframe", str(AVAFRAME / "avaKot"), "--members", "30", "--out", str(tmp_path),
                 "--set", ZERO_VISCOUS])
    assert code == 0
    printed = capsys.readouterr().out
    assert "mu from: alpha-beta" in printed and FITTED_NOTE not in printed
    summary = json.loads((tmp_path / "summary.json").read_text())
    comp = summary["comparison"]
    assert comp["notes"] == []
    assert comp["reference"]["runoutAngle"] == pytest.approx(31.03, abs=0.005)
    cal = comp["calibration"]
    ab = cal["source"]["alphabeta"]
    assert cal["source"]["target"] == "alphabeta" and ab["profile"] == "ABKot"
    assert cal["target_runout_angle_deg"] == pytest.approx(ab["runout_angle_deg"])
    assert cal["runout_angle_deg"] == pytest.approx(ab["runout_angle_deg"], abs=0.1)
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
    assert scene.calibration.target == "alphabeta"
