"""MPS hard cases: stiff viscosity at huge steps, an oversized dt_max, an 80 degree wall, 600 s of creep.

Every case asserts a finite state, bounded energy (kinetic + potential of the fluid never grows beyond a
stated fraction of the potential energy released), conservation (fluid particle count, bulk number
density) and the Courant number the steps ran with. Figures: docs/stability.md.
"""

from __future__ import annotations

import numpy as np
import pytest
from mps_factory import mps_scene
from stab_helpers import StepLog, volume_strain, write_dem

from mps.fluid.analytic import film_velocity
from mps.fluid.measure import tracer_displacements
from runout.adapters.mps.build import build_simulation
from runout.errors import SimulationError
from runout.scene.load import load_scene

#: the steps may exceed the Courant number by the guard's 5 % (mps.fluid.solver.STEP_GUARD): growth within a step
COURANT_USED = 0.2 * 1.05


def column(mu: float, dt_max: float, *, mode: str = "auto", bingham: bool = False, t_end: float = 20.0):
    """A 0.1 m x 0.1 m column in a 0.3 m tank (l0 = 1 cm, 100 fluid particles) of viscosity ``mu``:
    Newtonian, or bi-viscosity with mu_0 = mu, mu_p = mu / 100 and a yield value it exceeds."""
    fluid = {"density_kg_per_m3": 1000.0}
    effects = {"gravity": {}, "pressure": {}, "viscosity": {}}
    if bingham:
        effects["bingham"] = {"law": "bi_viscosity", "yield_stress_pa": 100.0, "plastic_viscosity_pa_s": 0.01 * mu,
                              "yield_point_r": 0.01}
    else:
        fluid["viscosity_pa_s"] = mu
    case = {"kind": "dam_break", "dimension": 2, "column_width_m": 0.1, "column_height_m": 0.1, "tank_length_m": 0.3}
    scene = mps_scene(case, effects=effects, fluid=fluid,
                      numerics={"l0_m": 0.01, "t_end_s": t_end, "dt_max_s": dt_max, "viscosity": mode})
    return build_simulation(scene)[0]


@pytest.mark.parametrize("bingham", [False, True], ids=["newtonian", "bi_viscosity"])
def test_viscosity_of_a_million_pa_s_at_one_second_steps_is_implicit_and_stable(bingham):
    """mu (or mu_0) = 1e6 Pa s at dt = 1 s: nu dt / l0^2 = 1e7, ten million times the explicit limit
    (0.9993): auto picks the implicit viscosity at every step; state finite, energy not growing, no
    particle lost, bulk number density within 2 %."""
    sim = column(1.0e6, 1.0, bingham=bingham)
    strain0, front0 = volume_strain(sim), sim.front_position()
    log = StepLog(sim)
    modes, diffusion = set(), []
    while sim.t < 20.0 - 1e-9:
        dt = log.step(20.0)
        modes.add(sim.runner.get("viscosity").last_mode)
        diffusion.append(float(sim.mu.max()) / 1000.0 * dt / 0.01 ** 2)
    f = log.figures()
    print("stiff viscosity", "bi-viscosity" if bingham else "newtonian", f, "D min", min(diffusion),
          "strain drift", volume_strain(sim) - strain0, "max speed", sim.max_speed(), "front moved",
          sim.front_position() - front0)
    assert modes == {"implicit"}
    assert min(diffusion) > 1e3                      # always far beyond the explicit limit of 0.9993
    assert log.finite
    assert f["fluid_count_change"] == 0
    assert f["energy_growth_J"] <= 1e-3 * f["released_J"] + 1e-12
    assert f["courant_used_max"] <= COURANT_USED
    assert abs(volume_strain(sim) - strain0) < 0.02
    if bingham:   # yielded (the bottom stress rho g h = 1 kPa exceeds 100 Pa): it slumps at ~1 mm/s
        assert sim.front_position() > front0 + 0.5 * 0.01 and sim.max_speed() > 1e-4
    else:         # creep at ~2e-5 m/s: dt_max = 1 s throughout
        assert f["steps"] == 20 and 0.0 < sim.max_speed() < 1e-4


