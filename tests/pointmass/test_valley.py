"""The parabolic valley (paper eq. 6): energy, the lateral period, symmetry and spreading.

Frictionless runs use a scene with no effects (the no-op kernel): V^2/2 + g z is conserved to the RK4
truncation error, 1e-10 relative at dt = 0.01 s over 20 s. The small lateral oscillation about the
valley line has period T = 2 pi / (cos a sqrt(g b)) = 11.582 s for a = 30 deg, b = 0.04 1/m; the
measured period (zero crossings of y - y_c) carries the amplitude's nonlinear bias, ~1e-4 relative
for a 0.5 m amplitude, so the tolerance is 0.01 s.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from pm_scenes import G, run, scene

from runout.pointmass import layout as L
from runout.scene.load import load_scene

VALLEY = {"kind": "parabolic_valley", "length_m": 500.0, "width_m": 300.0, "slope_deg": 30.0,
          "curvature_per_m": 0.04, "spacing_m": 10.0}
LONG_VALLEY = {**VALLEY, "length_m": 4000.0, "spacing_m": 50.0}


def test_frictionless_motion_conserves_energy():
    r = run(scene(VALLEY, {}, {"x_m": 20.0, "y_m": 160.0, "mass_kg": 1e4, "speed_mps": 10.0,
                               "direction_deg": 25.0}, numerics={"dt_s": 0.01, "t_max_s": 20.0}))
    rec = r.point_records(0)
    assert r.end_reason() == "left_grid" and rec[-1, L.R_X] == pytest.approx(500.0, abs=1e-6)
    # the last record sits on the outlet edge x = 500 m, where the surface's slope switches to its
    # (empty) run-out side within the domain tolerance; energy is checked before it
    rec = rec[:-1]
    energy = 0.5 * rec[:, L.R_V] ** 2 + G * rec[:, L.R_Z]
    assert len(rec) > 1000
    assert np.max(np.abs(energy - energy[0])) / abs(energy[0]) < 1e-10
    assert r.summary()["kernel_effects"] == []


def test_lateral_oscillation_period_on_the_valley():
    yc = 150.0
    r = run(scene(LONG_VALLEY, {}, {"x_m": 20.0, "y_m": yc + 0.5, "mass_kg": 1e4},
                  numerics={"dt_s": 0.01, "t_max_s": 40.0}))
    rec = r.point_records(0)
    t, d = rec[:, L.R_T], rec[:, L.R_Y] - yc
    up = np.flatnonzero((d[:-1] < 0.0) & (d[1:] >= 0.0))
    crossings = t[up] - d[up] * (t[up + 1] - t[up]) / (d[up + 1] - d[up])
    assert len(crossings) >= 3
    period = float(np.mean(np.diff(crossings)))
    a, b = math.radians(30.0), 0.04
    exact = 2.0 * math.pi / (math.cos(a) * math.sqrt(G * b))
    assert exact == pytest.approx(11.58, abs=5e-3)
    assert period == pytest.approx(exact, abs=0.01)
    assert np.max(np.abs(d)) == pytest.approx(0.5, rel=1e-2)           # the amplitude is kept


def test_symmetric_release_stays_on_the_valley_line_and_branches_mirror():
    r = run(load_scene("valley"))
    yc = 150.0
    main = r.point_records(0)
    assert np.max(np.abs(main[:, L.R_Y] - yc)) < 1e-9
    ids = [int(p) for p in r.point_ids() if p > 0]
    assert len(ids) >= 40
    for a, b in zip(ids[0::2], ids[1::2]):                             # children come in mirrored pairs
        ra, rb = r.point_records(a), r.point_records(b)
        assert len(ra) == len(rb)
        assert np.max(np.abs((ra[:, L.R_Y] - yc) + (rb[:, L.R_Y] - yc))) < 1e-6
        assert np.max(np.abs(ra[:, L.R_X] - rb[:, L.R_X])) < 1e-6


def _spreading(terrain, **spreading):
    base = load_scene("valley")
    effects = base.to_dict()["effects"]
    effects["spreading"] = {**effects["spreading"], **spreading}
    return scene(terrain, effects, release=base.to_dict()["release"], numerics={"t_max_s": 60.0})


def test_spreading_conserves_mass():
    r = run(_spreading(VALLEY, mass_share=0.5, depth=2, interval_m=25.0, max_points=400))
    s = r.summary()
    assert s["points"] > 20
    assert s["main_point_final_mass_kg"] < 0.2 * s["start_mass_kg"]    # the branches took most of it
    assert s["final_mass_kg"] == pytest.approx(s["start_mass_kg"], rel=1e-12)
    rec = r.records
    last = np.array([r.point_records(int(p))[-1, L.R_M] * r.point_records(int(p))[0, L.R_WEIGHT]
                     for p in r.point_ids()])
    assert last.sum() == pytest.approx(s["start_mass_kg"], rel=1e-12)
    assert set(np.unique(rec[:, L.R_WEIGHT])) == {1.0}


def test_spreading_is_narrower_in_the_valley_than_on_a_plane():
    valley = run(_spreading(VALLEY)).summary()["spread_width_m"]
    flat_bottom = run(_spreading({**VALLEY, "curvature_per_m": 0.0})).summary()["spread_width_m"]
    assert 5.0 < valley < 0.5 * flat_bottom                             # the valley walls hold it together


def test_default_scene_gives_a_plausible_path_and_width():
    r = run(load_scene("valley"))
    s = r.summary()
    env = r.envelope()                                                  # the figure's envelope, from the records
    assert float((env[0] - env[1]).max()) == pytest.approx(s["spread_width_m"], rel=1e-12)
    assert s["end_reason"] == "left_grid"                               # the paper's valley has no run-out
    assert s["runout_length_m"] == pytest.approx(460.0, abs=1e-6)       # release centroid x = 40 m
    assert 20.0 < s["max_speed_mps"] < 35.0    # 24.0 m/s with the 1600 m^2 release (30.3 when it counted 2500)
    assert 15.0 < s["spread_width_m"] < 60.0                            # comparable to the 40 m release
    stops = run(load_scene("valley_runout")).summary()
    assert stops["end_reason"] == "stopped" and 500.0 < stops["runout_length_m"] < 760.0
