"""Well-balancing: states at rest stay at rest to round-off (docs/flow.md, "At rest")."""

import numpy as np

from dem_terrains import Bowl, Terrain
from flowcase import model
from runout.flow import kernels as K
from runout.flow.testing import plane, terrain_from_array


def rough_dem(n=41, dx=5.0, seed=3):
    rng = np.random.default_rng(seed)
    z = plane(n, n, dx, 8.0) + rng.normal(0.0, 0.15, (n, n))
    return terrain_from_array(z, dx)


def test_pile_on_rough_dem_stays_at_rest_exactly():
    # a 1.5 m pile on an 8 degree rough plane, mu = 0.6: friction holds every face jump and cell slope
    t = rough_dem()
    x, y = t.node_xy()
    r2 = (x - 100) ** 2 + (y - 100) ** 2
    h = np.where(r2 < 30 ** 2, 1.5 * (1 - r2 / 30 ** 2) + 0.01, 0.0)
    m = model(t, {"coulomb_friction": {"mu": 0.6}}, t_max_s=20.0, stop_kinetic_energy_fraction=0.0)
    res = m.run(h)
    assert res.summary["end_reason"] == "at_rest"
    assert res.peak_speed_mps.max() == 0.0
    np.testing.assert_allclose(res.final_thickness_m, h * (t.nodata_mask == 0), rtol=0, atol=1e-12)


def test_lake_in_a_bowl_stays_at_rest_to_round_off():
    # without friction the state at rest is eta = z + cos^2(theta) H = const (the slope-normal lake)
    t = Terrain.from_analytic(Bowl(radius_m=200.0, length_m=300.0, width_m=300.0, spacing_m=5.0))
    m = model(t, {"coulomb_friction": {"mu": 0.0}}, t_max_s=3.0, stop_kinetic_energy_fraction=0.0)
    c2 = m.geo[K.G_C2].reshape(-1)
    z = m.geo[K.G_Z].reshape(-1)
    eta = z.min() + 12.0
    D = np.maximum(eta - z, 0.0)
    h = D / c2 * np.sqrt(c2)          # slope-normal thickness h = c H, H = D / c^2
    res = m.run(h)
    assert res.summary["end_time_s"] == 3.0
    assert res.final_speed_mps.max() < 1e-9
    assert np.abs(res.final_thickness_m - h).max() < 1e-9
