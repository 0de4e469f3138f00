"""Point-mass hard cases: the valley's 80 degree walls, mass going to zero, a start at rest below the
friction angle, nodata, 600 s of motion and lift-off over a convex break.

Every case asserts finite records, the energy bound (kinetic energy per unit mass never exceeds the
potential energy released, V^2/2 <= g (z0 - z) + V0^2/2, for dissipative effects), conservation of mass
(with and without spreading, or its exact loss to deposition) and the recorded end reason. All runs
use one effect set on DEM terrains through the bicubic sampler (one kernel to compile; the sampler
reproduces the quadratic valley exactly: the path from the wall agrees with the analytic valley's to
5e-7 m over 610 m). Figures: docs/stability.md.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from stab_helpers import VALLEY, G, pm_effects, pm_run, pm_scene, write_dem

from runout.pointmass import layout as L

NO_BRANCHING = 1.0e6   # spreading interval longer than any path: a single point


@pytest.fixture(scope="module")
def valley_dem(tmp_path_factory):
    """The paper's valley (500 m x 300 m, 30 degrees, b = 0.04 1/m, 10 m grid) as a GeoTIFF."""
    from dem_terrains import ParabolicValley, Terrain

    path = tmp_path_factory.mktemp("valley") / "valley.tif"
    params = {k: v for k, v in VALLEY.items() if k != "kind"}
    Terrain.from_analytic(ParabolicValley(**params)).write_geotiff("topographic__elevation", path, dtype="float64")
    return {"kind": "dem", "path": str(path)}


def dem(tmp_path, name: str, z: np.ndarray, dx: float, **origin) -> dict:
    return {"kind": "dem", "path": str(write_dem(tmp_path / name, z, dx, **origin))}


def finite_records(run) -> bool:
    return bool(np.all(np.isfinite(run.records)) and np.all(np.isfinite(run.out)))


def energy_excess(run, pid: int = 0) -> float:
    """Largest V^2/2 - g (z0 - z) - V0^2/2 along point ``pid`` from the start of the run (main point's
    start z0, V0; J/kg): <= 0 when every effect dissipates."""
    main = run.point_records(0)
    rec = run.point_records(pid)
    return float(np.max(0.5 * rec[:, L.R_V] ** 2 - G * (main[0, L.R_Z] - rec[:, L.R_Z]) - 0.5 * main[0, L.R_V] ** 2))


@pytest.mark.parametrize("spreading", [False, True], ids=["single_point", "spreading"])
def test_release_high_on_the_valley_wall(valley_dem, spreading):
    """Start at rest 140 m from the thalweg, where the wall slopes 80 degrees (z_y = 5.6): the mass
    shoots down the wall at up to 51 m/s, crosses the valley and leaves at the outlet. Energy bound
    for the main point (to 1e-9 J/kg) and for every sub-point (their spawn speed adds eps^2 of the
    drop), mass conserved to 1e-12 with each pair of sub-points taking 10 % of its parent's mass."""
    effects = pm_effects(mass_share=0.1 if spreading else 0.0, interval_m=10.0 if spreading else NO_BRANCHING)
    start = {"x_m": 40.0, "y_m": 290.0, "mass_kg": 6.4e5}
    r = pm_run(pm_scene(valley_dem, effects, start, {"t_max_s": 120.0}))
    s = r.summary()
    rec = r.records
    slope0 = math.degrees(math.atan(math.hypot(math.tan(math.radians(30.0)), 0.04 * 140.0)))
    carried = rec[:, L.R_WEIGHT] > 0
    last = {pid: r.point_records(pid)[-1] for pid in r.point_ids()}
    total = sum(row[L.R_M] for row in last.values() if row[L.R_WEIGHT] > 0)
    z_low = float(rec[:, L.R_Z].min())
    sub_excess = max((energy_excess(r, pid) for pid in r.point_ids() if pid != 0), default=0.0)
    print("valley wall", "spreading" if spreading else "single", s["end_reason"], "slope at start", slope0,
          "vmax", s["max_speed_mps"], "points", s["points"], "main energy excess", energy_excess(r),
          "sub excess", sub_excess, "mass error", total / 6.4e5 - 1.0)
    assert slope0 > 79.5
    assert finite_records(r) and s["end_reason"] == "left_grid"
    assert s["max_speed_mps"] > 40.0
    assert energy_excess(r) <= 1e-9
    assert abs(total / 6.4e5 - 1.0) < 1e-12 and abs(s["final_mass_kg"] / 6.4e5 - 1.0) < 1e-12
    assert np.all(rec[carried, L.R_M] > 0.0)
    if spreading:
        assert s["points"] > 10
        # a sub-point starts with V^2 (1 + eps^2) of its parent's: at most eps^2 g (z0 - z_low) more than the
        # drop (measured: 65 J/kg below the plain drop bound, the drag having taken more than the spawn added)
        eps = 0.3
        assert sub_excess <= eps ** 2 * G * (rec[0, L.R_Z] - z_low)
    else:
        assert s["points"] == 1


