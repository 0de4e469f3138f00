"""Fixtures of the point-mass tests (scene builders live in pm_scenes.py)."""

from __future__ import annotations

from pathlib import Path

import pytest
from pm_scenes import AVAFRAME


@pytest.fixture
def avaframe_dir() -> Path:
    """The AvaFrame test data shipped in examples/avaframe."""
    return AVAFRAME


@pytest.fixture(scope="session")
def valley_dem(tmp_path_factory) -> Path:
    """The paper's valley written as a GeoTIFF DEM (10 m cells), for the bicubic-sampler tests."""
    from dem_terrains import ParabolicValley, Terrain

    path = tmp_path_factory.mktemp("dem") / "valley.tif"
    Terrain.from_analytic(ParabolicValley(length_m=800.0, width_m=300.0)).write_geotiff(
        "topographic__elevation", path, dtype="float64")
    return path
