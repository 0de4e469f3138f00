"""Release areas: points, rectangles, polygons (shapefile and GeoJSON), summary, bad input."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import shapefile
from affine import Affine
from rasterio.crs import CRS

from dem_terrains import Flat, InclinedPlane, Terrain, read_dem
from dem_terrains.release import (
    rasterize_polygons,
    release_point,
    release_polygons,
    release_rectangle,
    release_summary,
)
from runout.errors import InputError

DX = 5.0
ESRI_MGI_LAMBERT = (
    'PROJCS["MGI_Austria_Lambert",GEOGCS["GCS_MGI",DATUM["D_MGI",SPHEROID["Bessel_1841",6377397.155,'
    '299.1528128]],PRIMEM["Greenwich",0.0],UNIT["Degree",0.0174532925199433]],PROJECTION['
    '"Lambert_Conformal_Conic"],PARAMETER["False_Easting",400000.0],PARAMETER["False_Northing",400000.0],'
    'PARAMETER["Central_Meridian",13.3333333333333],PARAMETER["Standard_Parallel_1",49.0],'
    'PARAMETER["Standard_Parallel_2",46.0],PARAMETER["Latitude_Of_Origin",47.5],UNIT["Meter",1.0]]')


@pytest.fixture
def flat():
    return Terrain.from_analytic(Flat(length_m=1000, width_m=500, spacing_m=DX, z_m=100.0))


def rotated_rectangle(cx, cy, length, width, angle_deg):
    """Corners of a rotated rectangle, clockwise, closed."""
    a = math.radians(angle_deg)
    u, v = np.array([math.cos(a), math.sin(a)]), np.array([-math.sin(a), math.cos(a)])
    c = np.array([cx, cy])
    corners = [c - u * length / 2 - v * width / 2, c - u * length / 2 + v * width / 2,
               c + u * length / 2 + v * width / 2, c + u * length / 2 - v * width / 2]
    ring = [tuple(map(float, p)) for p in corners]
    return ring + [ring[0]]


def shoelace(ring):
    x, y = np.array(ring).T
    return 0.5 * abs(np.dot(x[:-1], y[1:]) - np.dot(x[1:], y[:-1]))


RECT = rotated_rectangle(400.0, 250.0, 200.0, 80.0, 30.0)
OUTER = [(601.3, 101.7), (601.3, 401.7), (901.3, 401.7), (901.3, 101.7), (601.3, 101.7)]   # clockwise
HOLE = [(701.3, 201.7), (801.3, 201.7), (801.3, 301.7), (701.3, 301.7), (701.3, 201.7)]    # counter-cw
RECT_AREA, RING_AREA = 200.0 * 80.0, 300.0**2 - 100.0**2
RECT_PERIMETER, RING_PERIMETER = 2 * (200.0 + 80.0), 4 * 300.0 + 4 * 100.0


def geojson(path, features, crs=None):
    doc = {"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": props, "geometry": geom} for geom, props in features]}
    if crs:
        doc["crs"] = {"type": "name", "properties": {"name": crs}}
    path.write_text(json.dumps(doc))
    return path


def check_polygons(terrain, field):
    x, y = terrain.node_xy()
    in_rect = field == 1.5
    in_ring = field == 2.0
    assert abs(in_rect.sum() * DX**2 - RECT_AREA) <= RECT_PERIMETER * DX
    assert abs(in_ring.sum() * DX**2 - RING_AREA) <= RING_PERIMETER * DX
    assert set(np.unique(field)) == {0.0, 1.5, 2.0}
    hole_centre = np.argmin((x - 751.3) ** 2 + (y - 251.7) ** 2)
    wall = np.argmin((x - 650.0) ** 2 + (y - 250.0) ** 2)
    assert field[hole_centre] == 0.0 and field[wall] == 2.0


def test_shapefile_rotated_rectangle_and_polygon_with_hole(tmp_path, flat, write_shapefile):
    path = write_shapefile(tmp_path / "rel.shp", [[RECT], [OUTER, HOLE]], [{"thickness": 1.5},
                                                                          {"thickness": 2.0}])
    field = release_polygons(flat, path)
    assert field is flat.grid.at_node["snow__release_depth"]
    check_polygons(flat, field)
    assert shoelace(RECT) == pytest.approx(RECT_AREA)


def test_geojson_rotated_rectangle_polygon_with_hole_and_multipolygon(tmp_path, flat):
    path = geojson(tmp_path / "rel.geojson", [
        ({"type": "Polygon", "coordinates": [RECT]}, {"thickness": 1.5}),
        ({"type": "MultiPolygon", "coordinates": [[OUTER, HOLE]]}, {"thickness": 2.0}),
    ])
    check_polygons(flat, release_polygons(flat, path))


def test_multipolygon_shapefile_and_override(tmp_path, flat, write_shapefile):
    a = [(100.0, 100.0), (100.0, 150.0), (150.0, 150.0), (150.0, 100.0), (100.0, 100.0)]
    b = [(300.0, 100.0), (300.0, 150.0), (350.0, 150.0), (350.0, 100.0), (300.0, 100.0)]
    path = write_shapefile(tmp_path / "multi.shp", [[a, b]], [{"thickness": 0.7}])
    field = release_polygons(flat, path)
    assert 2 * 9 * 9 <= np.count_nonzero(field == 0.7) <= 2 * 11 * 11
    field = release_polygons(flat, path, thickness_m=3.0)
    assert set(np.unique(field)) == {0.0, 3.0}


def test_rasterize_polygons_generic_field(tmp_path, flat, write_shapefile):
    path = write_shapefile(tmp_path / "ent.shp", [[OUTER]], [{"thickness": 0.3}])
    depth = rasterize_polygons(flat, path, "snow__erodible_depth", "thickness")
    assert depth is flat.grid.at_node["snow__erodible_depth"]
    assert abs(np.count_nonzero(depth == 0.3) * DX**2 - 300.0**2) <= 1200.0 * DX
    depth = rasterize_polygons(flat, path, "snow__erodible_depth", "thickness", value=0.5)
    assert depth.max() == 0.5


def test_missing_attribute_is_an_error(tmp_path, flat, write_shapefile):
    path = write_shapefile(tmp_path / "noattr.shp", [[RECT]], [{"depth": 1.0}])
    with pytest.raises(InputError) as info:
        release_polygons(flat, path)
    assert "noattr.shp" in str(info.value) and "attribute 'thickness' is missing" in str(info.value)
    assert release_polygons(flat, path, thickness_m=1.0).max() == 1.0
    assert release_polygons(flat, path, attribute="DEPTH").max() == 1.0  # case-insensitive


def test_empty_attribute_value_is_an_error(tmp_path, flat, write_shapefile):
    path = write_shapefile(tmp_path / "empty.shp", [[RECT], [OUTER]], [{"thickness": 1.0}, {"thickness": None}])
    with pytest.raises(InputError, match=r"empty\.shp: record 1 has thickness=None"):
        release_polygons(flat, path)


def test_release_outside_the_grid_is_an_error(tmp_path, flat, write_shapefile):
    far = [(5000.0, 5000.0), (5000.0, 5100.0), (5100.0, 5100.0), (5100.0, 5000.0), (5000.0, 5000.0)]
    path = write_shapefile(tmp_path / "far.shp", [[far]], [{"thickness": 1.0}])
    with pytest.raises(InputError, match=r"far\.shp covers no valid node of terrain 'flat'"):
        release_polygons(flat, path)
    with pytest.raises(InputError, match="covers no valid node"):
        release_rectangle(flat, 2000, 2100, 0, 100, 1.0)
    with pytest.raises(InputError, match=r"point \(-100, 0\) m is outside"):
        release_point(flat, -100.0, 0.0, 1.0)
    with pytest.raises(InputError, match="covers no valid node"):
        release_point(flat, -100.0, 0.0, 1.0, radius_m=50.0)


def test_non_polygon_shapefile_and_bad_files(tmp_path, flat, write_shapefile):
    path = write_shapefile(tmp_path / "pts.shp", [(10.0, 10.0)], [{"thickness": 1.0}],
                           shape_type=shapefile.POINT)
    with pytest.raises(InputError, match=r"pts\.shp: shape type POINT is not allowed"):
        release_polygons(flat, path)
    with pytest.raises(InputError, match=r"suffix '\.kml' is not allowed"):
        release_polygons(flat, tmp_path / "x.kml")
    with pytest.raises(InputError, match=r"nothere\.shp does not exist"):
        release_polygons(flat, tmp_path / "nothere.shp")
    (tmp_path / "bad.geojson").write_text("{not json")
    with pytest.raises(InputError, match=r"bad\.geojson cannot be read"):
        release_polygons(flat, tmp_path / "bad.geojson")
    line = geojson(tmp_path / "line.geojson", [({"type": "LineString", "coordinates": [[0, 0], [1, 1]]}, {})])
    with pytest.raises(InputError, match="geometry type 'LineString'"):
        release_polygons(flat, line)


@pytest.fixture
def georeferenced(tmp_path, write_tif):
    t = Affine(DX, 0.0, 250000.0, 0.0, -DX, 380500.0)
    return read_dem(write_tif(tmp_path / "dem.tif", np.full((100, 200), 1500.0), t))


def test_crs_of_prj_and_geojson_is_checked(tmp_path, georeferenced, write_shapefile):
    ring = [(250100.0, 380100.0), (250100.0, 380200.0), (250200.0, 380200.0), (250200.0, 380100.0),
            (250100.0, 380100.0)]
    same = write_shapefile(tmp_path / "same.shp", [[ring]], [{"thickness": 1.0}], prj=ESRI_MGI_LAMBERT)
    assert np.count_nonzero(release_polygons(georeferenced, same)) > 300
    none = write_shapefile(tmp_path / "none.shp", [[ring]], [{"thickness": 1.0}])
    assert np.count_nonzero(release_polygons(georeferenced, none)) > 300
    other = write_shapefile(tmp_path / "other.shp", [[ring]], [{"thickness": 1.0}],
                            prj=CRS.from_epsg(4326).to_wkt())
    with pytest.raises(InputError) as info:
        release_polygons(georeferenced, other)
    assert "other.shp" in str(info.value) and "differs from the CRS 'EPSG:31287'" in str(info.value)
    gj = geojson(tmp_path / "other.geojson", [({"type": "Polygon", "coordinates": [ring]}, {"thickness": 1})],
                 crs="urn:ogc:def:crs:EPSG::32633")
    with pytest.raises(InputError, match="differs from the CRS"):
        release_polygons(georeferenced, gj)
    gj = geojson(tmp_path / "same.geojson", [({"type": "Polygon", "coordinates": [ring]}, {"thickness": 1})],
                 crs="urn:ogc:def:crs:EPSG::31287")
    assert np.count_nonzero(release_polygons(georeferenced, gj)) > 300


def test_release_point_rectangle_and_nodata(flat):
    field = release_point(flat, 102.0, 48.0, 2.0)
    assert np.count_nonzero(field) == 1 and field[np.argmax(field)] == 2.0
    x, y = flat.node_xy()
    assert (x[np.argmax(field)], y[np.argmax(field)]) == (100.0, 50.0)
    field = release_point(flat, 500.0, 250.0, 1.0, radius_m=20.0)
    assert np.count_nonzero(field == 1.0) == 49  # nodes within 20 m on a 5 m grid (Gauss circle N(4) = 49)
    field = release_rectangle(flat, 700.0, 720.0, 10.0, 30.0, 0.5)
    # 5 x 5 nodes on the 20 m x 20 m rectangle's edges and inside, by the share of their 5 m cells:
    # 3 x 3 whole, 12 half and 4 quarter cells = 16 cells = 400 m^2, the rectangle's area
    here = x >= 690.0   # away from the point releases above
    assert np.count_nonzero(field[here]) == 25 and np.count_nonzero(field[here] == 0.5) == 9
    assert np.count_nonzero(field[here] == 0.25) == 12 and np.count_nonzero(field[here] == 0.125) == 4
    cover = flat.grid.at_node["snow__release_cover"]
    assert cover[here].sum() * flat.cell_size_m ** 2 == pytest.approx(400.0, rel=1e-12)


@pytest.mark.parametrize("x0, x1, area, cx", [(20.0, 60.0, 1600.0, 40.0), (22.0, 58.0, 36.0 * 40.0, 40.0),
                                              (20.0, 23.0, 120.0, 20.0)])   # the last one: one node wide
def test_a_rectangle_covers_its_own_area_and_centre(x0, x1, area, cx):
    """A 40 m x 40 m rectangle on a 10 m grid covers 1600 m^2 (counting the nodes on both edges gave
    2500 m^2); rectangles off the nodes and narrower than a cell too; the centroid is the rectangle's centre
    (to within the nodes: a rectangle inside one node's cell releases at that node)."""
    terrain = Terrain.from_analytic(InclinedPlane(length_m=200, width_m=200, slope_deg=30, spacing_m=10.0))
    release_rectangle(terrain, x0, x1, -20.0, 20.0, 1.0)
    s = release_summary(terrain)
    assert s.area_m2 == pytest.approx(area, rel=1e-12)
    assert s.volume_m3 == pytest.approx(area / math.cos(math.radians(30.0)), rel=1e-12)
    assert (s.centroid_x_m, s.centroid_y_m) == pytest.approx((cx, 0.0), abs=1e-9)


def test_nodata_nodes_are_never_released(tmp_path, write_tif):
    data = np.full((10, 10), 50.0)
    data[:, :5] = -9999.0  # west half nodata
    terrain = read_dem(write_tif(tmp_path / "half.tif", data, Affine(1.0, 0, 0, 0, -1.0, 10.0), nodata=-9999.0))
    field = release_rectangle(terrain, 0.0, 10.0, 0.0, 10.0, 1.0)
    assert np.count_nonzero(field) == 50 and not np.any(field[terrain.nodata_mask])
    with pytest.raises(InputError, match="covers no valid node"):
        release_rectangle(terrain, 0.0, 4.0, 0.0, 10.0, 1.0)


def test_summary_accounts_for_slope_normal_thickness():
    terrain = Terrain.from_analytic(InclinedPlane(length_m=500, width_m=200, slope_deg=35, spacing_m=DX))
    release_rectangle(terrain, 100.0, 200.0, -50.0, 50.0, 1.2)
    s = release_summary(terrain, density_kg_m3=250.0)
    assert s.node_count == 21 * 21 and s.area_m2 == pytest.approx(100.0 * 100.0)
    assert s.volume_m3 == pytest.approx(s.area_m2 * 1.2 / math.cos(math.radians(35.0)), rel=1e-12)
    assert s.mass_kg == pytest.approx(250.0 * s.volume_m3)
    assert (s.centroid_x_m, s.centroid_y_m) == pytest.approx((150.0, 0.0), abs=1e-9)
    assert s.max_thickness_m == 1.2


def test_summary_falls_back_to_finite_differences_next_to_nodata(tmp_path, write_tif):
    cols = np.arange(10)
    data = np.tile(100.0 - 0.5 * cols, (10, 1)).astype(float)  # z = 100 - 0.5 * col -> slope 0.5 / 1 m
    data[4, 4] = -9999.0
    terrain = read_dem(write_tif(tmp_path / "fd.tif", data, Affine(1.0, 0, 0, 0, -1.0, 10.0), nodata=-9999.0,
                                 dtype="float64"))
    release_rectangle(terrain, 0.0, 10.0, 0.0, 10.0, 1.0)
    s = release_summary(terrain)
    assert s.node_count == 99
    assert s.volume_m3 == pytest.approx(99 * math.sqrt(1.25), rel=1e-12)


def test_summary_bad_input(flat):
    flat.grid.add_zeros("snow__release_depth", at="node")
    with pytest.raises(InputError, match="no node with thickness > 0"):
        release_summary(flat)
    release_point(flat, 10.0, 10.0, 1.0)
    with pytest.raises(InputError, match="density_kg_m3=0"):
        release_summary(flat, density_kg_m3=0)
    with pytest.raises(InputError, match="'nope' is not a node field"):
        release_summary(flat, field="nope")


@pytest.mark.parametrize("call, words", [
    (lambda t: release_rectangle(t, 10, 5, 0, 10, 1.0), ["xmin_m=10 must be < xmax_m=5"]),
    (lambda t: release_rectangle(t, 0, 10, 0, 10, -1.0), ["thickness_m=-1.0", ">= 0"]),
    (lambda t: release_point(t, 0, 0, 1.0, radius_m=0.0), ["radius_m=0.0", "> 0"]),
    (lambda t: release_point(t, float("inf"), 0, 1.0), ["x_m=inf"]),
])
def test_bad_release_arguments(flat, call, words):
    with pytest.raises(InputError) as info:
        call(flat)
    for word in words:
        assert word in str(info.value)


def test_corrupt_or_incomplete_shapefile(tmp_path, flat, write_shapefile):
    path = write_shapefile(tmp_path / "c.shp", [[RECT]], [{"thickness": 1.0}])
    path.with_suffix(".dbf").unlink()
    with pytest.raises(InputError, match=r"c\.shp: the attribute table c\.dbf is missing"):
        release_polygons(flat, path)
    junk = tmp_path / "junk.shp"
    junk.write_bytes(b"\x00" * 10)
    (tmp_path / "junk.dbf").write_bytes(b"\x00" * 10)
    with pytest.raises(InputError, match=r"junk\.shp cannot be read"):
        release_polygons(flat, junk)
    bad_prj = write_shapefile(tmp_path / "p.shp", [[RECT]], [{"thickness": 1.0}], prj="NOT A WKT")
    with pytest.raises(InputError, match=r"p\.prj cannot be parsed"):
        release_polygons(flat, bad_prj)
