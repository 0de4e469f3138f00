"""Coordinates: geographic DEMs are refused; a DEM without CRS takes a .prj beside it or beside its
release; the GeoTIFFs the project writes carry band descriptions and units."""

from pathlib import Path

import numpy as np
import rasterio
from affine import Affine
from rasterio.crs import CRS

from cli_helpers import one_line, tree

AVAKOT = Path(__file__).resolve().parents[2] / "examples" / "avaframe" / "avaKot" / "Inputs"
MGI_LAMBERT = CRS.from_wkt((AVAKOT / "REL" / "relKot.prj").read_text())


def write_dem(path, crs, cell=10.0, x0=1000.0, y0=5000.0):
    """A 20 x 30 plane sloping 30 degrees down x (north-up GeoTIFF)."""
    cols, rows = 30, 20
    z = np.tile(np.tan(np.radians(30.0)) * cell * (cols - 1 - np.arange(cols)), (rows, 1))
    with rasterio.open(path, "w", driver="GTiff", height=rows, width=cols, count=1, dtype="float64",
                       crs=crs, transform=Affine(cell, 0.0, x0, 0.0, -cell, y0 + rows * cell)) as dst:
        dst.write(z, 1)
    return path


def terrain_scene(path, dem, release=None):
    text = f'model = "terrain"\n[terrain]\nkind = "dem"\npath = "{dem}"\n'
    if release is not None:
        text += f'[release]\nkind = "polygons"\npath = "{release}"\n'
    path.write_text(text + "[output]\nfigures = false\n")
    return path


def test_a_geographic_dem_is_refused_with_a_hint(cli, tmp_path):
    dem = write_dem(tmp_path / "wgs84.tif", CRS.from_epsg(4326), cell=1e-4, x0=11.0, y0=47.0)
    scene = terrain_scene(tmp_path / "s.toml", dem)
    before = tree(tmp_path)
    code, _, err = cli("simulate", scene, "--out", tmp_path / "out")
    line = one_line(err)
    assert code == 2 and "EPSG:4326 is geographic" in line and "reproject" in line
    assert tree(tmp_path) == before


def test_a_dem_without_crs_takes_its_prj(cli, tmp_path):
    dem = write_dem(tmp_path / "plane.tif", None)
    (tmp_path / "plane.prj").write_text(MGI_LAMBERT.to_wkt())
    code, _, err = cli("simulate", terrain_scene(tmp_path / "s.toml", dem), "--out", tmp_path / "out")
    assert code == 0, err
    with rasterio.open(tmp_path / "out" / "elevation.tif") as src:
        assert src.crs == MGI_LAMBERT


def test_avakot_outputs_carry_the_crs_of_the_release_prj(cli, tmp_path):
    """avaKot's DEM has no CRS; its release relKot.prj is MGI Austria Lambert: every raster gets it."""
    scene = terrain_scene(tmp_path / "s.toml", AVAKOT / "avaKot.tif", AVAKOT / "REL" / "relKot.shp")
    code, _, err = cli("simulate", scene, "--out", tmp_path / "out")
    assert code == 0, err
    for name, description in (("elevation.tif", "topographic__elevation"),
                              ("release_depth.tif", "snow__release_depth")):
        with rasterio.open(tmp_path / "out" / name) as src:
            assert src.crs == MGI_LAMBERT
            assert src.descriptions == (description,) and src.units == ("m",)


def test_geotiffs_of_a_point_mass_run_have_descriptions_and_units(tmp_path):
    from dem_terrains import InclinedPlane, Terrain

    terrain = Terrain.from_analytic(InclinedPlane(length_m=100.0, width_m=50.0), spacing_m=10.0)
    path = terrain.write_geotiff(np.ones(terrain.grid.number_of_nodes), tmp_path / "max_speed.tif",
                                 description="avalanche__max_speed", units="m/s")
    with rasterio.open(path) as src:
        assert src.descriptions == ("avalanche__max_speed",) and src.units == ("m/s",)
    plain = terrain.write_geotiff(np.ones(terrain.grid.number_of_nodes), tmp_path / "other.tif")
    with rasterio.open(plain) as src:
        assert src.descriptions == ("other",)
