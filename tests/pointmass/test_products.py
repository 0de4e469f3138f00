"""``runout simulate`` (no argument: the paper's valley with its run-out zone and spreading) and its products."""

from __future__ import annotations

import json

import numpy as np
import pytest
import rasterio

from runout.cli.main import main
from runout.io.table import read_csv

SUMMARY_KEYS = ("runout_length_m", "travel_angle_deg", "max_speed_mps", "stop_time_s", "final_mass_kg",
                "final_position_m", "spread_width_m", "end_reason", "scene", "active_effects", "kernel_effects")


@pytest.fixture(scope="module")
def products(tmp_path_factory):
    cwd = tmp_path_factory.mktemp("simulate")
    import os

    old = os.getcwd()
    os.chdir(cwd)
    try:
        assert main(["simulate", "--no-progress"]) == 0                # default scene, default directory
    finally:
        os.chdir(old)
    return cwd / "runout-output"


def test_default_simulate_writes_every_product(products):
    names = {p.name for p in products.iterdir()}
    assert {"summary.json", "scene.toml", "path.csv", "paths.geojson", "max_speed.tif", "max_pressure.tif",
            "footprint.tif", "figure.png"} <= names
    summary = json.loads((products / "summary.json").read_text())
    for key in SUMMARY_KEYS:
        assert key in summary
    assert summary["scene"]["model"] == "pointmass" and summary["scene_source"] == "embedded:valley_runout"
    assert summary["active_effects"] == summary["kernel_effects"]
    assert len(summary["final_position_m"]) == 3
    assert (products / "figure.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_path_table_and_geojson(products):
    header, rows = read_csv(products / "path.csv")
    assert header[:9] == ["t_s", "point_id", "parent_id", "x_m", "y_m", "z_m", "s_m", "speed_mps", "mass_kg"]
    first = dict(zip(header, rows[0]))
    assert first["point_id"] == "0" and first["parent_id"] == "-1" and float(first["t_s"]) == 0.0
    assert float(first["x_m"]) == pytest.approx(40.0) and float(first["y_m"]) == pytest.approx(150.0)
    ids = np.array([int(r[1]) for r in rows])
    geo = json.loads((products / "paths.geojson").read_text())
    assert geo["type"] == "FeatureCollection"
    assert len(geo["features"]) == len(np.unique(ids))
    main_feature = geo["features"][0]
    assert main_feature["properties"]["role"] == "main"
    assert len(main_feature["geometry"]["coordinates"]) == int((ids == 0).sum())
    assert main_feature["properties"]["end_reason"] == "stopped"      # the default shows a complete runout
    summary = json.loads((products / "summary.json").read_text())
    last_main = [r for r in rows if r[1] == "0"][-1]
    assert float(last_main[header.index("s_horizontal_m")]) == pytest.approx(summary["runout_length_m"])


def test_geotiffs_overlay_the_terrain_grid(products):
    from dem_terrains import ParabolicValley, Terrain

    terrain = Terrain.from_analytic(ParabolicValley(runout_length_m=300.0))
    summary = json.loads((products / "summary.json").read_text())
    with rasterio.open(products / "max_speed.tif") as src:
        speed = src.read(1, masked=True)
        assert src.transform == terrain.transform and src.shape == terrain.shape
    with rasterio.open(products / "max_pressure.tif") as src:
        pressure = src.read(1, masked=True)
    with rasterio.open(products / "footprint.tif") as src:
        footprint = src.read(1)
        assert src.dtypes[0] == "uint8"
    assert set(np.unique(footprint)) == {0, 1}
    assert (footprint == 1).sum() * 100.0 == pytest.approx(summary["footprint_area_m2"])
    assert np.array_equal(~speed.mask, footprint == 1)
    # kPa = rho V^2 / 1000 with the scene's flow density (float32 rasters)
    np.testing.assert_allclose(pressure.compressed(), 200.0 * speed.compressed().astype(float) ** 2 / 1000.0,
                               rtol=1e-5)
    assert float(speed.max()) == pytest.approx(summary["max_speed_any_point_mps"], rel=1e-3)
    assert float(pressure.max()) == pytest.approx(summary["max_pressure_kpa"], rel=1e-5)
    # the path runs down the thalweg (row of y = 150 m): every node on it from the release to the stop
    row = 31 - 1 - 15
    stop_col = int((40.0 + summary["runout_length_m"]) // 10.0)
    assert footprint[row, 4:stop_col].all() and not footprint[row, stop_col + 2:].any()