def test_forced_explicit_viscosity_keeps_its_diffusion_limit_from_the_first_step():
    """viscosity = "explicit" with mu = 1e6 and dt_max = 1 s: every step, the first included, is at most
    D l0^2 / nu = 2e-8 s (before the fix the first step ran at dt_max and moved particles 2e10 l0)."""
    sim = column(1.0e6, 1.0, mode="explicit")
    limit = 0.2 * 0.01 ** 2 / 1.0e3
    log = StepLog(sim)
    steps = [log.step() for _ in range(25)]
    f = log.figures()
    print("forced explicit", f, "dt", steps[0], "limit", limit)
    assert sim.runner.get("viscosity").last_mode == "explicit"
    assert max(steps) <= limit * (1 + 1e-12)
    assert log.finite
    assert f["displacement_max_l0"] < 1e-6 and f["energy_growth_J"] <= 1e-12
    assert sim.max_speed() < 9.81 * sum(steps) * 1.001      # nothing faster than free fall


def test_a_diverged_state_stops_the_run_with_a_reason():
    """A non-finite fluid velocity ends the run with SimulationError (one line naming the step), not NaN steps."""
    sim = column(1.0, 1e-3)
    sim.step()
    sim.mu[3] = np.nan   # a NaN that every step makes again: shorter retries cannot help
    with pytest.raises(SimulationError, match=r"MPS run diverged: non-finite fluid velocity after step 2 "):
        sim.step()
    assert sim.totals["step_retries"] == 30  # mps.fluid.solver.MAX_STEP_RETRIES shorter tries first


def dam_break(dt_max: float):
    case = {"kind": "dam_break", "dimension": 2, "column_width_m": 0.146, "column_height_m": 0.292,
            "tank_length_m": 0.584}
    scene = mps_scene(case, effects={"gravity": {}, "pressure": {}, "viscosity": {}, "collision": {}},
                      fluid={"density_kg_per_m3": 1000.0, "viscosity_pa_s": 1.0e-3},
                      numerics={"l0_m": 0.0146, "t_end_s": 0.3, "dt_max_s": dt_max})
    return build_simulation(scene)[0]


def test_dam_break_with_dt_max_far_above_the_courant_limit():
    """dt_max = 0.05 s, 17 times the Courant step at 1 m/s: the guard retries the steps that would break
    the limit (before the fix the first step moved particles 1e5 l0 and the run crawled at 1e-7 s), the
    Courant number stays at 0.2 (+5 %), and the front at 0.3 s equals the dt_max = 1 ms run's within 0.1 a."""
    runs = {}
    for dt_max in (0.05, 1e-3):
        sim = dam_break(dt_max)
        strain0 = volume_strain(sim)
        log = StepLog(sim)
        log.run(0.3)
        runs[dt_max] = (sim, log.figures(), log, volume_strain(sim) - strain0)
    sim, f, log, strain = runs[0.05]
    ref_sim, ref, _, _ = runs[1e-3]
    print("dam break dt_max 0.05:", f, "strain drift", strain, "front", sim.front_position(), "reference:", ref,
          "front", ref_sim.front_position())
    assert log.finite
    assert f["retries"] > 0 and ref["retries"] == 0
    assert f["courant_chosen_max"] <= 0.2 * (1 + 1e-12)
    assert f["courant_used_max"] <= COURANT_USED and f["displacement_max_l0"] <= COURANT_USED
    assert f["fluid_count_change"] == 0
    assert f["energy_growth_J"] <= 0.01 * f["released_J"]
    assert abs(strain) < 0.03
    assert abs(sim.front_position() - ref_sim.front_position()) < 0.1 * 0.146
    assert sim.totals["collisions"] < 0.01 * sim.step_count * sim.n_fluid


def fillet_profile(x, *, slope_deg=30.0, wall_deg=80.0, radius=2.0, x_foot=12.0, x_wall=16.0):
    """A 30 degree slope, a level floor and an 80 degree counter-slope; both bends circular arcs."""
    a, b = np.radians(slope_deg), np.radians(wall_deg)
    z = np.zeros_like(x, dtype=float)
    t1 = radius * np.tan(a / 2)
    xa0, xa1 = x_foot - t1 * np.cos(a), x_foot + t1
    z[x < xa0] = (x_foot - x[x < xa0]) * np.tan(a)
    arc = (x >= xa0) & (x < xa1)
    z[arc] = radius - np.sqrt(radius ** 2 - (x[arc] - xa1) ** 2)
    t2 = radius * np.tan(b / 2)
    xb0, xb1 = x_wall - t2, x_wall + t2 * np.cos(b)
    arc = (x >= xb0) & (x < xb1)
    z[arc] = radius - np.sqrt(radius ** 2 - (x[arc] - xb0) ** 2)
    wall = x >= xb1
    z[wall] = radius - np.sqrt(radius ** 2 - (xb1 - xb0) ** 2) + (x[wall] - xb1) * np.tan(b)
    return z, xb1


