"""Release regions of the point mass (tests on the synthetic parabola DEM): one point per region, the
speed of the snow leaving the release nodes, and ana3AIMEC's start convention."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapefile
from hz_scenes import (
    DX,
    X0_MAP,
    Y0_MAP,
    G,
    hazard_scene,
    parabola_z,
    write_parabola_dem,
)

from runout.scene.load import validate


@pytest.fixture(scope="module")
def dem(tmp_path_factory):
    return write_parabola_dem(tmp_path_factory.mktemp("dem") / "parabola.tif")


def _rectangles(path, boxes):
    with shapefile.Writer(str(path), shapeType=shapefile.POLYGON) as w:
        w.field("thickness", "N", decimal=2)
        for x0, x1, y0, y1 in boxes:
            w.poly([[(X0_MAP + x0, Y0_MAP + y0), (X0_MAP + x0, Y0_MAP + y1), (X0_MAP + x1, Y0_MAP + y1),
                     (X0_MAP + x1, Y0_MAP + y0), (X0_MAP + x0, Y0_MAP + y0)]])
            w.record(1.0)
    return str(path) + ".shp"


def _setup(dem, rel, mu=0.4, width=20.0):
    from runout.hazard.evaluate import HazardSetup

    data = hazard_scene(dem, mu=mu)
    data["release"] = {"kind": "polygons", "path": rel}
    data["hazard"]["footprint_width_m"] = width
    return HazardSetup(validate(data))


def test_two_releases_start_two_points(dem, tmp_path):
    """Two rectangles 160 m apart across the axis: two regions of equal mass, each point starts at its
    own centroid and runs down its own side; the axis between them (where one point at the combined
    centroid would run) is not reached."""
    rel = _rectangles(tmp_path / "two", [(40, 90, 60, 100), (40, 90, -100, -60)])
    setup = _setup(dem, rel)
    assert len(setup.regions) == 2 and setup.points_per_member == 2
    fr = sorted(r.mass_fraction for r in setup.regions)
    assert fr == pytest.approx([0.5, 0.5], abs=1e-9)
    ys = sorted(r.y_m - Y0_MAP for r in setup.regions)
    assert ys == pytest.approx([-80.0, 80.0], abs=DX)
    ev = setup.evaluate([{}, {"effects.friction.mu": 0.45}])
    x, y = setup.terrain.node_xy()
    for m in range(2):
        nodes, _ = ev.results.visits(m)
        at = np.abs(x[nodes] - (X0_MAP + 400.0)) < 0.5 * DX
        assert np.any(at & (np.abs(y[nodes] - Y0_MAP - 80.0) < DX))
        assert np.any(at & (np.abs(y[nodes] - Y0_MAP + 80.0) < DX))
        assert not np.any(at & (np.abs(y[nodes] - Y0_MAP) < 30.0))
    assert ev.results.size == 2


def test_release_nodes_carry_the_speed_of_the_snow_leaving_them(dem, tmp_path):
    """One rectangle x 40-90 m: every release node exceeds 1 kPa; the nodes of its top row have
    V^2 = 2 g dx (tan theta_r - mu) (energy line from the upper edge over one cell); tan theta_r is the
    mean slope of the parabola over the release; the field starts at the release top under ana3AIMEC's
    convention (the nodes above the threshold alone), within a cell."""
    rel = _rectangles(tmp_path / "one", [(40, 90, -40, 40)])
    mu = 0.4
    setup = _setup(dem, rel, mu=mu)
    (reg,) = setup.regions
    x, _ = setup.terrain.node_xy()
    u = x[reg.nodes] - X0_MAP
    du = 0.01
    exact = float(np.mean((parabola_z(u - du) - parabola_z(u + du)) / (2 * du)))
    assert reg.tan_slope == pytest.approx(exact, rel=1e-3)
    assert reg.fall_x == pytest.approx(1.0, abs=1e-9)
    ev = setup.evaluate([{}])
    nodes, speeds = ev.results.visits(0)
    on_rel = np.isin(nodes, reg.nodes)
    assert on_rel.sum() == reg.nodes.size
    assert np.all(setup.pressure(speeds[on_rel]) > setup.threshold_kpa)
    top = reg.nodes[u == u.min()]
    v_top = speeds[np.isin(nodes, top)]
    assert v_top == pytest.approx(np.full(top.size, math.sqrt(2 * G * DX * (reg.tan_slope - mu))), rel=1e-12)
    hit = nodes[setup.pressure(speeds) > setup.threshold_kpa]
    run = setup.frame.runout(hit)
    assert run.s_start_m == float(u.min())    # the thalweg runs along the axis from u = 0: s = u
    assert ev.figures["s_start_m"][0] == run.s_start_m


def test_speeds_above_the_physical_bounds_are_capped(dem, tmp_path):
    """A visit faster than energy allows (V² > 2 g (z0 - z)) or than the frictionless terminal speed on a
    vertical face (sqrt(g / c) for the drag c V²) is capped to the bound; slower visits are kept."""
    from runout.pointmass import layout as L
    from runout.pointmass.model import MemberResults

    c = 0.004                                              # terminal speed on a vertical face 49.5 m/s
    rel = _rectangles(tmp_path / "b", [(40, 90, -40, 40)])
    setup = _setup(dem, rel)
    setup.pm = setup.pm.with_values({"effects.turbulent_drag.c_per_unit_mass_per_m": c})
    x, y = setup.terrain.node_xy()
    z = np.asarray(setup.terrain.grid.at_node["topographic__elevation"], float)
    on_axis = np.flatnonzero(np.abs(y - Y0_MAP) < 0.5 * DX)
    a, b, d = (on_axis[np.argmin(np.abs(x[on_axis] - X0_MAP - u))] for u in (100.0, 300.0, 800.0))
    z0 = float(z[a]) + 10.0                                 # the start, 10 m above node a
    out = np.zeros((1, L.N_OUT))
    out[0, L.O_Z0] = z0
    out[0, L.O_VMAX] = out[0, L.O_VMAX_ALL] = 90.0
    raw = MemberResults(out=out, visit_offsets=np.array([0, 3]), visit_nodes=np.array(sorted([a, b, d])),
                        visit_speeds=np.array([30.0, 90.0, 5.0]), records=None, counters=None,
                        n_nodes=x.size)
    capped, bound = setup.bounded_speeds(raw, [{}], None)
    assert bound[0] == pytest.approx(math.sqrt(G / c))
    v = capped.visit_speeds
    assert v[0] == pytest.approx(math.sqrt(2 * G * 10.0))   # energy: 14.0 m/s 10 m below the start
    assert v[1] == pytest.approx(math.sqrt(G / c))           # terminal speed (energy would allow more)
    assert v[2] == 5.0                                        # within both bounds: unchanged
    assert capped.out[0, L.O_VMAX] == pytest.approx(math.sqrt(G / c))
