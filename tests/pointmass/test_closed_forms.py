"""Closed forms on a constant slope (physics.md §2.4, benchmarks.md): PCM, B+C, stops, growing mass.

RK4 at dt = 0.05 s reproduces the closed forms to ~1e-10 m/s (the local error is O(dt^5) on these
smooth solutions); the tolerances below (1e-8 of the scale) leave two orders of margin. The reference
values of benchmarks.md are printed with 4-6 significant decimals; they are checked against the closed
form to half a unit of their last printed digit.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from pm_scenes import G, alpha_g, closed_form_effects, plane, run, scene

from runout.pointmass import layout as L

START = {"x_m": 10.0, "y_m": 100.0, "mass_kg": 1e5}


def _main(r):
    rec = r.point_records(0)
    return rec[:, L.R_T], rec[:, L.R_S], rec[:, L.R_V], rec[:, L.R_M]


def test_pcm_terminal_speed_and_speed_along_the_path():
    mu, c = 0.2, 1.0 / 1000.0
    r = run(scene(plane(30.0), closed_form_effects(mu=mu, c=c), START, numerics={"t_max_s": 150.0}))
    t, s, v, _ = _main(r)
    ag = alpha_g(30.0, mu)
    vt = math.sqrt(ag / c)
    assert vt == pytest.approx(56.6203, abs=5e-5)                      # benchmarks.md
    assert np.max(np.abs(v - vt * np.tanh(t * vt * c))) < 1e-8 * vt    # V(t) = V_t tanh(t V_t c)
    v_of_s = np.sqrt(ag / c * (1.0 - np.exp(-2.0 * c * s)))             # V^2(s), from rest
    assert np.max(np.abs(v - v_of_s)) < 1e-8 * vt
    assert math.sqrt(ag / c * (1.0 - math.exp(-2.0 * c * 500.0))) == pytest.approx(45.0165, abs=5e-5)
    assert r.end_reason() == "time_limit"
    assert t[-1] == pytest.approx(150.0, abs=1e-9)
    assert v[-1] == pytest.approx(56.6203, abs=1e-4)                   # terminal within 1e-7 relative


def test_pcm_stop_on_level_ground():
    mu, c, v0 = 0.2, 1.0 / 1000.0, 30.0
    r = run(scene(plane(0.0, length_m=1000.0), closed_form_effects(mu=mu, c=c),
                  {**START, "speed_mps": v0, "direction_deg": 0.0}))
    a = mu * G
    s_stop = math.log(1.0 + c * v0 ** 2 / a) / (2.0 * c)
    t_stop = math.atan(v0 * math.sqrt(c / a)) / math.sqrt(c * a)
    assert s_stop == pytest.approx(188.778, abs=5e-4)
    assert r.end_reason() == "stopped"
    assert r.out[L.O_SH] == pytest.approx(s_stop, abs=1e-7)             # exact root of the reversal
    assert r.out[L.O_T] == pytest.approx(t_stop, abs=1e-9)
    summary = r.summary()
    assert summary["runout_length_m"] == pytest.approx(s_stop, abs=1e-7)
    assert summary["travel_angle_deg"] == pytest.approx(0.0, abs=1e-12)


def test_viscous_and_turbulent_terminal_speed_and_speed_in_time():
    mu, b, c = 0.2, 0.1, 0.005
    r = run(scene(plane(30.0), closed_form_effects(mu=mu, b=b, c=c), START, numerics={"t_max_s": 30.0}))
    t, _, v, _ = _main(r)
    ag = alpha_g(30.0, mu)
    lam = math.sqrt(b * b + 4.0 * c * ag)
    vp, vm = (-b + lam) / (2.0 * c), (-b - lam) / (2.0 * c)
    exact = vp * (1.0 - np.exp(-lam * t)) / (1.0 - (vp / vm) * np.exp(-lam * t))
    assert vp == pytest.approx(17.2245, abs=5e-5)
    assert np.max(np.abs(v - exact)) < 1e-8 * vp
    v10 = vp * (1.0 - math.exp(-lam * 10.0)) / (1.0 - (vp / vm) * math.exp(-lam * 10.0))
    assert v10 == pytest.approx(15.61770, abs=5e-6)
    k = int(np.argmin(np.abs(t - 10.0)))
    assert t[k] == pytest.approx(10.0, abs=1e-9) and v[k] == pytest.approx(15.61770, abs=1e-5)


def test_viscous_and_turbulent_stop_on_level_ground():
    mu, b, c, v0 = 0.2, 0.1, 0.005, 30.0
    r = run(scene(plane(0.0, length_m=1000.0), closed_form_effects(mu=mu, b=b, c=c),
                  {**START, "speed_mps": v0, "direction_deg": 0.0}))
    a = mu * G
    d = math.sqrt(4.0 * c * a - b * b)
    t_stop = 2.0 / d * (math.atan((2.0 * c * v0 + b) / d) - math.atan(b / d))
    s_stop = math.log(1.0 + (b * v0 + c * v0 ** 2) / a) / (2.0 * c) - b / (2.0 * c) * t_stop
    assert t_stop == pytest.approx(7.45795, abs=5e-6)
    assert s_stop == pytest.approx(82.7524, abs=5e-5)
    assert r.end_reason() == "stopped"
    assert r.out[L.O_T] == pytest.approx(t_stop, abs=1e-8)
    assert r.out[L.O_SH] == pytest.approx(s_stop, abs=1e-6)
    rec = r.point_records(0)
    assert rec[-1, L.R_V] == 0.0 and np.all(np.diff(rec[:, L.R_SH]) >= 0.0)   # no creep back


def test_growing_mass():
    mu, m0, k, C = 0.2, 1e5, 50.0, 100.0
    r = run(scene(plane(30.0), closed_form_effects(mu=mu, C=C, alpha_e=k), {**START, "mass_kg": m0},
                  numerics={"t_max_s": 30.0}))
    _, s, v, m = _main(r)
    ag = alpha_g(30.0, mu)
    e = (2.0 * C + 3.0 * k) / k

    def v_of(s_):
        return np.sqrt(2.0 * ag * (m0 + k * s_) / (2.0 * C + 3.0 * k) * (1.0 - (m0 / (m0 + k * s_)) ** e))

    assert float(v_of(300.0)) == pytest.approx(36.259036, abs=5e-7)
    assert np.max(np.abs(v - v_of(s))) < 1e-8 * 40.0
    assert np.max(np.abs(m - (m0 + k * s))) < 1e-6                      # dM/ds = k, exactly linear in s
    assert r.summary()["final_mass_kg"] == pytest.approx(m[-1])


def test_error_controlled_integrator_matches_the_closed_form_with_few_steps():
    mu, b, c = 0.2, 0.1, 0.005
    fixed = run(scene(plane(30.0), closed_form_effects(mu=mu, b=b, c=c), START, numerics={"t_max_s": 30.0}))
    r = run(scene(plane(30.0), closed_form_effects(mu=mu, b=b, c=c), START,
                  numerics={"t_max_s": 30.0, "integrator": "dopri5", "dt_s": 2.0, "rtol": 1e-10}))
    t, _, v, _ = _main(r)
    ag = alpha_g(30.0, mu)
    lam = math.sqrt(b * b + 4.0 * c * ag)
    vp, vm = (-b + lam) / (2.0 * c), (-b - lam) / (2.0 * c)
    exact = vp * (1.0 - np.exp(-lam * t)) / (1.0 - (vp / vm) * np.exp(-lam * t))
    assert np.max(np.abs(v - exact)) < 1e-6                             # rtol 1e-10 over 30 s
    assert r.out[L.O_STEPS] < fixed.out[L.O_STEPS] / 10                 # ~30 steps instead of 600
    stop = run(scene(plane(0.0, length_m=1000.0), closed_form_effects(mu=mu, b=b, c=c),
                     {**START, "speed_mps": 30.0, "direction_deg": 0.0},
                     numerics={"integrator": "dopri5", "dt_s": 2.0, "rtol": 1e-10}))
    assert stop.end_reason() == "stopped"
    assert stop.out[L.O_T] == pytest.approx(7.45795, abs=1e-5)
    assert stop.out[L.O_SH] == pytest.approx(82.7524, abs=1e-4)


def test_a_mass_at_rest_below_the_friction_angle_stays():
    r = run(scene(plane(20.0), closed_form_effects(mu=0.3), START))     # tan 20 deg = 0.364 > 0.3: slides
    assert r.end_reason() in ("time_limit", "left_grid") and r.out[L.O_SH] > 100.0
    held = run(scene(plane(15.0), closed_form_effects(mu=0.3), START))  # tan 15 deg = 0.268 <= 0.3: stays
    assert held.end_reason() == "stopped"
    assert held.out[L.O_T] == 0.0 and held.out[L.O_SH] == 0.0
    assert held.summary()["runout_length_m"] == 0.0
    assert held.summary()["travel_angle_deg"] is None
    static = run(scene(plane(20.0), {**closed_form_effects(mu=0.3),
                                     "friction": {"mu": 0.3, "mu_static": 0.4}}, START))
    assert static.end_reason() == "stopped" and static.out[L.O_T] == 0.0   # static friction holds it


def test_mass_exhausted_by_deposition_at_the_exact_time():
    m0, ad = 1e4, 1000.0                                                 # dM/dt = -alpha_d: empty at 10 s
    r = run(scene(plane(30.0), closed_form_effects(mu=0.2, alpha_d=ad), {**START, "mass_kg": m0}))
    assert r.end_reason() == "mass_exhausted"
    assert r.out[L.O_T] == pytest.approx(m0 * (1.0 - 1e-6) / ad, abs=1e-9)
    assert r.out[L.O_MASS] == pytest.approx(1e-6 * m0, rel=1e-6)


def test_vanishing_mass_under_force_type_drag_stays_stable():
    # b = B/M grows without bound as the mass deposits; the RK4 sub-steps keep lambda h <= 1
    m0 = 1e4
    r = run(scene(plane(30.0), closed_form_effects(mu=0.2, B=1000.0, C=50.0, alpha_d=1000.0),
                  {**START, "mass_kg": m0}))
    rec = r.point_records(0)
    assert r.end_reason() == "mass_exhausted"
    assert np.all(np.isfinite(rec[:, L.R_V])) and np.all(rec[:, L.R_V] >= 0.0)
    # the drag per unit mass diverges (B/M -> 1e5 1/s): the speed falls towards the terminal speed of the
    # vanishing mass, V_t(M) -> M a_g / B -> 0, and never blows up
    assert rec[-1, L.R_V] < 1e-2 * rec[:, L.R_V].max()
    assert r.out[L.O_T] == pytest.approx(m0 * (1.0 - 1e-6) / 1000.0, abs=1e-9)


def test_stiff_viscosity_relaxes_to_the_viscous_terminal_speed():
    b = 1000.0                                                           # 1/s: b dt = 50
    r = run(scene(plane(30.0), closed_form_effects(mu=0.0, b=b), START, numerics={"t_max_s": 2.0}))
    rec = r.point_records(0)
    assert np.all(np.isfinite(rec[:, L.R_V]))
    assert rec[-1, L.R_V] == pytest.approx(alpha_g(30.0, 0.0) / b, rel=1e-6)


@pytest.mark.parametrize("a, b, c", [(2.0, 0.0, 0.0), (2.0, 0.3, 0.0), (2.0, 0.1, 0.005), (0.5, 2.0, 0.01)])
def test_final_approach_closed_form_against_quadrature(a, b, c):
    from scipy.integrate import quad

    from runout.pointmass.events import stop_1d

    v0 = 0.8
    tau, s = stop_1d(v0, a, b, c)
    t_ref = quad(lambda v: 1.0 / (a + b * v + c * v * v), 0.0, v0, epsabs=1e-14, epsrel=1e-13)[0]
    s_ref = quad(lambda v: v / (a + b * v + c * v * v), 0.0, v0, epsabs=1e-14, epsrel=1e-13)[0]
    assert tau == pytest.approx(t_ref, rel=1e-10) and s == pytest.approx(s_ref, rel=1e-9)


def test_a_mass_stopping_while_turning_on_a_slope_stops_without_creep():
    # thrown across a 20 deg slope that friction holds (tan 20 = 0.36 < 0.5): the path bends downhill and
    # the mass comes to rest; near rest Coulomb friction turns the direction at mu N / (M V), which a fixed
    # step cannot resolve: the final approach is taken in closed form
    start = {**START, "speed_mps": 8.0, "direction_deg": 90.0}
    effects = closed_form_effects(mu=0.5, c=0.002)
    rk4 = run(scene(plane(20.0, length_m=1000.0, width_m=400.0), effects, start))
    ref = run(scene(plane(20.0, length_m=1000.0, width_m=400.0), effects, start,
                    numerics={"integrator": "dopri5", "dt_s": 0.01, "rtol": 1e-11}))
    for r in (rk4, ref):
        rec = r.point_records(0)
        assert r.end_reason() == "stopped" and r.out[L.O_T] < 5.0
        energy = 0.5 * rec[:, L.R_V] ** 2 + G * rec[:, L.R_Z]
        assert np.all(np.diff(energy) <= 1e-9)                           # friction only takes energy
        assert rec[-1, L.R_V] == 0.0
    assert rk4.out[L.O_X] == pytest.approx(ref.out[L.O_X], abs=1e-3)      # the same rest point, to 1 mm
    assert rk4.out[L.O_Y] == pytest.approx(ref.out[L.O_Y], abs=1e-3)
    assert rk4.out[L.O_T] == pytest.approx(ref.out[L.O_T], abs=1e-3)
