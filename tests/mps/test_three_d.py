"""The same solver in 3-D: an unyielded film with slip on the periodic incline and the glide box."""

import numpy as np
from mps_factory import scene_dict

from mps.fluid.measure import tracer_displacements
from runout.adapters.mps.build import build_simulation
from runout.adapters.mps.references import film_reference
from runout.scene.load import load_scene, validate


def test_three_dimensional_film_matches_the_closed_form():
    """h = 8 l0, periodic along and across the slope: L-inf of u/u_surface below 3 %, no cross flow."""
    l0 = 1e-3
    effects = {"gravity": {}, "pressure": {}, "viscosity": {},
               "bingham": {"yield_stress_pa": 1000.0, "plastic_viscosity_pa_s": 20.0, "yield_point_r": 0.01},
               "wall_slip": {"beta_pa_s_per_m": 1e5}}
    scene = validate(scene_dict({"kind": "film", "dimension": 3, "thickness_m": 8 * l0, "length_m": 8 * l0,
                                 "width_m": 8 * l0, "slope_deg": 30.0},
                                effects=effects, numerics={"l0_m": l0, "t_end_s": 20.0, "dt_max_s": 2.0}))
    sim, _ = build_simulation(scene)
    sim.run(scene.numerics.t_end_s)
    x, u = sim.particles.x[:sim.n_fluid], sim.particles.u[:sim.n_fluid]
    ref = film_reference(scene, x[:, 2])
    error = np.max(np.abs(u[:, 0] - ref)) / ref.max()
    print(f"3-D film: L-inf(u/u_s) = {error:.4f}")
    assert error < 0.03
    assert np.max(np.abs(u[:, 1])) < 0.01 * ref.max()


def test_three_dimensional_glide_box_creeps_down_the_slope():
    scene = load_scene("glide_box").with_values({"case.dimension": 3, "numerics.l0_m": 0.004,
                                                 "numerics.t_end_s": 40.0, "numerics.dt_max_s": 4.0,
                                                 "case.upslope_gap_m": 0.008, "case.block_height_m": 0.012,
                                                 "case.block_width_m": 0.056, "case.box_width_m": 0.064,
                                                 "output.figures": False, "output.frames": False})
    sim, setup = build_simulation(scene)
    sim.settle(scene.numerics.settling_steps, scene.numerics.settling_dt_s)
    sim.run(scene.numerics.t_end_s)
    d = tracer_displacements(sim)
    assert d["tracer_particles"] == 3  # one column through the centre: 12 mm / 4 mm
    assert d["U_a_m"] > d["U_g_m"] > 0.0  # the surface creeps faster than the base glides
    assert np.all(sim.mu == 2.5e4)  # unyielded
    assert sim.particles.x.shape[1] == 3
