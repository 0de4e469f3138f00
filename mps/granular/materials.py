r"""Materials and the per-pair contact parameter table (physics.md §3).

Particles carry a material index; walls have the implicit material ``wall`` (the last index). Every
contact looks its constants up in one table ``pp[a, b, :]`` (symmetric in ``a, b``) whose columns are
named below. The table holds only numbers that do not depend on the contact's geometry; the contact
kernels combine them with the pair's masses and radii.

Normal stiffness in the linear law, from either a stiffness or a contact time :math:`t_c` and the
restitution target :math:`e` (the damped half period of the spring–dashpot, Cundall & Strack 1979):

.. math::

    k_n = k_0 + m^* K, \qquad K = \frac{\pi^2 + \ln^2 e}{t_c^2}, \qquad
    \gamma_n = 2 \zeta_d \sqrt{m^* k_n}, \qquad \zeta_d = \frac{-\ln e}{\sqrt{\pi^2 + \ln^2 e}}

(``k_0 = k`` and ``K = 0`` when the stiffness is given; ``k_0 = 0`` when the contact time is given).
Hertz: :math:`F = \tfrac43 E^* \sqrt{R^*}\,\delta^{3/2}` (column ``HERTZ_COEF`` holds
:math:`\tfrac43 E^*`).

Rolling (Jiang, Yu & Harris 2005 in 2-D; Jiang, Shen & Wang 2015 in 3-D), with
:math:`\bar r = 2 R_i R_j / (R_i + R_j)` and the shape parameter β:

.. math::

    k_r = k_n (\beta \bar r)^2 f_k, \quad c_r = \gamma_n (\beta \bar r)^2 f_k, \quad
    M_y = \zeta F_n \beta \bar r f_y, \qquad (f_k, f_y) = (1/12, 1/6)\ \text{2-D},\ (1/4, 1/4)\ \text{3-D},

so that the equivalent rolling friction is :math:`\mu_r = \zeta\beta/3` (2-D), :math:`\zeta\beta/2` (3-D).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

# -- columns of the pair table ---------------------------------------------------------------------
KN_CONST = 0        #: k_0, N/m (stiffness given)
KN_PER_MASS = 1     #: K, 1/s^2 (contact time given): k_n = k_0 + m* K
DAMPING_RATIO = 2   #: zeta_d from the restitution target
HERTZ_COEF = 3      #: 4/3 E*, Pa (Hertz law only)
MU = 4              #: Coulomb sliding coefficient
KT_RATIO = 5        #: k_t / k_n
GT_RATIO = 6        #: gamma_t / gamma_n
BETA = 7            #: rolling shape parameter
ZETA = 8            #: critical relative angle coefficient
ROLL_K = 9          #: f_k of k_r = k_n (beta rbar)^2 f_k
ROLL_Y = 10         #: f_y of M_y = zeta F_n beta rbar f_y
TWIST_K = 11        #: k_tw = k_t rbar^2 TWIST_K
MU_TWIST = 12       #: twisting yield M_tw = MU_TWIST F_n rbar
N_COLUMNS = 13

COLUMN_NAMES = ("kn_const", "kn_per_mass", "damping_ratio", "hertz_coef", "mu", "kt_ratio", "gt_ratio",
                "beta", "zeta", "roll_k", "roll_y", "twist_k", "mu_twist")

WALL = "wall"

#: (f_k, f_y) of the rolling model per dimension
ROLLING_FACTORS = {2: (1.0 / 12.0, 1.0 / 6.0), 3: (0.25, 0.25)}


def rolling_friction_factor(dimension: int) -> float:
    """c in mu_r = c * zeta * beta: 1/3 in 2-D, 1/2 in 3-D (the ratio f_y * 2 of the wall contact)."""
    return 2.0 * ROLLING_FACTORS[dimension][1]


def damping_ratio(restitution: float) -> float:
    r"""Damping ratio of the linear spring–dashpot with restitution ``e`` (unclipped).

    .. math:: \zeta_d = -\ln e / \sqrt{\pi^2 + \ln^2 e}

    >>> round(damping_ratio(0.5), 6)
    0.215454
    >>> damping_ratio(1.0) == 0.0
    True
    """
    if not 0.0 < restitution <= 1.0:
        raise ValueError(f"restitution must be in (0, 1], got {restitution}")
    log_e = math.log(restitution)
    return -log_e / math.sqrt(math.pi ** 2 + log_e ** 2)


def clipped_restitution(restitution: float) -> float:
    r"""Rebound/impact speed ratio of the linear spring–dashpot whose force is clipped at zero.

    With the damping ratio :math:`\zeta` of the unclipped law (:func:`damping_ratio`) and unit frequency,
    the overlap is :math:`x(t) = e^{-\zeta t}\sin(\omega_d t)/\omega_d`, :math:`\omega_d = \sqrt{1-\zeta^2}`;
    the contact ends at the first zero of the force :math:`x + 2\zeta\dot x`, before the overlap returns
    to zero, and the ratio is :math:`-\dot x` there (greater than ``restitution``).

    >>> round(clipped_restitution(0.5), 4)
    0.5503
    """
    # lazy for start-up speed: scipy loads only when this runs
    from scipy.optimize import brentq

    z = damping_ratio(restitution)
    wd = math.sqrt(1.0 - z * z)

    def x(t):
        return math.exp(-z * t) * math.sin(wd * t) / wd

    def xdot(t):
        return math.exp(-z * t) * (math.cos(wd * t) - z / wd * math.sin(wd * t))

    t_end = brentq(lambda t: x(t) + 2.0 * z * xdot(t), 1e-9, math.pi / wd)
    return -xdot(t_end)


def stiffness_per_mass(contact_time_s: float, restitution: float) -> float:
    r""":math:`K = (\pi^2 + \ln^2 e) / t_c^2` so that :math:`k_n = m^* K` gives the damped half period t_c."""
    log_e = math.log(restitution)
    return (math.pi ** 2 + log_e ** 2) / contact_time_s ** 2


@dataclass(frozen=True)
class Material:
    """A particle material.

    Attributes
    ----------
    name : str
    density_kg_per_m3 : float
    diameter_m : float
        Mean diameter.
    diameter_spread : float
        Relative half-width of the uniform diameter distribution (0: monodisperse).
    """

    name: str
    density_kg_per_m3: float
    diameter_m: float
    diameter_spread: float = 0.0

    @property
    def min_diameter_m(self) -> float:
        return self.diameter_m * (1.0 - self.diameter_spread)


def particle_mass(density: float, radius, dimension: int):
    """Mass of a sphere (3-D) or of a disk of thickness one diameter (2-D slice).

    .. math:: m_{3D} = \\tfrac43 \\pi \\rho R^3, \\qquad m_{2D} = \\pi \\rho R^2 \\cdot 2R
    """
    radius = np.asarray(radius, dtype=float)
    if dimension == 3:
        return 4.0 / 3.0 * math.pi * density * radius ** 3
    return 2.0 * math.pi * density * radius ** 3


def moment_of_inertia(mass, radius, dimension: int):
    """I = 2/5 m R^2 (solid sphere) or 1/2 m R^2 (disk about its axis)."""
    factor = 0.4 if dimension == 3 else 0.5
    return factor * np.asarray(mass, dtype=float) * np.asarray(radius, dtype=float) ** 2


class PairTable:
    """The symmetric table of contact constants between materials (walls last).

    Parameters
    ----------
    materials : sequence of Material
        Particle materials, in index order.

    Attributes
    ----------
    names : tuple of str
        Material names with ``"wall"`` appended.
    values : ndarray of shape (M + 1, M + 1, N_COLUMNS)
    """

    def __init__(self, materials):
        self.materials = tuple(materials)
        self.names = tuple(m.name for m in self.materials) + (WALL,)
        size = len(self.names)
        self.values = np.zeros((size, size, N_COLUMNS))

    @property
    def wall_index(self) -> int:
        return len(self.names) - 1

    def index(self, name: str) -> int:
        return self.names.index(name)

    def pairs(self):
        """All unordered pairs ``(a, b)`` of indices, particles with particles and with walls."""
        size = len(self.names)
        for a in range(size):
            for b in range(a, size):
                if a == b == self.wall_index:
                    continue
                yield a, b

    def pair_name(self, a: int, b: int) -> str:
        return f"{self.names[a]}-{self.names[b]}"

    def set(self, a: int, b: int, column: int, value: float) -> None:
        self.values[a, b, column] = value
        self.values[b, a, column] = value

    def get(self, a: int, b: int, column: int) -> float:
        return float(self.values[a, b, column])

    def as_dict(self) -> dict:
        """``{"a-b": {column name: value}}`` for the summary (only non-zero columns)."""
        out = {}
        for a, b in self.pairs():
            row = self.values[a, b]
            out[self.pair_name(a, b)] = {COLUMN_NAMES[k]: float(row[k]) for k in range(N_COLUMNS) if row[k] != 0.0}
        return out
