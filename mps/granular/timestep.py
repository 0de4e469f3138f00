r"""The time step, from the stiffest contact mode and the fastest particle (physics.md §3).

For every material pair (smallest particles of each material; walls have infinite mass) each present
mode is an oscillator with stiffness k, damping c and inverse inertia :math:`\mu`:

- normal: :math:`k_n`, :math:`\gamma_n`, :math:`\mu = 1/m^*`;
- tangential: :math:`k_t`, :math:`\gamma_t`, :math:`\mu = 1/m_a + 1/m_b + R_a^2/I_a + R_b^2/I_b`;
- rolling: :math:`k_r`, :math:`c_r`, :math:`\mu = 1/I_a + 1/I_b` (faster than the normal mode for large β);
- twisting: :math:`k_{tw}`, :math:`c_{tw}`, :math:`\mu = 1/I_a + 1/I_b`.

Its fastest rate is the largest eigenvalue magnitude of the damped oscillator, :math:`\omega_0` when
under-damped and :math:`\omega_0(\zeta + \sqrt{\zeta^2 - 1})` when over-damped, with
:math:`\omega_0 = \sqrt{k\mu}`, :math:`\zeta = c\mu / (2\omega_0)`. Then

.. math:: \Delta t = \min\left(f\,\frac{\pi}{\omega_{eff,max}},\ c_v\,\frac{R_{min}}{v_{max}}\right)

with f the ``time_step_fraction`` (1/20 by default) and :math:`c_v = 0.05`. Hertz contacts use the
tangent stiffness at the overlap of an impact at :math:`v_{max}`:
:math:`\delta = (15 m^* v^2 / (16 E^* \sqrt{R^*}))^{2/5}`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from mps.granular import materials as M


@dataclass(frozen=True)
class TimeStep:
    """The chosen step and where it came from."""

    dt_s: float
    dt_contact_s: float
    dt_speed_s: float
    stiffest_mode: str
    max_rate_per_s: float
    speed_scale_m_per_s: float

    def summary(self) -> dict:
        return {"dt_s": self.dt_s, "dt_contact_limit_s": self.dt_contact_s, "dt_speed_limit_s": self.dt_speed_s,
                "stiffest_mode": self.stiffest_mode, "speed_scale_m_per_s": self.speed_scale_m_per_s}


def _rate(k: float, c: float, mobility: float) -> float:
    omega = math.sqrt(k * mobility)
    if omega == 0.0:
        return 0.0
    zeta = c * mobility / (2.0 * omega)
    if zeta <= 1.0:
        return omega
    return omega * (zeta + math.sqrt(zeta * zeta - 1.0))


def mode_rates(table: M.PairTable, dimension: int, law: str, modes: tuple[str, ...],
               speed_scale: float) -> dict[str, float]:
    """``{"<mode> <pair>": rate}`` for every pair and present mode (normal always)."""
    rates = {}
    props = []
    for mat in table.materials:
        r = 0.5 * mat.min_diameter_m
        m = float(M.particle_mass(mat.density_kg_per_m3, r, dimension))
        props.append((m, r, float(M.moment_of_inertia(m, r, dimension))))
    wall = table.wall_index
    for a, b in table.pairs():
        p = table.values[a, b]
        ma, ra, ia = props[a]
        if b == wall:
            inv_m, r_eff, inv_i = 1.0 / ma, ra, 1.0 / ia
            inv_rot = ra * ra / ia
        else:
            mb, rb, ib = props[b]
            inv_m, r_eff, inv_i = 1.0 / ma + 1.0 / mb, ra * rb / (ra + rb), 1.0 / ia + 1.0 / ib
            inv_rot = ra * ra / ia + rb * rb / ib
        m_eff = 1.0 / inv_m
        if law == "hertz":
            e_star = 0.75 * p[M.HERTZ_COEF]
            delta = (15.0 * m_eff * speed_scale ** 2 / (16.0 * e_star * math.sqrt(r_eff))) ** 0.4
            kn = 2.0 * e_star * math.sqrt(r_eff * delta)
            gn = 2.0 * math.sqrt(5.0 / 6.0) * p[M.DAMPING_RATIO] * math.sqrt(m_eff * kn)
        else:
            kn = p[M.KN_CONST] + p[M.KN_PER_MASS] * m_eff
            gn = 2.0 * p[M.DAMPING_RATIO] * math.sqrt(m_eff * kn)
        name = table.pair_name(a, b)
        rates[f"normal {name}"] = _rate(kn, gn, inv_m)
        rbar = 2.0 * r_eff
        if "tangential" in modes:
            rates[f"tangential {name}"] = _rate(p[M.KT_RATIO] * kn, p[M.GT_RATIO] * gn, inv_m + inv_rot)
        if "rolling" in modes:
            geometry = (p[M.BETA] * rbar) ** 2 * p[M.ROLL_K]
            rates[f"rolling {name}"] = _rate(kn * geometry, gn * geometry, inv_i)
        if "twisting" in modes:
            geometry = p[M.TWIST_K] * rbar * rbar
            rates[f"twisting {name}"] = _rate(p[M.KT_RATIO] * kn * geometry, p[M.GT_RATIO] * gn * geometry, inv_i)
    return rates


#: largest overlap, in radii of the smaller grain, that an impact at the speed scale may reach: at one
#: radius a grain's centre reaches the wall plane, the contact normal flips and the grain is pushed
#: through the wall (a 1 mm grain with contact_time_s = 0.05 fell through the floor of its box)
MAX_IMPACT_OVERLAP = 1.0


def impact_overlaps(table: M.PairTable, dimension: int, law: str, speed_scale: float,
                    gravity: float) -> dict[str, float]:
    r"""``{pair: overlap / R}`` of a head-on impact at ``speed_scale`` plus the grain's weight.

    Linear spring–dashpot (undamped frequency :math:`\omega_0 = \sqrt{k_n/m^*}`, damping ratio
    :math:`\zeta`): the largest compression of an impact at speed v is
    :math:`\delta = (v/\omega_0)\exp(-\zeta\varphi/\sqrt{1-\zeta^2})`,
    :math:`\varphi = \operatorname{atan}(\sqrt{1-\zeta^2}/\zeta)` (:math:`v/(e\,\omega_0)` from
    critical damping on), plus the static overlap :math:`m g/k_n` of the heavier grain resting on its
    partner. Hertz: :math:`\delta = (15 m^* v^2/(16 E^*\sqrt{R^*}))^{2/5}` plus
    :math:`(m g/(\tfrac43 E^*\sqrt{R^*}))^{2/3}` (Johnson 1985). R is the smaller radius of the pair
    (smallest grains of each material).
    """
    props = []
    for mat in table.materials:
        r = 0.5 * mat.min_diameter_m
        props.append((float(M.particle_mass(mat.density_kg_per_m3, r, dimension)), r))
    out = {}
    for a, b in table.pairs():
        p = table.values[a, b]
        ma, ra = props[a]
        if b == table.wall_index:
            m_eff, r_eff, m_load, r_min = ma, ra, ma, ra
        else:
            mb, rb = props[b]
            m_eff, r_eff, m_load, r_min = ma * mb / (ma + mb), ra * rb / (ra + rb), max(ma, mb), min(ra, rb)
        if law == "hertz":
            e_star = 0.75 * p[M.HERTZ_COEF]
            delta = ((15.0 * m_eff * speed_scale ** 2 / (16.0 * e_star * math.sqrt(r_eff))) ** 0.4
                     + (m_load * gravity / (p[M.HERTZ_COEF] * math.sqrt(r_eff))) ** (2.0 / 3.0))
        else:
            kn = p[M.KN_CONST] + p[M.KN_PER_MASS] * m_eff
            omega = math.sqrt(kn / m_eff)
            zeta = p[M.DAMPING_RATIO]
            if zeta <= 0.0:
                damped = 1.0
            elif zeta < 1.0:
                root = math.sqrt(1.0 - zeta * zeta)
                damped = math.exp(-zeta * math.atan(root / zeta) / root)
            else:
                damped = math.exp(-1.0)
            delta = speed_scale / omega * damped + m_load * gravity / kn
        out[table.pair_name(a, b)] = delta / r_min
    return out


def stiffening_needed(table: M.PairTable, dimension: int, law: str, speed_scale: float, gravity: float,
                      pair: str) -> float:
    r"""Factor s by which the normal stiffness of ``pair`` (``k_n``, or ``E^*`` for Hertz) must grow for its
    :func:`impact_overlaps` figure to reach :data:`MAX_IMPACT_OVERLAP` (s <= 1 when it is already stiff
    enough). The damping ratio is kept, so a contact time shrinks by :math:`1/\sqrt{s}`.

    Linear: :math:`\delta(s) = A/\sqrt{s} + B/s` (impact and static parts); Hertz:
    :math:`\delta(s) = A s^{-2/5} + B s^{-2/3}`; both decrease monotonically with s, which is found by
    bisection on :math:`\log s` to a relative 1e-12.
    """
    a, b = (table.names.index(n) for n in pair.split("-"))
    a, b = min(a, b), max(a, b)
    column = M.HERTZ_COEF if law == "hertz" else None

    def overlap(scale: float) -> float:
        scaled = M.PairTable(table.materials)
        scaled.values[:] = table.values
        for col in ((column,) if column is not None else (M.KN_CONST, M.KN_PER_MASS)):
            scaled.values[a, b, col] = table.values[a, b, col] * scale
            scaled.values[b, a, col] = table.values[b, a, col] * scale
        return impact_overlaps(scaled, dimension, law, speed_scale, gravity)[pair]

    target = MAX_IMPACT_OVERLAP
    lo, hi = 1e-12, 1e12
    for _ in range(200):
        mid = math.sqrt(lo * hi)
        if overlap(mid) > target:
            lo = mid
        else:
            hi = mid
        if hi / lo < 1.0 + 1e-12:
            break
    return hi


def choose_time_step(table: M.PairTable, dimension: int, law: str, modes: tuple[str, ...], *,
                     fraction: float, speed_scale: float, speed_fraction: float = 0.05) -> TimeStep:
    """The time step of a run (see the module docstring).

    Parameters
    ----------
    table : PairTable
    dimension : int
    law : str
        ``"linear"`` or ``"hertz"``.
    modes : tuple of str
        Present modes besides normal: ``"tangential"``, ``"rolling"``, ``"twisting"``.
    fraction : float
        Fraction of the shortest contact time pi / omega.
    speed_scale : float
        Largest speed expected (m/s).
    speed_fraction : float
        Largest allowed travel per step, in smallest radii.
    """
    rates = mode_rates(table, dimension, law, modes, max(speed_scale, 1e-6))
    mode = max(rates, key=rates.get) if rates else "none"
    rate = rates.get(mode, 0.0)
    dt_contact = fraction * math.pi / rate if rate > 0 else math.inf
    r_min = 0.5 * min(m.min_diameter_m for m in table.materials)
    dt_speed = speed_fraction * r_min / speed_scale if speed_scale > 0 else math.inf
    dt = min(dt_contact, dt_speed)
    if not math.isfinite(dt):
        raise ValueError("no time-step limit: the scene has no contacts and no motion")
    return TimeStep(dt, dt_contact, dt_speed, mode, rate, speed_scale)
