"""Real AvaFrame inputs: DEMs (ASCII corner/centre, GeoTIFF with nodata) and release shapefiles."""

from __future__ import annotations

import numpy as np
import pytest
import shapefile

from dem_terrains import Parabola, read_dem
from dem_terrains.release import rasterize_polygons, release_polygons, release_summary


def polygon_area_and_perimeter(path):
    with open(path, "rb") as shp, open(path.with_suffix(".dbf"), "rb") as dbf:
        shape = shapefile.Reader(shp=shp, dbf=dbf).shape(0)
    pts = np.array(shape.points)
    x, y = pts[:, 0], pts[:, 1]
    area = 0.5 * abs(np.dot(x[:-1], y[1:]) - np.dot(x[1:], y[:-1]))
    perimeter = np.hypot(np.diff(x), np.diff(y)).sum()
    return area, perimeter


def test_avakot_dem_and_release(avaframe_dir):
    inputs = avaframe_dir / "avaKot" / "Inputs"
    terrain = read_dem(inputs / "avaKot.tif")
    dx = 4.997688906601
    assert terrain.shape == (517, 439) and terrain.cell_size_m == pytest.approx(dx, rel=1e-12)
    assert tuple(float(v) for v in terrain.grid.xy_of_lower_left) == pytest.approx(
        (176973.437998359208 + dx / 2, 376237.836376162944 + dx / 2), abs=1e-6)
    z = terrain.elevation[~terrain.nodata_mask]
    assert 1052.0 < z.min() < 1053.0 and 2206.0 < z.max() < 2208.0
    assert np.all(terrain.grid.status_at_node[terrain.nodata_mask] == terrain.grid.BC_NODE_IS_CLOSED)
    rel = inputs / "REL" / "relKot.shp"
    field = release_polygons(terrain, rel)
    assert set(np.unique(field)) == {0.0, 1.0}  # thickness attribute 1.0 m
    area, perimeter = polygon_area_and_perimeter(rel)
    released = np.count_nonzero(field) * dx**2
    assert abs(released - area) <= perimeter * dx
    s = release_summary(terrain, density_kg_m3=200.0)
    assert s.mass_kg == pytest.approx(4.328e6, rel=0.01)  # AvaFrame's initial mass (5 m grid), README table
    ent = rasterize_polygons(terrain, inputs / "ENT" / "entKot.shp", "snow__erodible_depth", "thickness")
    assert set(np.unique(ent)) == {0.0, 0.3}


def test_avagar_xllcenter_origin(avaframe_dir):
    terrain = read_dem(avaframe_dir / "avaGar" / "Inputs" / "avaGar.tif")
    assert terrain.shape == (387, 520)
    assert tuple(float(v) for v in terrain.grid.xy_of_lower_left) == pytest.approx(
        (247323.244194263, 350705.852927772), abs=1e-6)


def test_avaalr_geotiff_with_nodata(avaframe_dir):
    inputs = avaframe_dir / "avaAlr" / "Inputs"
    terrain = read_dem(inputs / "avaAlr.tif")
    assert terrain.shape == (915, 417) and terrain.cell_size_m == 5.0
    assert terrain.crs.to_epsg() == 31287
    assert terrain.nodata_mask.any() and np.all(np.isnan(terrain.elevation[terrain.nodata_mask]))
    release_polygons(terrain, inputs / "REL" / "relAlr.shp")  # ESRI .prj matches EPSG:31287
    assert release_summary(terrain).mass_kg == pytest.approx(1.056e7, rel=0.01)


def test_avaparabola_dem_matches_the_analytic_parabola(avaframe_dir):
    terrain = read_dem(avaframe_dir / "avaParabola" / "Inputs" / "DEM_PF_Topo.tif")
    surface = Parabola(xmin_m=1000.0, ymin_m=-5000.0)
    x, y = terrain.node_xy()
    np.testing.assert_allclose(terrain.elevation, surface.elevation(x, y), rtol=0, atol=5.1e-5)  # 4 decimals


def test_avakot_resampled_to_5m(avaframe_dir):
    terrain = read_dem(avaframe_dir / "avaKot" / "Inputs" / "avaKot.tif", resample_to_m=5.0)
    assert terrain.shape == (516, 438) and terrain.cell_size_m == 5.0  # AvaFrame's remeshed grid size