def counter_slope(tmp_path, radius: float, l0: float = 0.2):
    """Water-like fluid (mu = 1 Pa s) released 1 m deep on the 30 degree part of the profile, 2-D."""
    dx = 0.25
    x = np.arange(0.0, 20.0 + dx / 2, dx)
    z, wall_start = fillet_profile(x, radius=radius)
    dem = write_dem(tmp_path / f"counter_slope_{radius:g}.tif", np.tile(z, (25, 1)), dx, 0.0, -3.0)
    scene = mps_scene(
        {"kind": "grid", "dimension": 2, "xmin_m": 0.0, "xmax_m": 20.0, "ymin_m": -3.0, "ymax_m": 3.0,
         "profile_start_m": [0.0, 0.0], "profile_end_m": [20.0, 0.0]},
        effects={"gravity": {}, "pressure": {}, "viscosity": {}, "collision": {}},
        fluid={"density_kg_per_m3": 1000.0, "viscosity_pa_s": 1.0},
        numerics={"l0_m": l0, "t_end_s": 4.0, "dt_max_s": 0.01, "settling_steps": 10, "settling_dt_s": 1e-4},
        terrain={"kind": "dem", "path": str(dem)},
        release={"kind": "rectangle", "xmin_m": 2.0, "xmax_m": 6.0, "ymin_m": -2.0, "ymax_m": 2.0,
                 "thickness_m": 1.0, "density_kg_per_m3": 1000.0})
    sim, setup = build_simulation(scene)
    sim.settle(10, 1e-4)
    return sim, setup, wall_start


def normal_heights(sim, setup) -> np.ndarray:
    """Distance of every fluid particle above the terrain along the normal, in l0."""
    x = sim.particles.x[:sim.n_fluid]
    z, grad, ok = setup.frame.height(x[:, 0])
    assert np.all(ok)
    return (x[:, 1] - z) / np.sqrt(1.0 + grad[:, 0] ** 2) / sim.config.l0


def test_fluid_running_into_an_80_degree_counter_slope_stays_above_the_terrain(tmp_path):
    """Fluid at ~10 m/s runs into a counter-slope that bends up to 80 degrees (bend radius 10 l0): it runs
    up the 80 degree wall and falls back; no particle ever gets more than l0/2 below the surface, none is
    lost, the energy does not grow (before the fix the band stopped short of the wall: the fluid fell
    through the terrain)."""
    sim, setup, wall_start = counter_slope(tmp_path, radius=2.0)
    log = StepLog(sim, after=setup.after_step)
    lowest, highest_on_wall = np.inf, -np.inf
    while sim.t < 4.0 - 1e-9:
        log.step(4.0)
        lowest = min(lowest, float(normal_heights(sim, setup).min()))
        x = sim.particles.x[:sim.n_fluid]
        on_wall = x[:, 0] > wall_start
        if np.any(on_wall):
            highest_on_wall = max(highest_on_wall, float(x[on_wall, 1].max()))
    f = log.figures()
    print("80 degree counter-slope:", f, "lowest normal height / l0", lowest, "highest point on the 80 deg wall",
          highest_on_wall, "removed", setup.removed, "below", setup.below)
    assert log.finite
    assert lowest > -0.5
    assert highest_on_wall > 2.0                     # it ran up the 80 degree part (which starts 0.95 m high)
    assert f["fluid_count_change"] == 0 and setup.removed == 0 and setup.below == 0
    assert f["courant_used_max"] <= COURANT_USED
    assert f["energy_growth_J"] <= 0.01 * f["released_J"]


def test_a_bend_too_sharp_for_the_terrain_band_is_reported_not_silent(tmp_path):
    """A bend of radius 2.5 l0 is beyond the band's resolution: the fluid that passes through the wall is
    removed and counted (fluid_below_terrain), never left falling below the terrain."""
    sim, setup, _ = counter_slope(tmp_path, radius=0.5)
    n0 = sim.n_fluid
    log = StepLog(sim, after=setup.after_step)
    log.run(4.0)
    print("sharp bend: fluid below terrain", setup.below, "of", n0)
    assert log.finite
    assert setup.below > 0 and setup.info["fluid_below_terrain"] == setup.below
    assert sim.n_fluid + setup.removed == n0
    assert normal_heights(sim, setup).min() > -5.0     # what remains is on or near the surface