@pytest.mark.parametrize("floor", [1e-6, 1e-12])
def test_deposition_exhausts_the_mass_exactly(valley_dem, floor):
    """dM/dt = -alpha_d = -1e5 kg/s from 6.4e5 kg with B = 1e4 N s/m (b = B/M grows to 1.6e10 1/s at
    the lower floor): the path ends with mass_exhausted at t = M0 (1 - floor)/alpha_d (1e-9 relative),
    the mass falls linearly to floor M0 and not below it by more than the event location's resolution
    (2^-52 of a step: 1e-12 kg here), never negative; the state stays finite."""
    m0, alpha_d = 6.4e5, 1.0e5
    r = pm_run(pm_scene(valley_dem, pm_effects(alpha_d=alpha_d, interval_m=NO_BRANCHING),
                        {"x_m": 40.0, "y_m": 150.0, "mass_kg": m0}, {"min_mass_fraction": floor}))
    s = r.summary()
    rec = r.point_records(0)
    t_exhausted = m0 * (1.0 - floor) / alpha_d
    print("exhaustion floor", floor, s["end_reason"], "t", s["stop_time_s"], "expected", t_exhausted,
          "final mass", s["final_mass_kg"], "runout", s["runout_length_m"], "steps", s["member_steps"])
    assert s["end_reason"] == "mass_exhausted" and finite_records(r)
    assert s["stop_time_s"] == pytest.approx(t_exhausted, rel=1e-9)
    assert abs(s["final_mass_kg"] - floor * m0) < 1e-10
    assert np.all(rec[:, L.R_M] >= floor * m0 - 1e-10) and np.all(rec[:, L.R_M] > 0.0)
    assert np.all(np.diff(rec[:, L.R_M]) <= 0.0)
    assert np.allclose(rec[:, L.R_M], m0 - alpha_d * rec[:, L.R_T], rtol=0.0, atol=1e-6 * m0)
    assert energy_excess(r) <= 1e-9
    assert s["runout_length_m"] > 0.0


def test_start_at_rest_below_the_friction_angle_never_moves(tmp_path):
    """A 20 degree plane and mu = 0.5 (26.6 degrees): stopped at t = 0 with zero runout and no step."""
    n, dx = 21, 10.0
    x = np.arange(n) * dx
    r = pm_run(pm_scene(dem(tmp_path, "plane20.tif", np.tile(200.0 - np.tan(np.radians(20.0)) * x, (n, 1)), dx),
                        pm_effects(mu=0.5, interval_m=NO_BRANCHING), {"x_m": 100.0, "y_m": 100.0, "mass_kg": 1e5}))
    s = r.summary()
    print("at rest:", s["end_reason"], s["stop_time_s"], s["runout_length_m"], s["member_steps"])
    assert s["end_reason"] == "stopped" and s["stop_time_s"] == 0.0
    assert s["runout_length_m"] == 0.0 and s["member_steps"] == 0 and s["travel_angle_deg"] is None
    assert s["final_position_m"][:2] == [100.0, 100.0] and s["final_mass_kg"] == 1e5
    assert finite_records(r)


