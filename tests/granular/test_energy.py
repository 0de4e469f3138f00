"""Energy bookkeeping: kinetic + potential + elastic + dissipated stays constant to O(dt)."""

from __future__ import annotations

import pytest
from granular_factory import friction_effects, granular_scene

from runout.adapters.granular.simulation import Simulation


def collapse(fraction: float, *, rolling=True, t_end=0.1):
    """A 2-D column of ~100 polydisperse disks collapsing: contacts, sliding, rolling, gravity."""
    effects = friction_effects(mu=0.5, tc=1e-3, e=0.5,
                               rolling={"shape_beta": 0.5, "critical_angle_zeta": 1.0} if rolling else None)
    scene = granular_scene({"kind": "repose", "material": "g", "column_width_m": 0.008, "column_height_m": 0.012},
                           effects, dimension=2,
                           materials={"g": {"diameter_m": 1e-3, "density_kg_per_m3": 1000.0, "diameter_spread": 0.1}},
                           numerics={"t_end_s": t_end, "time_step_fraction": fraction, "speed_step_fraction": 0.2})
    sim = Simulation(scene)
    start = sim.solver.energies()
    worst, released = 0.0, 0.0
    for _ in range(40):
        sim.advance(sim.main_steps // 40)
        now = sim.solver.energies()
        worst = max(worst, abs(now["energy_total_J"] - start["energy_total_J"]))
        released = max(released, start["potential_J"] - now["potential_J"])
    return sim, worst / released, sim.solver.energies()


def test_energy_balance_is_first_order_in_dt():
    """Error relative to the potential energy released: 1.5 % at 1/50 of the contact time, halving with dt."""
    coarse_sim, coarse, _ = collapse(0.04)
    fine_sim, fine, energies = collapse(0.02)
    assert fine_sim.dt == pytest.approx(0.5 * coarse_sim.dt)
    assert fine < 0.02
    assert 1.6 < coarse / fine < 2.5
    # every channel of the budget took part
    for key in ("kinetic_translational_J", "kinetic_rotational_J", "elastic_J", "dissipated_damping_J",
                "dissipated_sliding_J", "dissipated_rolling_J"):
        assert energies[key] > 0.0, key
    assert energies["dissipated_twisting_J"] == 0.0


def test_elastic_frictionless_collisions_conserve_energy():
    """Restitution 1 and mu = 0: only kinetic, potential and elastic energy, error below 0.1 %."""
    effects = friction_effects(mu=0.0, tc=1e-3, e=1.0)
    scene = granular_scene({"kind": "repose", "material": "g", "column_width_m": 0.006, "column_height_m": 0.01},
                           effects, dimension=2, numerics={"t_end_s": 0.05, "time_step_fraction": 0.02})
    sim = Simulation(scene)
    start = sim.solver.energies()
    sim.advance(sim.main_steps)
    end = sim.solver.energies()
    released = start["potential_J"] - end["potential_J"]
    assert released > 0
    assert abs(end["energy_total_J"] - start["energy_total_J"]) < 1e-3 * released
    assert end["dissipated_damping_J"] == 0.0 and end["dissipated_sliding_J"] == 0.0
