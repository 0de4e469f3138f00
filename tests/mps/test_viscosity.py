"""Explicit viscosity is unstable just above its diffusion limit; implicit viscosity is stable at 1e6."""

import itertools

import numpy as np
import pytest

from mps.fluid.config import SolverConfig
from mps.fluid.geometry import fluid_block
from mps.fluid.solver import Simulation
from mps.fluid.weights import LatticeConstants
from runout.adapters.mps.effects import BuildContext, build_stages, effects_from_dict, filled_slots

N = 16
L0 = 1e-3
NU = 1e-3  # m^2/s (mu = 1 Pa s, rho = 1000)


def explicit_limit(dim: int) -> float:
    """Largest stable nu dt / l0^2 of explicit Euler with the MPS Laplacian on the periodic lattice.

    Euler is stable iff dt nu |L(k)| <= 2 for every lattice wave vector k, with the symbol
    L(k) = 2d/(lambda n0) sum_j w_j (cos(k . r_j) - 1).
    """
    k = LatticeConstants.build(dim, 1.0)
    reach = int(np.ceil(k.re_lap))
    offsets = np.array([o for o in itertools.product(range(-reach, reach + 1), repeat=dim)
                        if 0 < np.linalg.norm(o) < k.re_lap], dtype=float)
    w = k.re_lap / np.linalg.norm(offsets, axis=1) - 1.0
    worst = 0.0
    for kk in itertools.product(range(N), repeat=dim):
        kv = 2 * np.pi * np.array(kk) / N
        worst = max(worst, -k.laplacian_factor * np.sum(w * (np.cos(offsets @ kv) - 1.0)))
    return 2.0 / worst


def periodic_block(mode: str, diffusion_number: float, rng, limit: float = 10.0) -> Simulation:
    dt = diffusion_number * L0 ** 2 / NU
    cfg = SolverConfig(dim=2, l0=L0, density=1000.0, periodic=(True, True), box_lo=(0.0, 0.0),
                       box_length=(N * L0, N * L0), dt_max=dt, viscosity_mode=mode, diffusion_number=limit,
                       viscosity_tol=1e-12)
    effects = effects_from_dict({"viscosity": {}})
    stages = build_stages(effects, BuildContext(cfg, np.zeros(2), filled_slots(effects)))
    sim = Simulation(fluid_block([0, 0], [N * L0, N * L0], L0), cfg, stages, viscosity=1.0)
    sim.particles.u[:] = 1e-9 * rng.standard_normal(sim.particles.u.shape)
    return sim


def amplitude(sim):
    u = sim.particles.u
    return float(np.max(np.abs(u - u.mean(axis=0))))


def test_the_explicit_limit_of_the_mps_laplacian():
    # 2.1/3.1 lattice: the checkerboard mode limits explicit Euler at nu dt / l0^2 = 0.999
    assert explicit_limit(2) == pytest.approx(0.99928, abs=1e-4)


@pytest.mark.parametrize("factor, grows", [(0.97, False), (1.03, True)])
def test_explicit_viscosity_blows_up_just_above_its_limit(factor, grows, rng):
    sim = periodic_block("explicit", factor * explicit_limit(2), rng)
    start = amplitude(sim)
    for _ in range(300):
        sim.step()
    ratio = amplitude(sim) / start
    assert sim.runner.get("viscosity").last_mode == "explicit"
    if grows:
        assert ratio > 1e2  # the checkerboard mode grows by (1 + 2 * 0.03)^n
    else:
        assert ratio < 1.0


def test_implicit_viscosity_is_stable_at_diffusion_number_one_million(rng):
    sim = periodic_block("implicit", 1e6, rng)
    start = amplitude(sim)
    for _ in range(20):
        sim.step()
    assert sim.runner.get("viscosity").last_mode == "implicit"
    # backward Euler damps every mode by 1/(1 + dt nu |L(k)|): the noise is gone, the mean flow stays
    assert amplitude(sim) < 1e-6 * start
    assert np.all(np.isfinite(sim.particles.u))


def test_auto_switches_to_implicit_above_the_diffusion_number(rng):
    low = periodic_block("auto", 0.1, rng, limit=0.2)
    low.step()
    high = periodic_block("auto", 5.0, rng, limit=0.2)
    high.step()
    assert low.runner.get("viscosity").last_mode == "explicit"
    assert high.runner.get("viscosity").last_mode == "implicit"