def test_six_hundred_seconds_of_frictionless_oscillation_end_at_the_time_limit(tmp_path):
    """A level valley (z = b/2 (y - 150)^2) without friction or drag: the mass released 130 m up the
    wall swings across it for 600 s (60 periods, 12 000 steps): time_limit at exactly 600 s, V^2/2 + g z
    conserved to 1e-3 of the drop."""
    dx = 10.0
    x, y = np.arange(0.0, 500.0 + dx / 2, dx), np.arange(0.0, 300.0 + dx / 2, dx)
    z = np.tile((0.02 * (y - 150.0) ** 2)[:, None], (1, len(x)))
    r = pm_run(pm_scene(dem(tmp_path, "level_valley.tif", z, dx), pm_effects(mu=0.0, B=0.0, C=0.0, interval_m=NO_BRANCHING),
                        {"x_m": 250.0, "y_m": 280.0, "mass_kg": 1e5}, {"t_max_s": 600.0}))
    s = r.summary()
    rec = r.point_records(0)
    e = 0.5 * rec[:, L.R_V] ** 2 + G * rec[:, L.R_Z]
    drift = float((e.max() - e.min()) / (G * (rec[0, L.R_Z] - rec[:, L.R_Z].min())))
    print("600 s:", s["end_reason"], s["stop_time_s"], "steps", s["member_steps"], "energy drift", drift)
    assert s["end_reason"] == "time_limit" and s["stop_time_s"] == pytest.approx(600.0, abs=1e-9)
    assert finite_records(r) and s["member_steps"] >= 12000
    assert drift < 1e-3
    assert s["final_mass_kg"] == 1e5


def test_a_path_into_nodata_ends_at_the_hole_edge(tmp_path):
    """A hole of nodata nodes across the path: reason nodata, the end on valid ground within one cell of
    the first nodata node, every record finite (the DEM holds NaN there), mass unchanged."""
    n, dx = 41, 10.0
    x = np.arange(n) * dx
    z = np.tile(400.0 - 0.6 * x, (n, 1))
    z[15:26, 24:30] = np.nan                                         # nodata at x = 240 ... 290 m
    r = pm_run(pm_scene(dem(tmp_path, "hole.tif", z, dx), pm_effects(mu=0.2, B=0.0, C=500.0, interval_m=NO_BRANCHING),
                        {"x_m": 20.0, "y_m": 200.0, "mass_kg": 1e5}))
    s = r.summary()
    x_end, y_end, _ = s["final_position_m"]
    status = int(r.terrain.surface.evaluate(x_end, y_end).status)
    print("nodata:", s["end_reason"], "end x", x_end, "status there", status, "speed", s["max_speed_mps"])
    assert s["end_reason"] == "nodata" and finite_records(r)
    assert 240.0 - dx - 10.0 <= x_end <= 240.0 and status == 0      # bicubic support: a cell before the hole
    assert s["final_mass_kg"] == 1e5 and energy_excess(r) <= 1e-9


def test_lift_off_over_a_convex_break(tmp_path):
    """A 0.3 slope bending over a convex edge (f_xx = -0.1 1/m): at ~18 m/s the normal force (g + Q)/W
    reaches zero; the path ends with lift_off located there (|N/M| < 1e-6 g), finite."""
    n, dx = 41, 5.0
    x = np.arange(n) * dx
    z = np.tile(300.0 - 0.3 * x - 0.05 * np.clip(x - 100.0, 0.0, None) ** 2, (11, 1))
    r = pm_run(pm_scene(dem(tmp_path, "crest.tif", z, dx), pm_effects(mu=0.1, B=0.0, C=0.0, interval_m=NO_BRANCHING),
                        {"x_m": 10.0, "y_m": 25.0, "mass_kg": 1e5}))
    s = r.summary()
    rec = r.point_records(0)
    sample = r.terrain.surface.evaluate(rec[-1, L.R_X], rec[-1, L.R_Y])
    w = math.sqrt(1.0 + float(sample.zx) ** 2)
    u = rec[-1, L.R_V] / w
    normal = (G + float(sample.zxx) * u ** 2) / w
    print("lift-off:", s["end_reason"], "x", rec[-1, L.R_X], "speed", rec[-1, L.R_V], "N/M", normal)
    assert s["end_reason"] == "lift_off" and finite_records(r)
    assert abs(normal) < 1e-6 * G
    assert energy_excess(r) <= 1e-9 and s["final_mass_kg"] == 1e5
