"""Single contacts: restitution against the clipped spring-dashpot ODE, Hertz duration, symmetry."""

from __future__ import annotations

import math

import numpy as np
import pytest
from granular_factory import friction_effects, granular_scene
from scipy.integrate import solve_ivp

from mps.granular import materials as M
from runout.adapters.granular.simulation import Simulation


def clipped_restitution_ode(e_target: float) -> float:
    """The clipped law by integrating the ODE finely (independent of the closed form)."""
    z = M.damping_ratio(e_target)

    def rhs(t, y):
        return [y[1], -y[0] - 2 * z * y[1]]

    def released(t, y):
        return y[0] + 2 * z * y[1]

    released.terminal, released.direction = True, -1
    sol = solve_ivp(rhs, (1e-12, 10.0), [1e-12, 1.0], events=released, rtol=1e-11, atol=1e-13)
    return -sol.y_events[0][0][1]


@pytest.mark.parametrize("target, published", [(0.2, 0.325), (0.5, 0.550), (0.8, 0.808), (0.95, 0.9505)])
def test_clipped_restitution_reference(target, published):
    """The clipped law rebounds faster than its target (physics.md: 0.2 -> 0.325)."""
    closed = M.clipped_restitution(target)
    assert closed == pytest.approx(clipped_restitution_ode(target), abs=1e-7)
    assert closed == pytest.approx(published, abs=6e-4)  # the table is rounded to 3-4 digits


@pytest.mark.parametrize("target", [0.2, 0.5, 0.8, 0.95])
def test_wall_restitution_matches_clipped_ode(target):
    """A sphere thrown at a wall without gravity rebounds at the clipped-ODE ratio within 0.3 %."""
    scene = granular_scene({"kind": "single_particle", "material": "g", "height_m": 0.5e-3 + 1e-7,
                            "speed_normal_m_per_s": -0.1},
                           friction_effects(e=target, gravity=False),
                           numerics={"t_end_s": 3e-3, "time_step_fraction": 0.005})
    sim = Simulation(scene)
    sim.advance(sim.main_steps)
    measured = sim.solver.p.v[0, 2] / 0.1
    assert measured == pytest.approx(M.clipped_restitution(target), rel=3e-3)


def test_pair_restitution_uses_effective_mass():
    """Two equal spheres (m* = m/2) collide head on with the same clipped restitution."""
    scene = granular_scene({"kind": "particle_pair", "material": "g", "approach_speed_m_per_s": 0.2},
                           friction_effects(e=0.5, gravity=False),
                           numerics={"t_end_s": 2e-3, "time_step_fraction": 0.005}, dimension=2)
    sim = Simulation(scene)
    sim.advance(sim.main_steps)
    p = sim.solver.p
    assert (p.v[1, 0] - p.v[0, 0]) / 0.2 == pytest.approx(M.clipped_restitution(0.5), rel=3e-3)
    # momentum is conserved exactly (action and reaction are the same numbers)
    assert p.mass[0] * p.v[0, 0] + p.mass[1] * p.v[1, 0] == 0.0


def contact_duration(sim, radius=0.5e-3) -> float:
    """Time the sphere overlaps the floor, from linearly interpolated crossings of z = R."""
    t, z = [sim.solver.time], [sim.solver.p.x[0, 2]]
    while sim.steps < sim.total_steps:
        sim.advance(1)
        t.append(sim.solver.time)
        z.append(sim.solver.p.x[0, 2])
    t, z = np.array(t), np.array(z) - radius
    crossings = [t[k] - z[k] * (t[k + 1] - t[k]) / (z[k + 1] - z[k])
                 for k in range(len(z) - 1) if (z[k] > 0) != (z[k + 1] > 0)]
    assert len(crossings) == 2
    return crossings[1] - crossings[0]


def test_contact_time_sets_the_linear_stiffness():
    """The damped half period of the spring equals the contact time given (e = 1: no clipping)."""
    tc = 1e-3
    scene = granular_scene({"kind": "single_particle", "material": "g", "height_m": 0.5e-3 + 1e-7,
                            "speed_normal_m_per_s": -0.1},
                           friction_effects(tc=tc, e=1.0, gravity=False),
                           numerics={"t_end_s": 2 * tc, "time_step_fraction": 0.005})
    sim = Simulation(scene)
    assert contact_duration(sim) == pytest.approx(tc, rel=1e-3)
    assert sim.solver.p.v[0, 2] == pytest.approx(0.1, rel=1e-4)


def test_hertz_contact_duration():
    """Hertz impact without damping lasts 2.9432 delta_max / v (Johnson 1985, sec. 11.4).

    delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5), i.e. 2.868 (m*^2 / (R* E*^2 v))^(1/5).
    """
    e_star = 1e6
    scene = granular_scene({"kind": "single_particle", "material": "g", "height_m": 0.5e-3 + 1e-7,
                            "speed_normal_m_per_s": -0.1},
                           {"contact": {"law": "hertz", "effective_modulus_Pa": e_star, "restitution": 1.0},
                            "sliding_friction": {"mu": 0.5}},
                           numerics={"t_end_s": 3e-4, "time_step_fraction": 0.01, "max_speed_m_per_s": 0.1})
    sim = Simulation(scene)
    p = sim.solver.p
    m, r = float(p.mass[0]), 0.5e-3
    delta_max = (15 * m * 0.1 ** 2 / (16 * e_star * math.sqrt(r))) ** 0.4
    expected = 2.9432 * delta_max / 0.1
    assert contact_duration(sim) == pytest.approx(expected, rel=2e-3)
    assert p.v[0, 2] == pytest.approx(0.1, rel=1e-3)
