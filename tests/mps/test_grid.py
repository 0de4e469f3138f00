"""The grid case: fluid seeded from a release on a Landlab grid over a terrain wall band."""

import numpy as np
import pytest

from runout.adapters.mps.build import build_simulation
from runout.scene.load import load_scene

pytest.importorskip("dem_terrains")


def grid_scene(**values):
    values = {"output.figures": False, "output.frames": False, **values}
    return load_scene("grid").with_values(values)


def test_seeding_follows_the_release_volume_and_the_band_stays_small():
    scene = grid_scene()
    sim, setup = build_simulation(scene)
    l0 = scene.numerics.l0_m
    # release: 10 m of map length on a 30 degree plane, 1 m thick normal to the slope
    area = 10.0 / np.cos(np.deg2rad(30.0)) * 1.0
    assert sim.n_fluid * l0 ** 2 == pytest.approx(area, rel=0.08)
    # every fluid particle stands above the terrain, the first layer half a spacing above it
    x = sim.particles.x[:sim.n_fluid]
    z, _, ok = setup.frame.height(x[:, 0])
    assert np.all(ok)
    normal_height = (x[:, 1] - z) * np.cos(np.deg2rad(30.0))
    assert normal_height.min() == pytest.approx(0.5 * l0, abs=1e-9)
    # the terrain wall is a band under the fluid, not the whole 60 m profile
    walls = len(sim.particles) - sim.n_fluid
    whole_profile = (40.0 / np.cos(np.deg2rad(30.0)) + 20.0) / l0 * setup.layers
    assert walls < 0.4 * whole_profile
    wall_x = sim.particles.x[sim.n_fluid:, 0]
    assert wall_x.max() - wall_x.min() < 20.0  # release (10 m) + margins (2 x 3 m) + tile rounding


def test_the_band_grows_with_the_flow_and_the_fluid_stays_on_the_terrain():
    scene = grid_scene(**{"numerics.t_end_s": 2.5})
    sim, setup = build_simulation(scene)
    tiles0 = len(setup.tiles)
    front0 = sim.front_position()
    sim.settle(scene.numerics.settling_steps, scene.numerics.settling_dt_s)
    sim.run(scene.numerics.t_end_s, lambda s, dt: setup.after_step(s))
    assert sim.front_position() > front0 + 3.0  # it flowed down the slope
    assert len(setup.tiles) > tiles0  # and the band followed
    x = sim.particles.x[:sim.n_fluid]
    wall_x = sim.particles.x[sim.n_fluid:, 0]
    assert wall_x.max() > x[:, 0].max()  # the wall reaches beyond the front
    z, _, _ = setup.frame.height(x[:, 0])
    assert np.all(x[:, 1] - z > 0.0)
    assert sim.totals["collisions"] < 0.05 * sim.step_count * sim.n_fluid


def test_three_dimensional_seeding_on_the_grid():
    import copy

    from runout.scene.load import validate

    raw = copy.deepcopy(grid_scene().raw)
    raw["case"].pop("profile_start_m")
    raw["case"].pop("profile_end_m")
    raw["case"]["dimension"] = 3
    raw["numerics"]["l0_m"] = 0.5
    scene = validate(raw, source="grid3d")
    sim, setup = build_simulation(scene)
    l0 = 0.5
    # release 10 m x 10 m on the map, 1 m thick normal to the 30 degree slope: 2 layers of particles
    volume = 10.0 / np.cos(np.deg2rad(30.0)) * 10.0 * 1.0
    assert sim.n_fluid * l0 ** 3 == pytest.approx(volume, rel=0.12)
    walls = len(sim.particles) - sim.n_fluid
    window_columns = (40.0 / np.cos(np.deg2rad(30.0)) + 20.0) * 20.0 / l0 ** 2
    assert walls < 0.5 * window_columns * setup.layers
    assert sim.config.dim == 3 and sim.particles.x.shape[1] == 3
