"""Granular hard cases: extreme rolling-resistance shape parameter beta, very stiff and very soft contacts.

Every case asserts a finite state (positions, velocities, spins), bounded overlaps (no grain through the
floor or through another grain: largest overlap in smallest radii), the energy balance (kinetic +
potential + elastic + dissipated, as the model books it, never grows by more than a stated fraction of
the potential energy released or of the input energy) and conservation where it holds exactly (linear
and angular momentum of a free cloud). Where a run cannot go on it stops with a one-line error, not NaN.

All runs are 2-D (disks) and use one law combination (linear contact, Coulomb sliding, Jiang rolling:
one contact kernel to compile). Figures: docs/stability.md.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from granular_factory import granular_scene
from scipy.spatial import cKDTree

from mps.granular import materials as M
from mps.granular.particles import ParticleArrays
from mps.granular.solver import GranularSolver
from mps.granular.timestep import choose_time_step
from mps.granular.walls import WallSet
from runout.adapters.granular.effects import law_names
from runout.adapters.granular.simulation import Simulation
from runout.errors import InputError, SimulationError

G = 9.81
GRAIN = {"diameter_m": 1e-3, "density_kg_per_m3": 1000.0, "diameter_spread": 0.1}
R_MIN = 0.45e-3                      # smallest radius of GRAIN
COLUMN = {"kind": "repose", "material": "g", "column_width_m": 0.008, "column_height_m": 0.012}  # 97 disks


def effects(*, tc=1e-3, stiffness=None, e=0.5, mu=0.5, beta=0.5, zeta=1.0, mu_r=None, gravity=True) -> dict:
    contact = {"restitution": e, **({"stiffness_N_per_m": stiffness} if stiffness else {"contact_time_s": tc})}
    rolling = {"shape_beta": beta, **({"mu_r": mu_r} if mu_r is not None else {"critical_angle_zeta": zeta})}
    out = {"contact": contact, "sliding_friction": {"mu": mu}, "rolling_resistance": rolling}
    if gravity:
        out["gravity"] = {}
    return out


def scene(case: dict, effect_tables: dict, grain: dict = GRAIN, **numerics):
    """The 2-D scenes of these tests (seed 2024, one grain material ``g``)."""
    return granular_scene(case, effect_tables, dimension=2, materials={"g": dict(grain)}, numerics=numerics,
                          seed=2024)


def finite(solver) -> bool:
    p = solver.p
    return bool(np.isfinite(p.x).all() and np.isfinite(p.v).all() and np.isfinite(p.w).all())


def overlaps(solver, floor=True) -> tuple[float, float]:
    """Largest overlap with the floor y = 0 and between two grains, in radii of the smaller one."""
    p = solver.p
    x = p.x[:, :2]
    pairs = cKDTree(x).query_pairs(2.0 * float(p.radius.max()), output_type="ndarray")
    between = 0.0
    if len(pairs):
        i, j = pairs[:, 0], pairs[:, 1]
        gap = p.radius[i] + p.radius[j] - np.linalg.norm(x[i] - x[j], axis=1)
        between = float(np.max(gap / np.minimum(p.radius[i], p.radius[j])))
    wall = float(np.max((p.radius - x[:, 1]) / p.radius)) if floor else 0.0
    return wall, between


def watch(sim: Simulation, steps: int, chunks: int = 40, floor=True) -> dict:
    """Advance ``steps`` in ``chunks``, tracking the energy balance, overlaps and finiteness."""
    solver = sim.solver
    start = solver.energies()
    growth, released, wall, between, ok = -math.inf, 0.0, 0.0, 0.0, True
    done = 0
    for k in range(chunks):
        n = (steps * (k + 1)) // chunks - done
        sim.advance(n)
        done += n
        now = solver.energies()
        growth = max(growth, now["energy_total_J"] - start["energy_total_J"])
        released = max(released, start["potential_J"] - now["potential_J"])
        w, b = overlaps(solver, floor)
        wall, between = max(wall, w), max(between, b)
        ok &= finite(solver)
    return {"steps": steps, "dt_s": solver.dt, "energy_growth_J": growth, "released_J": released,
            "growth_over_released": growth / released if released > 0 else math.nan,
            "floor_overlap_R": wall, "pair_overlap_R": between, "finite": ok, "end": solver.energies()}


def rolling_rate_at_wall_2d(beta: float, tc: float, e: float, radius: float) -> float:
    r"""Fastest rate of the rolling oscillator of a disk on a wall (physics.md 3; 2-D contact width):
    :math:`k_r = k_n B^2/12`, :math:`c_r = \gamma_n B^2/12`, :math:`B = 2\beta R`, inertia
    :math:`I = m R^2/2`; over-damped (:math:`\zeta_r > 1`) its fast eigenvalue is
    :math:`\omega_0(\zeta_r + \sqrt{\zeta_r^2 - 1})`."""
    m = float(M.particle_mass(1000.0, radius, 2))
    inertia = 0.5 * m * radius ** 2
    kn = m * (math.pi ** 2 + math.log(e) ** 2) / tc ** 2
    zeta_d = -math.log(e) / math.sqrt(math.pi ** 2 + math.log(e) ** 2)
    gn = 2.0 * zeta_d * math.sqrt(m * kn)
    geometry = (2.0 * beta * radius) ** 2 / 12.0
    omega0 = math.sqrt(kn * geometry / inertia)
    zeta = gn * geometry / inertia / (2.0 * omega0)
    return omega0 if zeta <= 1 else omega0 * (zeta + math.sqrt(zeta * zeta - 1.0))


# -- extreme beta ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("beta", [5.0, 10.0])
def test_large_beta_rolling_mode_shortens_the_step_and_the_collapse_stays_balanced(beta):
    """beta = 5 and 10: the rolling mode of a grain on the floor is the stiffest and over-damped, its
    rate grows towards beta^2; the automatic step is 0.05 pi / rate (closed form to 1e-9), 4.1 times
    (beta = 5) and 26 times (beta = 10) shorter than the normal mode's. A 97-disk column collapses for
    0.05 s: finite, energy growth below 1 % of the released potential energy, overlaps below 0.3 R
    (the impact estimate of this contact at the drop speed 0.49 m/s is 0.25 R)."""
    sim = Simulation(scene(COLUMN, effects(beta=beta), t_end_s=0.05))
    expected = 0.05 * math.pi / rolling_rate_at_wall_2d(beta, 1e-3, 0.5, R_MIN)
    normal = choose_time_step(sim.table, 2, "linear", ("tangential",), fraction=0.05, speed_scale=1e-6)
    f = watch(sim, sim.main_steps)
    print(f"beta {beta}: stiffest {sim.time_step.stiffest_mode}, dt {sim.dt:.4g} s = normal-mode dt / "
          f"{normal.dt_s / sim.dt:.1f}; steps {f['steps']}, energy growth / released {f['growth_over_released']:.2e}, "
          f"floor overlap {f['floor_overlap_R']:.3g} R, pair overlap {f['pair_overlap_R']:.3g} R, "
          f"rolling dissipated / released {f['end']['dissipated_rolling_J'] / f['released_J']:.3f}")
    assert sim.time_step.stiffest_mode == "rolling g-wall"
    assert sim.dt == pytest.approx(expected, rel=1e-9)
    assert normal.dt_s / sim.dt > 3.0
    assert f["finite"]
    assert f["growth_over_released"] < 0.01
    assert f["floor_overlap_R"] < 0.3 and f["pair_overlap_R"] < 0.3
    assert f["end"]["dissipated_rolling_J"] > 0.0


def test_a_step_from_the_normal_mode_alone_creates_energy_at_large_beta():
    """The control: the same beta = 10 collapse stepped at the normal mode's dt (what a solver that
    ignores the rolling mode would take) creates more energy than gravity releases."""
    sim = Simulation(scene(COLUMN, effects(beta=10.0), t_end_s=0.05))
    naive = choose_time_step(sim.table, 2, "linear", ("tangential",), fraction=0.05, speed_scale=1e-6).dt_s
    sim.solver.dt = naive
    f = watch(sim, int(round(0.05 / naive)))
    print(f"beta 10 at the normal-mode dt {naive:.4g} s: energy growth / released {f['growth_over_released']:.2f}")
    assert f["growth_over_released"] > 1.0


@pytest.mark.parametrize("rolling", [{"zeta": 1.0}, {"mu_r": 0.1}], ids=["zeta", "mu_r"])
def test_vanishing_beta_leaves_no_rolling_resistance_and_no_nan(rolling):
    """beta = 1e-6: with zeta given, the yield moment (zeta F_n beta r / 6) vanishes; with mu_r given,
    zeta = 3 mu_r / beta = 3e5 while k_r ~ beta^2 vanishes (0 x infinity limits in the law). Both run
    finite at the normal mode's step, the energy growth stays below 5 % of the released (the scheme's
    first-order error at the default step, 3-4 %: docs/granular.md), and the rolling law takes out at
    most 1e-6 of the released energy; overlaps below 0.3 R."""
    sim = Simulation(scene(COLUMN, effects(beta=1e-6, **rolling), t_end_s=0.05))
    normal = choose_time_step(sim.table, 2, "linear", ("tangential",), fraction=0.05, speed_scale=sim.time_step.speed_scale_m_per_s)
    f = watch(sim, sim.main_steps)
    ratio = f["end"]["dissipated_rolling_J"] / f["released_J"]
    print(f"beta 1e-6 ({rolling}): dt {sim.dt:.4g} s, energy growth / released {f['growth_over_released']:.2e}, "
          f"rolling dissipated / released {ratio:.2e}, floor overlap {f['floor_overlap_R']:.3g} R")
    assert sim.dt == pytest.approx(normal.dt_s, rel=1e-12)
    assert f["finite"]
    assert f["growth_over_released"] < 0.05
    assert 0.0 <= ratio < 1e-6
    assert f["floor_overlap_R"] < 0.3 and f["pair_overlap_R"] < 0.3


# -- extreme stiffness ----------------------------------------------------------------------------------
def test_very_stiff_contact_impact_resolves_with_the_automatic_step():
    """k = 1e11 N/m (contact time 9.4 ns for a 1 mm disk), impact at 1 m/s with gravity, friction and
    rolling resistance: dt = 0.05 pi / (sqrt(2) omega0) (the grain pair's normal mode, to 1e-12), the rebound
    ratio equals the clipped spring-dashpot's 0.5503 within 1 %, the largest overlap equals
    v/omega0 exp(-z phi / sqrt(1 - z^2)) within 2 %, and the energy balance closes to 3 % of the
    impact energy (the bookkeeping's first-order error at dt = t_c / 29: 1.8 %)."""
    stiffness = 1e11
    case = {"kind": "single_particle", "material": "g", "height_m": 0.5e-3 + 1e-9, "speed_normal_m_per_s": -1.0}
    sim = Simulation(scene(case, effects(stiffness=stiffness, beta=0.5), {**GRAIN, "diameter_spread": 0.0},
                           t_end_s=1.0e-7))
    m = float(sim.solver.p.mass[0])
    radius = float(sim.solver.p.radius[0])
    omega0 = math.sqrt(stiffness / m)
    z = M.damping_ratio(0.5)
    # the step covers every pair of the table: two such grains (m* = m/2) ring sqrt(2) faster than one on the wall
    assert sim.time_step.stiffest_mode == "normal g-g"
    assert sim.dt == pytest.approx(0.05 * math.pi / (math.sqrt(2.0) * omega0), rel=1e-12)   # under-damped
    e0 = sim.solver.energies()
    deepest, finite_all = 0.0, True
    while sim.steps < sim.main_steps:
        sim.advance(1)
        deepest = max(deepest, radius - float(sim.solver.p.x[0, 1]))
        finite_all &= finite(sim.solver)
    rebound = float(sim.solver.p.v[0, 1])
    e1 = sim.solver.energies()
    phi = math.atan(math.sqrt(1 - z * z) / z)
    expected_depth = 1.0 / omega0 * math.exp(-z * phi / math.sqrt(1 - z * z))
    balance = (e1["energy_total_J"] - e0["energy_total_J"]) / (0.5 * m)
    contact_time = math.pi / (omega0 * math.sqrt(1 - z * z))
    print(f"stiff impact k = 1e11 N/m: contact time {contact_time:.3g} s, dt {sim.dt:.3g} s ({sim.main_steps} steps), rebound {rebound:.5f} "
          f"(clipped ODE {M.clipped_restitution(0.5):.5f}), overlap {deepest:.4g} m = {deepest / radius:.2e} R "
          f"(expected {expected_depth:.4g}), energy balance {balance:.2e} of the impact energy")
    assert finite_all
    assert rebound == pytest.approx(M.clipped_restitution(0.5), rel=0.01)
    assert deepest == pytest.approx(expected_depth, rel=0.02)
    assert abs(balance) < 0.03


def test_very_stiff_column_collapse():
    """contact_time_s = 1e-5 (100 times stiffer than the 1e-3 of the granular tests, dt = 4.9e-7 s):
    0.01 s of the collapse; finite, overlaps below 1 % of a radius; the energy growth is first order in
    the step (ratio 1.6-2.5 from time_step_fraction 0.05 to 0.025) and below 7 % / 4 % of the released
    (measured: at a given fraction the relative error of this pack grows with the stiffness, 0.4 % at
    1e-3 s, 1.1 % at 1e-4 s, 5.8 % at 1e-5 s)."""
    runs = {}
    for fraction in (0.05, 0.025):
        sim = Simulation(scene(COLUMN, effects(tc=1e-5, beta=0.5), t_end_s=0.01, time_step_fraction=fraction))
        runs[fraction] = (sim, watch(sim, sim.main_steps, chunks=20))
    for fraction, (sim, f) in runs.items():
        print(f"stiff column tc 1e-5, fraction {fraction}: dt {sim.dt:.3g} s, steps {f['steps']}, energy growth / "
              f"released {f['growth_over_released']:.2e}, floor overlap {f['floor_overlap_R']:.2e} R, pair overlap "
              f"{f['pair_overlap_R']:.2e} R, stiffest {sim.time_step.stiffest_mode}")
        assert f["finite"]
        assert f["floor_overlap_R"] < 0.01 and f["pair_overlap_R"] < 0.01
    coarse, fine = runs[0.05][1]["growth_over_released"], runs[0.025][1]["growth_over_released"]
    assert coarse < 0.07 and fine < 0.04
    assert 1.6 < coarse / fine < 2.5


def softest_contact_time(e: float, height: float) -> float:
    r"""Longest contact time the overlap check accepts for the column (grain pairs are the worst):
    :math:`\delta/R = v/\omega_0\,\exp(-\zeta\varphi/\sqrt{1-\zeta^2}) + 2 g/\omega_0^2` with
    :math:`v = \sqrt{2 g h}`, :math:`\omega_0 = \sqrt{\pi^2 + \ln^2 e}/t_c` and the static load of one
    grain on its partner (:math:`m g/k`, :math:`k = m^*\omega_0^2`, :math:`m^* = m/2`), equal to 1."""
    z = M.damping_ratio(e)
    damped = math.exp(-z * math.atan(math.sqrt(1 - z * z) / z) / math.sqrt(1 - z * z))
    c = math.pi ** 2 + math.log(e) ** 2
    v = math.sqrt(2 * G * height)
    # 2 g tc^2 / c + v damped tc / sqrt(c) = R
    a, b = 2 * G / c, v * damped / math.sqrt(c)
    return (-b + math.sqrt(b * b + 4 * a * R_MIN)) / (2 * a)


def test_contacts_too_soft_are_refused_with_one_line():
    """5 % above the longest accepted contact time (3.78 ms for the 12 mm column, closed form): one-line
    InputError naming the key, its value and the allowed range (to 0.1 %)."""
    limit = softest_contact_time(0.5, COLUMN["column_height_m"])
    with pytest.raises(InputError) as err:
        Simulation(scene(COLUMN, effects(tc=1.05 * limit), t_end_s=0.01))
    message = str(err.value)
    print("too soft:", message)
    assert "\n" not in message
    assert f"effects.contact.contact_time_s = {1.05 * limit:.6g} is too soft" in message
    allowed = float(message.split("allowed: contact_time_s <= ")[1].split(" s")[0])
    assert allowed == pytest.approx(limit, rel=1e-3)
    with pytest.raises(InputError, match=r"effects\.contact\.stiffness_N_per_m = 0\.1 is too soft .* allowed: "
                                         r"stiffness_N_per_m >= [0-9.e+]+ N/m$"):
        Simulation(scene(COLUMN, effects(stiffness=0.1), t_end_s=0.01))


def test_a_too_soft_pair_override_is_named():
    """Grains stiff among themselves (1 ms) but a 50 ms contact with the wall: the message names the
    override effects.contact.pairs.g-wall.contact_time_s and the wall pair's limit, from
    v/omega0 exp(-z phi/sqrt(1 - z^2)) + g/omega0^2 = R (m* = m on a wall; to 1e-3)."""
    tables = effects()
    tables["contact"]["pairs"] = {"g-wall": {"contact_time_s": 0.05}}
    with pytest.raises(InputError, match=r"effects\.contact\.pairs\.g-wall\.contact_time_s = 0\.05 is too soft") as err:
        Simulation(scene(COLUMN, tables, t_end_s=0.01))
    allowed = float(str(err.value).split("allowed: contact_time_s <= ")[1].split(" s")[0])
    z = M.damping_ratio(0.5)
    damped = math.exp(-z * math.atan(math.sqrt(1 - z * z) / z) / math.sqrt(1 - z * z))
    omega0 = math.sqrt(math.pi ** 2 + math.log(0.5) ** 2) / allowed
    v = math.sqrt(2 * G * COLUMN["column_height_m"])
    print("too soft (pair override):", err.value)
    assert (v / omega0 * damped + G / omega0 ** 2) / R_MIN == pytest.approx(1.0, rel=1e-3)


def test_too_soft_hertz_contacts_name_the_modulus_and_its_lower_bound():
    """Hertz, E* = 1 Pa: refused; at the bound it names, the larger of the impact-plus-static overlaps
    of a grain pair and of a grain on the wall, (15 m* v^2 / (16 E* sqrt(R*)))^(2/5) +
    (m g / (4/3 E* sqrt(R*)))^(2/3) (Johnson 1985), is one radius (to 1e-3)."""
    tables = effects()
    tables["contact"] = {"law": "hertz", "effective_modulus_Pa": 1.0, "restitution": 0.5}
    with pytest.raises(InputError, match=r"effects\.contact\.effective_modulus_Pa = 1 is too soft") as err:
        Simulation(scene(COLUMN, tables, t_end_s=0.01))
    bound = float(str(err.value).split("allowed: effective_modulus_Pa >= ")[1].split(" Pa")[0])
    m = float(M.particle_mass(1000.0, R_MIN, 2))
    v = math.sqrt(2 * G * COLUMN["column_height_m"])
    depths = {}
    for pair, m_eff, r_eff in (("g-g", 0.5 * m, 0.5 * R_MIN), ("g-wall", m, R_MIN)):
        depths[pair] = ((15 * m_eff * v * v / (16 * bound * math.sqrt(r_eff))) ** 0.4
                        + (m * G / (4.0 / 3.0 * bound * math.sqrt(r_eff))) ** (2.0 / 3.0)) / R_MIN
    print("too soft (hertz):", err.value, "overlaps at the bound / R:", depths)
    assert max(depths.values()) == pytest.approx(1.0, rel=1e-3)


def test_a_speed_scale_below_the_drop_speed_does_not_let_soft_contacts_through():
    """max_speed_m_per_s = 0.05 for the 12 mm column (free fall reaches 0.49 m/s) with contact_time_s =
    0.012: the impact check uses the drop-height speed all the same and refuses it (before the fix the
    check took the given 0.05 m/s, accepted it, and 96 of the 97 grains fell through the floor)."""
    with pytest.raises(InputError, match=r"contact_time_s = 0\.012 is too soft .* speed scale 0\.485 m/s .* "
                                         r"allowed: contact_time_s <= 0\.00378 s"):
        Simulation(scene(COLUMN, effects(tc=0.012), t_end_s=0.01, max_speed_m_per_s=0.05))


def test_softest_accepted_contacts_stay_stable():
    """5 % below the limit (3.59 ms): 0.3 s of the collapse to rest; finite, no grain through the floor
    or another grain (largest overlaps below the radius the check promises), energy growth below 2 %
    of the released."""
    tc = 0.95 * softest_contact_time(0.5, COLUMN["column_height_m"])
    sim = Simulation(scene(COLUMN, effects(tc=tc), t_end_s=0.3))
    f = watch(sim, sim.main_steps, chunks=60)
    print(f"softest accepted tc {tc:.4g} s: dt {sim.dt:.3g} s (limit {'speed' if sim.dt == sim.time_step.dt_speed_s else 'contact'}), "
          f"steps {f['steps']}, energy growth / released {f['growth_over_released']:.2e}, floor overlap "
          f"{f['floor_overlap_R']:.3f} R, pair overlap {f['pair_overlap_R']:.3f} R, max speed at the end "
          f"{sim.solver.max_speed():.3g} m/s")
    assert f["finite"]
    assert f["floor_overlap_R"] < 1.0 and f["pair_overlap_R"] < 1.0
    assert np.all(sim.solver.p.x[:, 1] > 0.0)
    assert f["growth_over_released"] < 0.02


# -- a free cloud: momentum ---------------------------------------------------------------------------
@pytest.mark.parametrize("tc, beta", [(1e-3, 10.0), (1e-6, 0.5)], ids=["beta10", "stiff"])
def test_free_cloud_conserves_momentum_and_angular_momentum(tc, beta):
    """97 touching disks with random velocities (0.3 m/s) and spins (1000 rad/s), no walls, no gravity:
    linear momentum and angular momentum (orbital + spin; the contact point at R - delta/2 makes the
    pair torques cancel exactly) are conserved to round-off (1e-12 of their scale) and the total energy
    (kinetic + elastic + dissipated) stays within 1 % of the initial kinetic energy; overlaps below 0.5 R
    (impact estimate at the 1 m/s speed scale with t_c = 1 ms: 0.42 R)."""
    sim = Simulation(scene(COLUMN, effects(tc=tc, beta=beta, gravity=False), t_end_s=1.0,
                           max_speed_m_per_s=1.0))
    rng = np.random.default_rng(7)
    setup = sim.setup
    n = len(setup.radius)
    v = np.zeros((n, 3))
    v[:, :2] = rng.normal(0.0, 0.3, (n, 2))
    w = np.zeros((n, 3))
    w[:, 2] = rng.normal(0.0, 1000.0, n)
    particles = ParticleArrays.create(setup.positions, setup.radius, setup.material, [GRAIN["density_kg_per_m3"]],
                                      2, v, w)
    solver = GranularSolver(particles, WallSet(), sim.table, law_names(sim.effects), sim.effect_slots,
                            dimension=2, dt=sim.dt, gravity=None, skin=0.3e-3)
    solver.initialize()
    p = solver.p

    def momenta():
        linear = (p.mass[:, None] * p.v[:, :2]).sum(axis=0)
        angular = float(np.sum(p.mass * (p.x[:, 0] * p.v[:, 1] - p.x[:, 1] * p.v[:, 0]) + p.inertia * p.w[:, 2]))
        return linear, angular

    l0, a0 = momenta()
    e0 = solver.energies()["energy_total_J"]
    scale_l = float(np.sum(p.mass * np.linalg.norm(p.v, axis=1)))
    scale_a = float(np.sum(p.mass * np.linalg.norm(p.x, axis=1) * np.linalg.norm(p.v, axis=1)
                           + p.inertia * np.abs(p.w[:, 2])))
    steps = 2000
    worst_l = worst_a = worst_e = 0.0
    deepest = 0.0
    for _ in range(20):
        solver.step(steps // 20)
        lin, ang = momenta()
        worst_l = max(worst_l, float(np.max(np.abs(lin - l0))) / scale_l)
        worst_a = max(worst_a, abs(ang - a0) / scale_a)
        worst_e = max(worst_e, (solver.energies()["energy_total_J"] - e0) / e0)
        deepest = max(deepest, overlaps(solver, floor=False)[1])
    end = solver.energies()
    print(f"free cloud tc {tc:g} beta {beta:g}: dt {sim.dt:.3g} s, {steps} steps, momentum error {worst_l:.1e}, "
          f"angular momentum error {worst_a:.1e}, energy growth / initial {worst_e:.1e}, kinetic left "
          f"{(end['kinetic_translational_J'] + end['kinetic_rotational_J']) / e0:.3f}, pair overlap {deepest:.3g} R")
    assert finite(solver)
    assert worst_l < 1e-12 and worst_a < 1e-12
    assert worst_e < 0.01
    assert deepest < 0.5
    assert end["dissipated_damping_J"] > 0.0 and end["dissipated_sliding_J"] > 0.0


# -- a diverged state ---------------------------------------------------------------------------------
def test_a_non_finite_state_stops_the_run_with_a_reason():
    """A NaN velocity (as a diverged run would produce) spreads to every grain it touches within a few
    steps and the neighbour check never fires on NaN: the step stops with SimulationError, one line
    naming the particle and the step, instead of running on with NaN (before the fix it ran on)."""
    sim = Simulation(scene(COLUMN, effects(), t_end_s=0.01))
    sim.advance(10)
    sim.solver.p.v[3, 0] = np.nan
    with pytest.raises(SimulationError, match=r"^granular run diverged: non-finite position, velocity or spin of "
                                              r"\d+ of 97 particles \(first: particle \d+\) by step 30 "):
        sim.advance(20)
