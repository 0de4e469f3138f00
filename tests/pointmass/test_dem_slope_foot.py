"""DEM runs end like the analytic runs they sample: no false lift-off at a slope foot.

Every analytic terrain of ``dem_terrains.analytic`` is written as a DEM at 10, 5 and 2 m and run with
the default ``numerics.lift_off = "end"``, Coulomb friction with the centripetal term and turbulent drag
(fast enough, 20-36 m/s, for the bicubic interpolant's spurious convex bump at a slope break to give a
negative normal force; before the fix 11 of 12 such runs ended ``lift_off``). Asserted: the DEM run ends
for the same reason as the analytic run, and its horizontal runout is within ``TOL_CELLS`` cells of the
analytic one (a distance that shrinks with the spacing).

At a kink (inclined plane and valley with a run-out) the analytic model keeps the horizontal velocity
(speed x cos α), while the interpolant turns the kink into a bend of about two cells, where the
centripetal friction removes ``1 - exp(-2 mu α)`` of the kinetic energy instead of ``sin² α``
(docs/pointmass.md, "Slope breaks"); for these two the tolerance adds that model difference,
``KINK_TOL_M``, measured for these scenes and stated here.
"""

from __future__ import annotations

import pytest
from pm_scenes import scene

from dem_terrains import Terrain
from runout.pointmass.simulation import run_path
from runout.scene.terrain import analytic_surface_classes

EFFECTS = {"friction": {"mu": 0.3}, "curvature": {}, "turbulent_drag": {"c_per_unit_mass_per_m": 2e-3}}
NUMERICS = {"dt_s": 0.05, "t_max_s": 120.0}

#: terrain (without spacing) and start of every analytic kind
CASES = {
    "flat": ({"length_m": 400.0, "width_m": 100.0, "z_m": 100.0}, {"x_m": 20.0, "y_m": 50.0, "speed_mps": 20.0,
                                                                          "direction_deg": 0.0}),
    "inclined_plane": ({"length_m": 300.0, "width_m": 100.0, "slope_deg": 30.0, "z0_m": 300.0,
                        "runout_length_m": 300.0, "ymin_m": 0.0}, {"x_m": 10.0, "y_m": 50.0}),
    "parabolic_valley": ({"length_m": 300.0, "width_m": 100.0, "slope_deg": 30.0, "curvature_per_m": 0.01,
                          "runout_length_m": 300.0}, {"x_m": 10.0, "y_m": 50.0}),
    "parabola": ({"length_m": 900.0, "width_m": 100.0, "z0_m": 300.0, "mean_slope_deg": 30.0, "ymin_m": 0.0},
                 {"x_m": 10.0, "y_m": 50.0}),
    "hockey_stick": ({"length_m": 900.0, "width_m": 100.0, "z0_m": 300.0, "slope_deg": 30.0, "radius_m": 100.0,
                      "ymin_m": 0.0}, {"x_m": 10.0, "y_m": 50.0}),
    "bowl": ({"radius_m": 300.0, "length_m": 600.0, "width_m": 600.0}, {"x_m": -200.0, "y_m": 0.0}),
}
KINKED = ("inclined_plane", "parabolic_valley")
TOL_CELLS = 2.0
KINK_TOL_M = 12.0


def test_every_analytic_kind_is_covered():
    assert set(CASES) == set(analytic_surface_classes())


@pytest.fixture(scope="module")
def analytic_runs():
    runs = {}
    for kind, (terrain, start) in CASES.items():
        r = run_path(scene({"kind": kind, "spacing_m": 10.0, **terrain}, EFFECTS, {**start, "mass_kg": 1e5},
                           numerics=NUMERICS))
        runs[kind] = (r.end_reason(), r.summary()["runout_length_m"], r.summary()["max_speed_mps"])
    return runs


@pytest.mark.parametrize("spacing_m", [10.0, 5.0, 2.0])
@pytest.mark.parametrize("kind", list(CASES))
def test_dem_run_ends_like_the_analytic_run(kind, spacing_m, analytic_runs, tmp_path):
    terrain, start = CASES[kind]
    surface = analytic_surface_classes()[kind](spacing_m=spacing_m, **terrain)
    dem = tmp_path / f"{kind}.tif"
    Terrain.from_analytic(surface).write_geotiff("topographic__elevation", dem, dtype="float64")
    r = run_path(scene({"kind": "dem", "path": str(dem)}, EFFECTS, {**start, "mass_kg": 1e5}, numerics=NUMERICS))
    reason, runout, vmax = analytic_runs[kind]
    assert vmax > 15.0                                    # fast at the slope foot
    assert r.end_reason() == reason == "stopped"
    tol = TOL_CELLS * spacing_m + (KINK_TOL_M if kind in KINKED else 0.0)
    assert abs(r.summary()["runout_length_m"] - runout) <= tol, (kind, spacing_m, r.summary()["runout_length_m"],
                                                                 runout)


def test_a_real_crest_on_a_dem_still_ends_lift_off():
    """A level approach that drops at 40° (a convex break): at 30 m/s the point flies off the DEM."""
    import math

    import numpy as np
    from landlab import RasterModelGrid

    from dem_terrains import BicubicSampler
    from dem_terrains.raster import grid_transform

    grid = RasterModelGrid((21, 61), xy_spacing=5.0)
    x = grid.x_of_node
    z = np.where(x < 100.0, 200.0, 200.0 - (x - 100.0) * math.tan(math.radians(40.0)))
    grid.add_field("topographic__elevation", z, at="node")
    terrain = Terrain(grid, BicubicSampler.from_grid(grid), transform=grid_transform(grid))
    start = {"x_m": 20.0, "y_m": 50.0, "speed_mps": 30.0, "direction_deg": 0.0, "mass_kg": 1e5}
    scn = scene({"kind": "flat", "length_m": 300.0, "width_m": 100.0, "spacing_m": 5.0}, EFFECTS, start,
                numerics=NUMERICS)
    r = run_path(scn, terrain)
    assert r.end_reason() == "lift_off"
    assert 80.0 <= r.summary()["runout_length_m"] <= 100.0 + 2 * 5.0        # at the crest, not beyond 2 cells


def test_a_kink_keeps_the_horizontal_velocity():
    """Slope break of an analytic surface (30° plane to level): no friction, the speed drops by cos α.

    The horizontal velocity is the state, so crossing the kink keeps it: ``V_after = V_kink cos α``
    (the kinetic energy loses ``sin² α``, 25 % at 30°), what a plastic impact on the level run-out gives.
    """
    import math

    import numpy as np

    from runout.pointmass import layout as L

    alpha = math.radians(30.0)
    terrain = {"kind": "inclined_plane", "length_m": 300.0, "width_m": 100.0, "slope_deg": 30.0, "z0_m": 300.0,
               "runout_length_m": 600.0, "ymin_m": 0.0, "spacing_m": 10.0}
    r = run_path(scene(terrain, {}, {"x_m": 10.0, "y_m": 50.0, "mass_kg": 1e5}, numerics={"dt_s": 0.01}))
    rec = r.point_records(0)
    x, z, v = rec[:, L.R_X], rec[:, L.R_Z], rec[:, L.R_V]
    slope, level = x < 299.0, x > 301.0
    energy = 0.5 * v[slope] ** 2 + 9.81 * z[slope]
    np.testing.assert_allclose(energy, energy[0], rtol=1e-9)               # frictionless: conserved on the slope
    v_kink = math.sqrt(2.0 * (energy[0] - 9.81 * z[level][0]))
    np.testing.assert_allclose(v[level], v_kink * math.cos(alpha), rtol=2e-3)
