"""Runout along a thalweg (AvaFrame ana3AIMEC definitions) and footprint overlap."""

import json
from pathlib import Path

import numpy as np
import pytest
from affine import Affine

from runout.analysis.aimec import cell_centres, footprint_overlap, runout_along_thalweg
from runout.analysis.thalweg import Thalweg

AVAFRAME = Path(__file__).resolve().parents[2] / "examples" / "avaframe"


def test_projection_of_points_onto_a_bent_line():
    line = Thalweg.from_points([(0, 0), (10, 0), (10, 10)])
    assert line.length_m == 20.0
    s, l, inside = line.project(np.array([5.0, 12.0, 9.0, -1.0, 10.0]), np.array([2.0, 5.0, 8.0, 0.0, 11.0]))
    assert np.allclose(s, [5.0, 15.0, 18.0, 0.0, 20.0])
    assert np.allclose(l[:3], [2.0, -2.0, 1.0])
    assert inside.tolist() == [True, True, True, False, False]
    assert np.allclose(line.point_at([15.0, 99.0]), [[10, 5], [10, 10]])


def test_runout_on_an_inclined_plane_is_exact():
    # plane z = 1000 - x tan 30 deg; a 'pressure' field above 1 kPa for 100 <= x <= 600 m
    dx = 5.0
    transform = Affine(dx, 0, 0, 0, -dx, 200)
    x, y = cell_centres(transform, (40, 200))
    field = np.where((x >= 100) & (x <= 600) & (np.abs(y - 100) < 40), 50.0, 0.0)
    field[0, 0] = np.nan
    line = Thalweg.from_points([(0, 100), (1000, 100)])
    slope = np.tan(np.radians(30))
    result = runout_along_thalweg(field, x, y, dx * dx, line, lambda px, py: 1000 - px * slope)
    assert result.s_start_m == pytest.approx(102.5) and result.s_runout_m == pytest.approx(597.5)
    assert result.runout_angle_deg == pytest.approx(30.0, abs=1e-9)
    assert result.area_above_threshold_m2 == pytest.approx(100 * 16 * 25.0)
    narrow = runout_along_thalweg(field, x, y, dx * dx, line, lambda px, py: 1000 - px * slope,
                                  domain_width_m=20)
    assert narrow.s_runout_m == pytest.approx(597.5)
    with pytest.raises(ValueError, match="no cell above"):
        runout_along_thalweg(field, x, y, dx * dx, line, lambda px, py: px * 0, threshold=60)


def test_footprint_overlap_areas():
    a = np.array([[2.0, 2.0, 0.0], [np.nan, 2.0, 0.0]])
    b = np.array([[2.0, 0.0, 2.0], [2.0, 2.0, np.nan]])
    overlap = footprint_overlap(a, b, 25.0)
    assert (overlap.both_m2, overlap.only_ours_m2, overlap.only_theirs_m2) == (50.0, 25.0, 50.0)
    assert overlap.jaccard == pytest.approx(2 / 5)
    with pytest.raises(ValueError, match="shape"):
        footprint_overlap(a, b[:, :2], 25.0)


@pytest.mark.parametrize("case, reference", [("avaKot", "avaKotNullTest"), ("avaGar", "avaGarNullTest"),
                                             ("avaAlr", "avaAlrNullTest")])
def test_reproduces_avaframe_aimec_on_reference_results(case, reference):
    """Our projection analysis of AvaFrame's own reference pressure field gives AvaFrame's runout.

    Tolerance: 5 m in s and 0.07 deg in the runout angle (projection vs curvilinear resampling);
    the area above 1 kPa is a cell count and must match exactly.
    """
    folder = AVAFRAME / case
    import rasterio
    from scipy.interpolate import RegularGridInterpolator

    ref_dir = folder / "reference" / reference
    ppr = next(ref_dir.glob("*_ppr.*"))
    with rasterio.open(ppr) as src:
        values = src.read(1).astype(float)
        transform = src.transform
    dem = next((folder / "Inputs").glob(f"{case}.*[ct]*"))
    with rasterio.open(dem) as src:
        z = src.read(1).astype(float)
        z[z == src.nodata] = np.nan
        t = src.transform
    xs = t.c + (np.arange(z.shape[1]) + 0.5) * t.a
    ys = t.f + (np.arange(z.shape[0]) + 0.5) * t.e
    interp = RegularGridInterpolator((ys[::-1], xs), z[::-1])
    x, y = cell_centres(transform, values.shape)
    line = Thalweg.from_file(folder / "Inputs" / "LINES" / "path_aimec.shp")
    result = runout_along_thalweg(values, x, y, abs(transform.a * transform.e), line,
                                  lambda px, py: interp(np.column_stack([py, px])))
    expected = json.loads((ref_dir / "aimec" / "aimec_summary.json").read_text())
    assert result.s_runout_m == pytest.approx(expected["sRunout"], abs=5.0)
    assert result.delta_s_xy_m == pytest.approx(expected["deltaSXY"], abs=5.0)
    assert result.runout_angle_deg == pytest.approx(expected["runoutAngle"], abs=0.07)
    area = {"avaKot": 116700.0, "avaGar": 280700.0, "avaAlr": 269825.0}[case]
    assert result.area_above_threshold_m2 == pytest.approx(area)
