"""Bingham films on a 30 degree incline (benchmarks.md): bi-viscosity profiles with Navier slip, arrest.

h = 20 l0 (l0 = 1 mm), rho = 1000 kg/m^3, G = rho g sin(theta) = 4905 Pa/m; the references are the exact
steady profiles of the discrete laws (:func:`mps.fluid.analytic.film_velocity`).
"""

import numpy as np
import pytest
from mps_factory import scene_dict

from runout.adapters.mps.build import build_simulation
from runout.adapters.mps.references import film_reference
from runout.scene.load import load_scene, validate

H, L0 = 0.02, 1e-3
G = 1000.0 * 9.81 * 0.5


def film_scene(bingham: dict, *, slip: float | None, steps_time: float = 20.0, dt: float = 0.5):
    effects = {"gravity": {}, "pressure": {}, "viscosity": {}, "bingham": bingham}
    if slip is not None:
        effects["wall_slip"] = {"beta_pa_s_per_m": slip}
    return validate(scene_dict({"kind": "film", "thickness_m": H, "length_m": 10 * L0, "slope_deg": 30.0},
                               effects=effects, numerics={"l0_m": L0, "t_end_s": steps_time, "dt_max_s": dt}))


def run_film(scene, average_from: float | None = None):
    """Run to t_end; return the particles' heights and velocities (time-averaged from ``average_from``).

    Rows of particles slide over each other in the sheared film; the changing arrangement makes the
    yielded profile fluctuate by about +-1.5 % of the surface speed, which the average takes out.
    """
    sim, _ = build_simulation(scene)
    sums = {"u": 0.0, "y": 0.0, "n": 0}

    def accumulate(s, dt):
        if average_from is not None and s.t >= average_from:
            sums["u"] = sums["u"] + s.particles.u[:s.n_fluid, 0]
            sums["y"] = sums["y"] + s.particles.x[:s.n_fluid, 1]
            sums["n"] += 1

    sim.run(scene.numerics.t_end_s, accumulate)
    if sums["n"]:
        y, u = sums["y"] / sums["n"], sums["u"] / sums["n"]
    else:
        y, u = sim.particles.x[:sim.n_fluid, 1], sim.particles.u[:sim.n_fluid, 0]
    ref = film_reference(scene, y)
    return sim, y, u, ref


def test_unyielded_film_with_slip_matches_the_closed_form_within_two_percent():
    """The paper's regime: no yielding, creep at mu_0 = mu_p / r plus Navier slip u_b = G h / beta_s.

    u = u_b + (G / mu_0)(h y - y^2/2); L-inf of u/u_surface below 2 % at h/l0 = 20.
    """
    scene = film_scene({"yield_stress_pa": 1000.0, "plastic_viscosity_pa_s": 20.0, "yield_point_r": 0.01},
                       slip=2e5, steps_time=40.0, dt=2.0)
    sim, y, u, ref = run_film(scene)
    mu0 = 2000.0
    closed = G * H / 2e5 + (G / mu0) * (H * y - y * y / 2)
    assert np.allclose(ref, closed, rtol=1e-10)
    error = np.max(np.abs(u - ref)) / ref.max()
    slip_error = abs(u[y < L0].mean() - ref[y < L0].mean()) / ref.max()
    print(f"unyielded film with slip: L-inf(u/u_s) = {error:.4f}, basal layer {slip_error:.4f}")
    assert error < 0.02
    assert np.all(sim.mu == pytest.approx(mu0))  # nothing yielded
    # the slip velocity is half of the surface velocity here: slip really matters
    assert 0.3 < G * H / 2e5 / ref.max() < 0.7


@pytest.mark.parametrize("law", ["beverly_tanner", "bi_viscosity", "papanastasiou"])
def test_yielded_film_with_slip(law):
    """Yielded below y0 = h - tau_y/G (y0 = 0.49 h), plug above, slip at the bed (Papanastasiou with
    m = 1000 s: the same flow with a smooth yield transition, against its own exact profile).

    Tolerance: L-inf of the time-averaged u/u_surface below 3 % at h/l0 = 20 (instantaneous profiles
    fluctuate by about +-1.5 % as the rows slide). The bi-viscosity discretisation smears the viscosity
    jump at the yield surface over the kernel radius, which costs more than the 1 % of the unyielded
    case; the benchmark reports the error at h/l0 = 10, 20, 40.
    """
    scene = load_scene("film").with_values({"effects.bingham.law": law, "output.figures": False,
                                            "output.frames": False, "output.snapshots": 0,
                                            "numerics.t_end_s": 30.0})
    sim, y, u, ref = run_film(scene, average_from=10.0)
    error = np.max(np.abs(u - ref)) / ref.max()
    print(f"yielded {law} film: L-inf(time-averaged u/u_s) = {error:.4f}")
    assert error < 0.03
    yielded = sim.mu < 0.5 * scene.effects.bingham.plastic_viscosity_pa_s / scene.effects.bingham.yield_point_r
    y0 = H - scene.effects.bingham.yield_stress_pa / G
    # the yield surface sits within two spacings of y0
    assert abs(y[yielded].max() - y0) < 2 * L0
    assert np.all(y[yielded] < y0 + 2 * L0)


def test_arrest_below_the_yield_thickness():
    """No slip. Below h_c = tau_y / (rho g sin theta) the film stays unyielded and only creeps at mu_0
    (surface speed G h^2 / (2 mu_0) within 2 %); above h_c (tau_y = 0.6 G h) it yields and flows more
    than 5x faster, at the speed of the exact yielded profile within 8 % (measured +4 %, time-averaged;
    without slip the yielded layer at the wall is resolved less well than with it)."""
    mu_p, r = 20.0, 0.01
    creep = G * H ** 2 / (2 * mu_p / r)
    speeds = {}
    for ratio in (1.2, 0.6):  # tau_y / (G h): 1.2 -> h < h_c (arrest), 0.6 -> h > h_c (flow)
        scene = film_scene({"yield_stress_pa": ratio * G * H, "plastic_viscosity_pa_s": mu_p,
                            "yield_point_r": r, "law": "beverly_tanner"}, slip=None,
                           steps_time=30.0 if ratio > 1 else 8.0, dt=1.0)
        sim, y, u, ref = run_film(scene, average_from=None if ratio > 1 else 4.0)
        speeds[ratio] = u[y > H - L0].mean()
        if ratio > 1:
            assert np.all(sim.mu == pytest.approx(mu_p / r))
            assert speeds[ratio] == pytest.approx(creep * (1 - (L0 / 2 / H) ** 2), rel=0.02)
        else:
            print(f"yielded film without slip: surface speed / exact {speeds[ratio] / ref[y > H - L0].mean():.4f}")
            assert speeds[ratio] == pytest.approx(ref[y > H - L0].mean(), rel=0.08)
    print(f"arrest: surface speed / unyielded creep: below h_c {speeds[1.2] / creep:.3f}, "
          f"above {speeds[0.6] / creep:.2f}")
    assert speeds[0.6] > 5 * speeds[1.2]
