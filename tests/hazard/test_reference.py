"""Reading an AvaFrame reference directory and resampling its rasters onto our grid."""

import json

import numpy as np
import pytest
import rasterio
from affine import Affine

from hz_scenes import write_parabola_dem
from runout.errors import InputError
from runout.analysis.reference import read_reference, resample_to_terrain


def _write(path, data, transform, crs="EPSG:31287"):
    with rasterio.open(path, "w", driver="GTiff", height=data.shape[0], width=data.shape[1], count=1,
                       dtype="float64", crs=crs, transform=transform, nodata=-9999.0) as dst:
        dst.write(data, 1)


def test_reference_directory_and_resampling(tmp_path):
    from runout import load_dem

    terrain = load_dem(write_parabola_dem(tmp_path / "dem.tif"))
    ref = tmp_path / "ref"
    (ref / "aimec").mkdir(parents=True)
    rng = np.random.default_rng(3)
    nrows, ncols = terrain.shape
    values = rng.random((nrows, ncols)) * 10
    _write(ref / "rel_x_ppr.tif", values, terrain.transform)
    (ref / "aimec" / "aimec_summary.json").write_text(json.dumps({"runoutAngle": 30.5, "sRunout": 900.0}))
    (ref / "case_desDict.json").write_text(json.dumps({"Simulation Parameters": {"Avalanche run time [s]": "88.5"}}))
    (ref / "case_com1DFACfg.ini").write_text("[GENERAL]\nsimTypeList = null\n[INPUT]\nreleaseScenario = relX\n")
    r = read_reference(ref)
    assert r.runout_angle_deg == 30.5 and r.run_time_s == 88.5 and r.release_scenario == "relX"
    assert r.pfv_path is None
    # no pfv raster, no pfvFieldMax: the max speed follows from the peak pressure, V = sqrt(1000 p / rho)
    assert r.max_speed_mps(200.0) == pytest.approx(np.sqrt(1000 * values.max() / 200.0))
    # same grid: nearest resampling is the identity (rows flipped to Landlab's node order)
    on_nodes = resample_to_terrain(r.ppr_path, terrain, "nearest")
    assert np.array_equal(terrain.to_raster(on_nodes), values)
    # a grid shifted by a quarter cell: nearest takes the covering cell, bilinear the linear blend
    dx = terrain.cell_size_m
    t = terrain.transform
    shifted = Affine(dx, 0.0, t.c + 0.25 * dx, 0.0, -dx, t.f)
    ramp = np.tile(np.arange(ncols, dtype=float), (nrows, 1))
    _write(ref / "rel_x_ppr.tif", ramp, shifted)
    near = terrain.to_raster(resample_to_terrain(r.ppr_path, terrain, "nearest"))
    lin = terrain.to_raster(resample_to_terrain(r.ppr_path, terrain, "bilinear"))
    inner = slice(2, -2)
    assert np.array_equal(near[:, inner], ramp[:, inner])   # node k (centre k + 1/2) lies in shifted cell k
    assert np.allclose(lin[:, inner], ramp[:, inner] - 0.25, atol=1e-9)
    with pytest.raises(InputError, match="resampling 'cubic'"):
        resample_to_terrain(r.ppr_path, terrain, "cubic")


def test_reference_errors_are_one_line(tmp_path):
    with pytest.raises(InputError, match="not a directory"):
        read_reference(tmp_path / "missing")
    with pytest.raises(InputError, match=r"no \*_ppr\.\* raster"):
        read_reference(tmp_path)