def test_fluid_sliding_down_an_80_degree_plane_stays_on_it():
    """A release on an inclined plane of 80 degrees slides at nearly free fall, held by cos 80 = 0.17 g."""
    scene = mps_scene(
        {"kind": "grid", "dimension": 2, "xmin_m": 0.0, "xmax_m": 10.0, "ymin_m": -2.0, "ymax_m": 2.0,
         "profile_start_m": [0.0, 0.0], "profile_end_m": [10.0, 0.0]},
        effects={"gravity": {}, "pressure": {}, "viscosity": {}, "collision": {}},
        fluid={"density_kg_per_m3": 1000.0, "viscosity_pa_s": 1.0},
        numerics={"l0_m": 0.1, "t_end_s": 1.5, "dt_max_s": 0.01, "settling_steps": 10, "settling_dt_s": 1e-4},
        terrain={"kind": "inclined_plane", "length_m": 10.0, "width_m": 4.0, "slope_deg": 80.0, "spacing_m": 0.5,
                 "z0_m": 60.0},
        release={"kind": "rectangle", "xmin_m": 1.0, "xmax_m": 1.5, "ymin_m": -1.0, "ymax_m": 1.0,
                 "thickness_m": 0.5, "density_kg_per_m3": 1000.0})
    sim, setup = build_simulation(scene)
    sim.settle(10, 1e-4)
    log = StepLog(sim, after=setup.after_step)
    lowest = np.inf
    while sim.t < 1.5 - 1e-9:
        log.step(1.5)
        lowest = min(lowest, float(normal_heights(sim, setup).min()))
    f = log.figures()
    print("80 degree plane:", f, "lowest normal height / l0", lowest, "speed", sim.max_speed())
    assert log.finite and lowest > -0.5
    assert f["fluid_count_change"] == 0 and setup.removed == 0
    assert sim.max_speed() > 0.5 * 9.81 * np.sin(np.radians(80.0)) * 1.5   # it did slide, fast
    assert f["energy_growth_J"] <= 0.01 * f["released_J"]


def glide(dt_max: float):
    scene = load_scene("glide_box").with_values({
        "numerics.l0_m": 0.002, "numerics.dt_max_s": dt_max, "numerics.checkpoint_interval_steps": 0,
        "output.figures": False, "output.frames": False})
    sim, _ = build_simulation(scene)
    sim.settle(scene.numerics.settling_steps, scene.numerics.settling_dt_s)
    return scene, sim


def test_600_s_of_creep_at_the_largest_steps_the_solver_allows():
    """The glide box (l0 = 2 mm) for 600 s with dt_max = 100 s: the Courant limit cuts the steps to ~25 s
    (~25 steps). Tracer displacements are finite, grow monotonically, stay below the film solution
    u(y0) t (infinite film, same rheology and slip) and agree with a dt = 4 s run within 1 % of U_a."""
    scene, sim = glide(100.0)
    strain0 = volume_strain(sim)
    log = StepLog(sim)
    history = []
    while sim.t < 600.0 - 1e-9:
        log.step(600.0)
        m = sim.particles.marker[:sim.n_fluid] == 1
        history.append(sim.particles.x[:sim.n_fluid][m, 0] - sim.particles.x0[:sim.n_fluid][m, 0])
    history = np.array(history)
    f = log.figures()
    d = tracer_displacements(sim)
    _, fine = glide(4.0)
    fine.run(600.0)
    d_fine = tracer_displacements(fine)
    b = scene.effects.bingham
    y0 = sim.particles.x0[:sim.n_fluid][sim.particles.marker[:sim.n_fluid] == 1, -1]
    bound = 600.0 * film_velocity(
        y0, thickness=scene.case.block_height_m, density=scene.fluid.density_kg_per_m3, slope_deg=scene.case.slope_deg,
        law=b.law, tau_y=b.yield_stress_pa, mu_p=b.plastic_viscosity_pa_s, mu_0=b.plastic_viscosity_pa_s / b.yield_point_r,
        beta_s=scene.effects.wall_slip.beta_pa_s_per_m)
    print("600 s creep:", f, d, "dt 4 s:", d_fine, "fine steps", fine.step_count, "bound / displacement",
          bound / history[-1], "strain drift", volume_strain(sim) - strain0)
    assert log.finite and f["fluid_count_change"] == 0
    assert 15 <= f["steps"] <= 40
    assert f["courant_used_max"] <= COURANT_USED
    assert np.all(np.diff(history, axis=0) >= 0.0)                       # monotone down the slope
    assert np.all(history[-1] <= bound) and np.all(history[-1] >= 0.5 * bound)
    assert abs(d["U_a_m"] - d_fine["U_a_m"]) < 0.01 * d_fine["U_a_m"]
    assert abs(d["U_g_m"] - d_fine["U_g_m"]) < 0.01 * d_fine["U_a_m"]
    assert f["energy_growth_J"] <= 1e-3 * f["released_J"]
    assert abs(volume_strain(sim) - strain0) < 0.01
